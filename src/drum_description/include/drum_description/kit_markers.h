// The kit as visualisation markers, ROS-free: what rviz should draw for each drum (a cylinder of the drum's
// colour, its playing surface on top, its shell below) and for each hit (a short flash on the drum's surface).
// The kit_markers node turns these into visualization_msgs/Marker; the geometry comes from Kit (kit.yaml) only.
#pragma once

#include "drum_description/kit.h"

#include <array>
#include <string>
#include <vector>

namespace drum_description
{

struct MarkerSpec
{
  enum class Shape
  {
    Cylinder,
    Text
  };
  std::string ns;    // marker namespace: "drums", "labels" or "hits"
  int id = 0;        // index of the drum in the kit
  std::string drum;  // the drum's code
  Shape shape = Shape::Cylinder;
  std::array<double, 3> position{};                 // the marker's centre in the kit's frame (m)
  std::array<double, 4> orientation{ 0, 0, 0, 1 };  // quaternion x, y, z, w: the cylinder's axis along the drum's z
  std::array<double, 3> scale{};                    // cylinder: diameter, diameter, height; text: z = text height
  std::array<double, 4> rgba{};                     // 0..1
  std::string text;                                 // Text only
  double lifetime_s = 0.0;                          // 0: until replaced
};

// Height drawn for a drum whose shell_depth is smaller (cymbals): a thin disc, still visible edge-on.
constexpr double kMinDrawnDepth = 0.01;
// A flash: this long (seconds of ROS time), this much thicker than the surface, whitened this much.
constexpr double kFlashSeconds = 0.15;
constexpr double kFlashThickness = 0.012;
constexpr double kFlashWhiten = 0.6;

// The unit quaternion (x, y, z, w) of a roll-pitch-yaw rotation (URDF convention: R = Rz(y) Ry(p) Rx(r)).
std::array<double, 4> quaternionFromRpy(const std::array<double, 3>& rpy);

// Per drum, in kit order: a cylinder (ns "drums", id = index) whose top face is the playing surface (radius, rpy
// and colour of kit.yaml, height max(shell_depth, kMinDrawnDepth)), and its code as a white label above it
// (ns "labels").
std::vector<MarkerSpec> kitMarkers(const Kit& kit);

// The flash of one hit on `drum` (ns "hits", id = the drum's index, so that a new hit on a drum replaces its last
// flash): a disc over the whole playing surface, the drum's colour whitened, lasting kFlashSeconds.
// Throws std::invalid_argument for a drum the kit does not have.
MarkerSpec hitFlash(const Kit& kit, const std::string& drum);

}  // namespace drum_description
