// The strike planner: a tab in, one joint trajectory per stick out, such that the stick tip meets the
// playing surface exactly at every beat, moving down at the speed its loudness mark asks for, with
// quintic segments (continuous position, velocity and acceleration) inside every joint's position,
// velocity and acceleration limits. ROS-free; drum_planner_node wires it to topics and a service.
//
// Per stick, the trajectory runs through waypoints: the ready pose at t = 0; for every beat the start
// pose of its primitive, then the contact pose at the beat time with the contact velocity (tip moving
// along -normal at impactSpeedOf(velocity)) and a contact acceleration that turns the tip around (so that
// the planned tip dips only briefly below the surface, where the drum stops the real one); the end pose
// (= start pose), a smooth transition to the next primitive or, when beats come too fast for that, one
// apex straight from one contact to the next; finally back to the ready pose. Every candidate motion
// is checked by forward kinematics: the tip enters a drum only at a beat, on the beat's drum.
#pragma once

#include "drum_description/error.h"
#include "drum_description/quintic.h"
#include "drum_motion/drummer_model.h"
#include "drum_motion/motion_primitives.h"
#include "drum_tabs/tab.h"

#include <array>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace drum_motion
{

// A tab the planner cannot play; what() names the beat: "SOURCE:LINE:COL: beat 17, SD at 3.250 s, right
// stick: needs 5.1 rad/s at right_w1, limit 4.0".
using PlanError = drum_description::Error<struct PlanErrorTag>;

// The planner's parameters; config/planner.yaml documents each once and drum_planner reads them as
// private parameters of the same names.
struct PlannerParams
{
  double sample_period = 0.005;       // s between trajectory points (every waypoint is a point too)
  double time_advance = 0.0;          // s: lag compensation, every contact is planned this early
  double extra_depth = 0.0;           // m: lag compensation, the planned contact lies this far below the surface
  double contact_deceleration = 9.0;  // m/s^2: upward tip acceleration through each contact (limits the dip)
  double velocity_scale = 1.0;        // fraction of every joint's velocity limit the plan may use
  double acceleration_scale = 1.0;    // fraction of every joint's acceleration limit the plan may use
  double position_margin = 0.02;      // rad every joint keeps from its position limits
  double transition_time = 0.6;       // s of a rest-to-rest move between poses when there is time for it
  double touch_margin = 0.001;        // m the tip keeps from every drum but at a beat
  double touch_check_period = 0.001;  // s between the samples of that check along each candidate motion

  static const std::vector<std::string>& names();
  // Keys of config/planner.yaml that drum_planner reads itself (fromYaml skips them).
  static const std::vector<std::string>& nodeKeys();
  double get(const std::string& name) const;
  // Throws std::invalid_argument naming the parameter for an unknown name or a value out of range.
  void set(const std::string& name, double value);
  // A YAML map of these names (config/planner.yaml); other keys than these and nodeKeys() are errors
  // naming the file, line and column.
  static PlannerParams fromYaml(const std::string& text, const std::string& source);
  static PlannerParams fromFile(const std::string& path);
};

struct Waypoint
{
  double t = 0.0;
  KDL::JntArray q, qd, qdd;

  Waypoint() = default;
  Waypoint(const Waypoint&) = default;
  Waypoint& operator=(const Waypoint&) = default;
  // Moves hand the joint values over. KDL::JntArray declares a copy constructor and no move, so a Waypoint moved
  // (into a candidate motion, or by a vector that grows) copied its three arrays: a sixth of the planner's
  // instructions were those copies and their frees.
  Waypoint(Waypoint&& other) noexcept : t(other.t) { swapValues(other); }
  Waypoint& operator=(Waypoint&& other) noexcept
  {
    t = other.t;
    swapValues(other);
    return *this;
  }

private:
  void swapValues(Waypoint& other) noexcept
  {
    q.data.swap(other.q.data);
    qd.data.swap(other.qd.data);
    qdd.data.swap(other.qdd.data);
  }
};

// Joint j of a waypoint. Through Eigen's inline access: KDL's JntArray::operator() is a call into its library, and
// the planner's loops over the joints of its candidate motions made a fifteenth of its instructions of those calls.
inline drum_description::JointState1 jointState(const Waypoint& w, unsigned int j)
{
  return { w.q.data(j), w.qd.data(j), w.qdd.data(j) };
}

// One stick's joint trajectory: quintic segments between consecutive waypoints, at rest before the first
// and after the last.
class StickTrajectory
{
public:
  StickTrajectory() = default;
  StickTrajectory(std::string side, std::vector<std::string> joints, const Waypoint& first);

  void append(const Waypoint& to);  // to.t must be later than the last waypoint's
  void hold(double until);          // stay at rest at the last waypoint until `until`

  const std::string& side() const { return side_; }
  const std::vector<std::string>& jointNames() const { return joints_; }
  const std::vector<Waypoint>& waypoints() const { return waypoints_; }
  // segments()[k][j]: joint j from waypoint k to k + 1.
  const std::vector<std::vector<drum_description::QuinticSegment>>& segments() const { return segments_; }
  double endTime() const { return waypoints_.back().t; }

  void state(double t, KDL::JntArray& q, KDL::JntArray& qd, KDL::JntArray& qdd) const;
  KDL::JntArray position(double t) const;

private:
  // Where t falls: at rest at the first or last waypoint (`rest`), else `tau` into segment `k`.
  struct Place
  {
    const Waypoint* rest = nullptr;
    std::size_t k = 0;
    double tau = 0.0;
  };
  Place placeOf(double t) const;

  std::string side_;
  std::vector<std::string> joints_;
  std::vector<Waypoint> waypoints_;
  std::vector<std::vector<drum_description::QuinticSegment>> segments_;
};

// A beat as planned: which tab beat, when the planned tip crosses the surface, how fast.
struct PlannedBeat
{
  std::size_t index = 0;      // into Tab::beats
  double beat_time = 0.0;     // the tab's time
  double contact_time = 0.0;  // the contact waypoint: beat_time - time_advance
  double surface_time = 0.0;  // when the planned tip sphere reaches the surface: contact_time, earlier
                              // when extra_depth puts the contact below the surface
  std::string drum, stick;
  double speed = 0.0;  // downward tip speed at contact, m/s
};

struct TrajectorySample
{
  double t = 0.0;
  std::vector<double> q, qd, qdd;  // in jointNames() order
};

struct StrikePlan
{
  std::string title;
  double duration = 0.0;  // s from t = 0 until both arms rest at the ready pose and the tab has ended
  StickTrajectory left, right;
  std::vector<PlannedBeat> beats;

  const StickTrajectory& stick(const std::string& side) const { return side == "left" ? left : right; }
  // left_s0..left_w2, right_s0..right_w2
  std::vector<std::string> jointNames() const;
  // Points every `period` seconds plus at every waypoint of either stick (so that a quintic Hermite
  // interpolation between the points reproduces the plan exactly) and at the end; a grid point within a
  // quarter period of a waypoint gives way to it, so points are 0.1 ms to 1.25 periods apart.
  std::vector<TrajectorySample> sample(double period) const;
};

class StrikePlanner
{
public:
  // Throws PrimitivesError when the primitives do not fit the model (checked by forward kinematics),
  // std::invalid_argument for bad parameters.
  StrikePlanner(std::shared_ptr<const DrummerModel> model, MotionPrimitives primitives, PlannerParams params = {});

  // Throws PlanError naming the first beat that cannot be played. Not for two threads at once, nor beside any other
  // use of the model's arms: KDL's joints keep the last pose they worked out.
  StrikePlan plan(const drum_tabs::Tab& tab) const;

  const DrummerModel& model() const;
  const MotionPrimitives& primitives() const;
  const PlannerParams& params() const;

  // A drum's stroke at a loudness mark. The contact state: pose, joint velocity (tip moving along
  // -normal at the mark's impact speed) and joint acceleration (tip accelerating up along the normal at
  // `deceleration`). The bottom of the planned dip below the surface that follows (at rest, `dip` below,
  // `bottom.t` after the contact; the drum stops the real tip before it). The natural durations of the
  // down stroke (start pose at rest -> contact) and of the up stroke (bottom -> end pose at rest): the
  // shortest that keep the joints within 95% of their limits.
  struct Stroke
  {
    Waypoint contact;  // t = 0
    Waypoint bottom;   // t = time after the contact
    double speed = 0.0;
    double deceleration = 0.0;
    double dip = 0.0;
    double down_time = 0.0;
    double up_time = 0.0;
  };
  const Stroke& stroke(const std::string& drum, drum_tabs::Mark mark) const;

  struct Impl;

private:
  std::shared_ptr<const Impl> impl_;  // immutable once built but for a memo of its lifts: copies of a planner share it
};

}  // namespace drum_motion
