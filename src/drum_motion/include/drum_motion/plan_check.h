// Forward-kinematics checks of planned trajectories, without a simulator: where the tip sphere touches
// the drums, and whether a plan hits every beat once, on its drum, on time, inside the joint limits.
// ROS-free; the planner uses DrumContacts on every candidate motion, the tests and `drum_tab check`
// use checkPlan on whole plans.
#pragma once

#include "drum_motion/drummer_model.h"
#include "drum_tabs/tab.h"

#include <cstdint>
#include <string>
#include <vector>

namespace drum_motion
{

struct StrikePlan;
class StickTrajectory;

// The drums as solids the tip sphere can touch: each playing surface with its shell below it, a cylinder
// of the drum's radius from the surface down to shell_depth, grown by the tip radius.
class DrumContacts
{
public:
  DrumContacts(const DrummerModel& model, double tip_radius);

  // Bit k is set when the tip sphere centred at `tip` (base frame) touches drum k (kit order).
  std::uint32_t touching(const KDL::Vector& tip) const;
  // Distance from the tip centre to the nearest drum solid (0 when touching one): the tip cannot touch a drum
  // before it has moved that far.
  double clearance(const KDL::Vector& tip) const;
  // Height of the tip centre above drum k's surface plane, in that drum's frame.
  double height(std::size_t k, const KDL::Vector& tip) const;
  std::size_t size() const { return drums_.size(); }
  const std::string& code(std::size_t k) const { return drums_[k].code; }
  // Kit index of a code, or size() when there is none.
  std::size_t indexOf(const std::string& code) const;
  double tipRadius() const { return tip_radius_; }

private:
  struct Solid
  {
    std::string code;
    KDL::Frame to_drum;  // base -> drum frame
    double radius = 0.0, depth = 0.0;
  };
  std::vector<Solid> drums_;
  double tip_radius_ = 0.0;
};

// How fast the tip of a stick can move along its trajectory, segment by segment (m/s): each segment's top joint
// speeds over the arm's lever arms. A tip some clearance away from every drum touches none before it can have moved
// that far: the samples before then need no forward kinematics. Bounds per segment, not one for the whole motion,
// let the slow stretches away from the drums go by in a few steps.
class TipReach
{
public:
  TipReach(const Arm& arm, const StickTrajectory& stick);
  // The time before which a tip `clearance` from every drum at time t touches none (1 um short of the clearance, for
  // the rounding of the transforms); infinity when it cannot get there before the trajectory ends, at rest.
  double clearUntil(double t, double clearance) const;

private:
  std::vector<double> start_;  // per segment: its start time, then the trajectory's end
  std::vector<double> speed_;  // per segment: the bound
};

// One contact of a tip with a drum found along a plan.
struct DetectedHit
{
  double time = 0.0;  // when the tip sphere first touches
  std::string drum, stick;
  bool through_surface = false;  // entered through the playing surface (not the side)
  double speed = 0.0;            // downward tip speed along the surface normal at that moment (m/s)
  double depth = 0.0;            // how far the planned tip centre then dips below the touching height (m)
  double time_inside = 0.0;      // how long the planned tip stays in the drum (s)
};

struct PlanCheckResult
{
  std::vector<DetectedHit> hits;
  std::size_t beats = 0;
  std::size_t matched = 0;        // beats with exactly one hit, on their drum, by their stick, in time
  double max_timing_error = 0.0;  // |hit - planned contact| over matched beats (s)
  double mean_timing_error = 0.0;
  double max_speed_error = 0.0;  // |speed - planned speed| (m/s)
  double max_depth = 0.0, max_time_inside = 0.0;
  double min_position_clearance = 1e9;  // rad to the nearest position limit over the whole plan
  std::string min_position_joint;
  double max_velocity_ratio = 0.0;  // max |q̇| / velocity limit
  std::string max_velocity_joint;
  double max_acceleration_ratio = 0.0;  // max |q̈| / acceleration limit
  std::string max_acceleration_joint;
  std::vector<std::string> problems;  // one line per missing, extra, wrong or late hit or broken limit

  bool ok() const { return problems.empty(); }
};

// Scans both sticks every `time_step` seconds (refining each contact by bisection to well under a
// microsecond) and compares the contacts with the plan's beats; a beat's hit must lie within `tolerance`
// of its planned contact time. Joint extremes come from the quintic segments exactly. Steps at which the tip
// cannot yet reach a drum (TipReach: its clearance against how fast it can move, segment by segment) are not
// computed: they would find nothing. skip_clear_steps false computes every step,
// the reference the tests hold the skipping to.
PlanCheckResult checkPlan(const DrummerModel& model, const StrikePlan& plan, double time_step = 5e-4,
                          double tolerance = 5e-4, bool skip_clear_steps = true);

class StrikePlanner;

// What the planner node sends: the plan of `tab`, checked by forward kinematics as `drum_tab check` checks it.
// At the edge of what it can play, the planner's own contact check on each candidate motion can let through a
// graze that a scan of the whole plan finds; such a plan is refused (PlanError "SOURCE: problem"), not sent.
StrikePlan checkedPlan(const StrikePlanner& planner, const drum_tabs::Tab& tab);

}  // namespace drum_motion
