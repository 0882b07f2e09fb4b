#include "drum_description/kit_markers.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace drum_description
{

namespace
{

// The drum frame's z axis (the surface normal) in the kit's frame.
std::array<double, 3> normalOf(const std::array<double, 3>& rpy)
{
  const double cr = std::cos(rpy[0]), sr = std::sin(rpy[0]);
  const double cp = std::cos(rpy[1]), sp = std::sin(rpy[1]);
  const double cy = std::cos(rpy[2]), sy = std::sin(rpy[2]);
  // Third column of Rz(y) Ry(p) Rx(r).
  return { cy * sp * cr + sy * sr, sy * sp * cr - cy * sr, cp * cr };
}

std::array<double, 3> along(const std::array<double, 3>& p, const std::array<double, 3>& n, double d)
{
  return { p[0] + d * n[0], p[1] + d * n[1], p[2] + d * n[2] };
}

std::size_t indexOf(const Kit& kit, const std::string& code)
{
  for (std::size_t i = 0; i < kit.drums().size(); ++i)
    if (kit.drums()[i].code == code)
      return i;
  throw std::invalid_argument("the kit has no drum '" + code + "' (it has " + kit.codeList() + ")");
}

}  // namespace

std::array<double, 4> quaternionFromRpy(const std::array<double, 3>& rpy)
{
  const double hr = rpy[0] / 2, hp = rpy[1] / 2, hy = rpy[2] / 2;
  const double cr = std::cos(hr), sr = std::sin(hr), cp = std::cos(hp), sp = std::sin(hp);
  const double cy = std::cos(hy), sy = std::sin(hy);
  return { sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy,
           cr * cp * cy + sr * sp * sy };
}

std::vector<MarkerSpec> kitMarkers(const Kit& kit)
{
  std::vector<MarkerSpec> out;
  for (std::size_t i = 0; i < kit.drums().size(); ++i)
  {
    const Drum& d = kit.drums()[i];
    const auto n = normalOf(d.rpy);
    const double depth = std::max(d.shell_depth, kMinDrawnDepth);
    MarkerSpec body;
    body.ns = "drums";
    body.id = static_cast<int>(i);
    body.drum = d.code;
    body.position = along(d.position, n, -depth / 2);
    body.orientation = quaternionFromRpy(d.rpy);
    body.scale = { 2 * d.radius, 2 * d.radius, depth };
    body.rgba = { d.colour[0], d.colour[1], d.colour[2], 1.0 };
    out.push_back(body);

    MarkerSpec label;
    label.ns = "labels";
    label.id = static_cast<int>(i);
    label.drum = d.code;
    label.shape = MarkerSpec::Shape::Text;
    label.position = along(d.position, n, 0.06);
    label.scale = { 0.0, 0.0, 0.05 };
    label.rgba = { 1.0, 1.0, 1.0, 1.0 };
    label.text = d.code;
    out.push_back(label);
  }
  return out;
}

MarkerSpec hitFlash(const Kit& kit, const std::string& drum)
{
  const std::size_t i = indexOf(kit, drum);
  const Drum& d = kit.drums()[i];
  const auto n = normalOf(d.rpy);
  MarkerSpec flash;
  flash.ns = "hits";
  flash.id = static_cast<int>(i);
  flash.drum = d.code;
  // Just proud of the playing surface, so that it shows over the drum's own top face.
  flash.position = along(d.position, n, kFlashThickness / 2 - 0.002);
  flash.orientation = quaternionFromRpy(d.rpy);
  flash.scale = { 2 * d.radius * 1.04, 2 * d.radius * 1.04, kFlashThickness };
  for (int c = 0; c < 3; ++c)
    flash.rgba[c] = d.colour[c] + kFlashWhiten * (1.0 - d.colour[c]);
  flash.rgba[3] = 1.0;
  flash.lifetime_s = kFlashSeconds;
  return flash;
}

}  // namespace drum_description
