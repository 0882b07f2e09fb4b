// The motion primitives of the paper: for every drum and the stick that plays it, the three waypoints of
// a strike in joint space (start pose, contact pose, end pose = start pose). The contact pose puts the
// tip sphere on the playing surface with the stick pointing down at it; the start pose lifts the tip
// straight up along the surface normal by a strike height that grows with loudness. ROS-free.
//
// Generated with KDL from the kit geometry by `rosrun drum_motion make_primitives` into
// config/primitives.yaml (committed), and checked by forward kinematics whenever they are loaded.
#pragma once

#include "drum_description/error.h"
#include "drum_motion/drummer_model.h"
#include "drum_tabs/tab.h"

#include <array>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace drum_motion
{

using PrimitivesError = drum_description::Error<struct PrimitivesErrorTag>;

constexpr std::array<drum_tabs::Mark, 3> kMarks{ drum_tabs::Mark::Ghost, drum_tabs::Mark::Normal,
                                                 drum_tabs::Mark::Accent };
inline std::size_t indexOf(drum_tabs::Mark mark)
{
  return static_cast<std::size_t>(mark);
}

struct MotionPrimitive
{
  std::string drum;                          // kit code
  std::string stick;                         // left | right
  KDL::Vector contact_point;                 // tip centre at contact, base frame (surface + tip radius)
  KDL::Vector normal;                        // the playing surface's normal, base frame
  drum_description::StickAttitude attitude;  // of the stick at contact (tilt below horizontal, heading)
  KDL::JntArray contact;                     // contact pose
  std::array<double, 3> strike_height{};     // tip rise of the start pose, per Mark (m)
  std::array<KDL::JntArray, 3> start;        // start (= end) pose, per Mark

  const KDL::JntArray& startPose(drum_tabs::Mark mark) const { return start[indexOf(mark)]; }
};

class MotionPrimitives
{
public:
  struct Options
  {
    std::array<double, 3> strike_height{ 0.012, 0.025, 0.045 };  // ghost, normal, accent (m)
    double joint_margin = 0.25;   // rad every primitive pose keeps from every joint limit
    double min_tilt = 0.15;       // rad the stick points below the surface plane at contact, at least
    double contact_offset = 0.5;  // share of the radius the contact point lies from the centre toward
                                  // the middle of the stick's drums
    double strike_weight = 1.5;   // s: weight of strong strokes against quick drum changes in the choice
    // The refinement of the chosen poses (refineForQuickChanges):
    double rim_margin = 0.045;        // m the contact point keeps inside the rim, at least
    double wanted_capability = 70.0;  // m/s^2 of strike capability wanted at every drum (fast single strokes)
    int refine_iterations = 12000;    // gradient steps of the refinement (0: the grid's choice as it is)
  };

  // For every drum, a contact pose that points the stick down and keeps `joint_margin` from the limits,
  // with its start poses: among a grid of stick attitudes, per stick the combination whose joints can
  // turn the tip around hardest at the surface and move between the stick's drums fastest, then refined
  // continuously (the contact point free up to `rim_margin` from the rim, the arm free in its
  // redundancy) until the stick alternates between any two of its drums quickly and strikes each one with
  // at least `wanted_capability`. Independent of the ready pose (which readyPose() derives from the
  // primitives). Deterministic; throws naming the drum.
  static MotionPrimitives generate(const DrummerModel& model, const Options& options);

  // The inverse kinematics contact poses of `side`'s drums for every stick attitude generate() chooses
  // among (before the choice, and independent of the acceleration limits): the configurations the
  // primitives may need, over which the acceleration limits are derived (joint_dynamics.h).
  static std::vector<KDL::JntArray> candidateContacts(const DrummerModel& model, const std::string& side,
                                                      const Options& options);

  static MotionPrimitives fromYaml(const std::string& text, const std::string& source);
  static MotionPrimitives fromFile(const std::string& path);
  std::string toYaml() const;

  // A ready pose for each arm among its primitives: the mean of its start poses, moved until the tip is
  // `height` above the middle of its drums' surface centres (joint name -> radians, both arms).
  std::map<std::string, double> readyPose(const DrummerModel& model, double height = 0.15) const;

  // Throws PrimitivesError naming the drum and pose when forward kinematics with `model` does not put the
  // tip on the surface (contact) or straight above it at the strike height (start), when the stick does
  // not point down, when a pose leaves its joint limits, or when a drum of the kit has no primitive.
  void verify(const DrummerModel& model, double tolerance = 2e-4) const;

  const MotionPrimitive& of(const std::string& drum) const;
  const std::map<std::string, MotionPrimitive>& all() const { return primitives_; }
  const std::string& source() const { return source_; }

  // The pose reached by moving the tip of `q` along `direction` (base frame) by `distance` metres while
  // keeping it on that straight line, with the joints weighted by their acceleration limits (the wrist
  // does most of the work). Used for start poses and for a contact lowered by the lag compensation.
  static KDL::JntArray alongLine(const Arm& arm, const KDL::JntArray& q, const KDL::Vector& direction, double distance);

private:
  std::string source_ = "(generated)";
  std::map<std::string, MotionPrimitive> primitives_;
};

// Minimum-norm joint rates for a tip linear velocity or acceleration, weighted by how far each joint can
// turn in a fast stroke (q̇ = W Jᵀ (J W Jᵀ)⁻¹ v with W = diag(reach^exponent), reach the rest-to-rest angle
// its acceleration and velocity limits allow in 60 ms). With exponent 2 this minimises the sum of the
// squared load ratios (angle / reach) of the joints: the wrist, whose reach is the largest, does most of a
// stroke, and no joint is driven past its velocity limit for want of a share of the others.
KDL::JntArray weightedTipInverse(const Arm& arm, const KDL::JntArray& q, const KDL::Vector& tip_linear,
                                 double exponent = 2.0);

}  // namespace drum_motion
