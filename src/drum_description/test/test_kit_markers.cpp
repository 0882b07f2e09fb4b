// The kit's markers against kit.yaml: one cylinder per drum whose top face is the playing surface (position,
// radius, orientation, colour), a label per drum, and a flash per hit on its drum.
#include "drum_description/kit.h"
#include "drum_description/kit_markers.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

using drum_description::Kit;
using drum_description::MarkerSpec;

namespace
{

// v rotated by the unit quaternion q (x, y, z, w).
std::array<double, 3> rotate(const std::array<double, 4>& q, const std::array<double, 3>& v)
{
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  const std::array<double, 3> t{ 2 * (y * v[2] - z * v[1]), 2 * (z * v[0] - x * v[2]), 2 * (x * v[1] - y * v[0]) };
  return { v[0] + w * t[0] + (y * t[2] - z * t[1]), v[1] + w * t[1] + (z * t[0] - x * t[2]),
           v[2] + w * t[2] + (x * t[1] - y * t[0]) };
}

std::array<double, 3> topCentre(const MarkerSpec& m)
{
  const auto n = rotate(m.orientation, { 0, 0, 1 });
  return { m.position[0] + n[0] * m.scale[2] / 2, m.position[1] + n[1] * m.scale[2] / 2,
           m.position[2] + n[2] * m.scale[2] / 2 };
}

}  // namespace

TEST(KitMarkers, OneCylinderAndOneLabelPerDrumOfTheCommittedKit)
{
  const Kit kit = Kit::fromFile(DRUM_DESCRIPTION_DIR "/config/kit.yaml");
  const auto markers = drum_description::kitMarkers(kit);
  ASSERT_EQ(markers.size(), 2 * kit.drums().size());
  // kit.yaml, written out: the snare and the ride.
  const MarkerSpec& sd = markers[0];
  EXPECT_EQ(sd.ns, "drums");
  EXPECT_EQ(sd.drum, "SD");
  EXPECT_EQ(sd.shape, MarkerSpec::Shape::Cylinder);
  EXPECT_NEAR(sd.position[0], 0.60, 1e-12);
  EXPECT_NEAR(sd.position[1], -0.18, 1e-12);
  EXPECT_NEAR(sd.position[2], -0.18 - 0.14 / 2, 1e-12);
  EXPECT_NEAR(sd.scale[0], 0.30, 1e-12);
  EXPECT_NEAR(sd.scale[1], 0.30, 1e-12);
  EXPECT_NEAR(sd.scale[2], 0.14, 1e-12);
  EXPECT_EQ(sd.rgba, (std::array<double, 4>{ 0.95, 0.05, 0.05, 1.0 }));
  const MarkerSpec& rc = markers[6];
  EXPECT_EQ(rc.drum, "RC");
  EXPECT_NEAR(rc.scale[0], 0.36, 1e-12);
  EXPECT_NEAR(rc.scale[2], 0.02, 1e-12);
  EXPECT_EQ(rc.rgba, (std::array<double, 4>{ 0.05, 0.20, 0.95, 1.0 }));

  for (std::size_t i = 0; i < kit.drums().size(); ++i)
  {
    const auto& d = kit.drums()[i];
    const MarkerSpec& body = markers[2 * i];
    const MarkerSpec& label = markers[2 * i + 1];
    SCOPED_TRACE(d.code);
    EXPECT_EQ(body.ns, "drums");
    EXPECT_EQ(body.id, static_cast<int>(i));
    EXPECT_EQ(body.lifetime_s, 0.0);
    const auto top = topCentre(body);
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(top[k], d.position[k], 1e-12);
    EXPECT_DOUBLE_EQ(body.scale[0], 2 * d.radius);
    EXPECT_DOUBLE_EQ(body.scale[1], 2 * d.radius);
    EXPECT_DOUBLE_EQ(body.scale[2], std::max(d.shell_depth, drum_description::kMinDrawnDepth));
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(body.rgba[k], d.colour[k]);
    EXPECT_EQ(label.ns, "labels");
    EXPECT_EQ(label.shape, MarkerSpec::Shape::Text);
    EXPECT_EQ(label.text, d.code);
    EXPECT_GT(label.position[2], d.position[2]);
  }
}

TEST(KitMarkers, ATiltedDrumKeepsItsSurfaceOnTop)
{
  const Kit kit = Kit::fromString(R"(frame: base
drums:
  - {code: RC, name: ride, stick: right, position: [0.8, -0.5, 0.1], rpy: [0.3, -0.2, 0.7], radius: 0.18,
     shell_depth: 0.05, colour: [0, 0, 1], restitution: 0.3, synth: {voice: ride, pitch_hz: 500, decay_s: 2}}
)",
                                  "tilted.yaml");
  const auto m = drum_description::kitMarkers(kit).at(0);
  // The cylinder's axis is the drum frame's z: Rz(0.7) Ry(-0.2) Rx(0.3) applied to z.
  const auto n = rotate(m.orientation, { 0, 0, 1 });
  const double r = 0.3, p = -0.2, y = 0.7;
  EXPECT_NEAR(n[0], std::cos(y) * std::sin(p) * std::cos(r) + std::sin(y) * std::sin(r), 1e-12);
  EXPECT_NEAR(n[1], std::sin(y) * std::sin(p) * std::cos(r) - std::cos(y) * std::sin(r), 1e-12);
  EXPECT_NEAR(n[2], std::cos(p) * std::cos(r), 1e-12);
  const auto top = topCentre(m);
  EXPECT_NEAR(top[0], 0.8, 1e-12);
  EXPECT_NEAR(top[1], -0.5, 1e-12);
  EXPECT_NEAR(top[2], 0.1, 1e-12);
  // The quaternion of rpy: the x axis goes where Rz Ry Rx puts it as well.
  const auto ex = rotate(m.orientation, { 1, 0, 0 });
  EXPECT_NEAR(ex[0], std::cos(y) * std::cos(p), 1e-12);
  EXPECT_NEAR(ex[1], std::sin(y) * std::cos(p), 1e-12);
  EXPECT_NEAR(ex[2], -std::sin(p), 1e-12);
}

TEST(KitMarkers, AHitFlashesItsOwnDrumBriefly)
{
  const Kit kit = Kit::fromFile(DRUM_DESCRIPTION_DIR "/config/kit.yaml");
  const MarkerSpec f = drum_description::hitFlash(kit, "T1");
  const auto& t1 = *kit.find("T1");
  EXPECT_EQ(f.ns, "hits");
  EXPECT_EQ(f.id, 4);  // the fifth drum of kit.yaml
  EXPECT_EQ(f.drum, "T1");
  EXPECT_GT(f.lifetime_s, 0.0);
  EXPECT_LE(f.lifetime_s, 0.5);
  EXPECT_GE(f.scale[0], 2 * t1.radius);
  // On the surface: its bottom face below it, its top face above it, centred on the drum.
  EXPECT_NEAR(f.position[0], t1.position[0], 1e-12);
  EXPECT_NEAR(f.position[1], t1.position[1], 1e-12);
  EXPECT_LT(f.position[2] - f.scale[2] / 2, t1.position[2]);
  EXPECT_GT(f.position[2] + f.scale[2] / 2, t1.position[2]);
  // The drum's colour, lighter: brighter in every channel, the same dominant one.
  for (int k = 0; k < 3; ++k)
    EXPECT_GT(f.rgba[k], t1.colour[k]);
  EXPECT_GT(f.rgba[1], f.rgba[0]);
  EXPECT_GT(f.rgba[1], f.rgba[2]);
  EXPECT_THROW(drum_description::hitFlash(kit, "BD"), std::invalid_argument);
}
