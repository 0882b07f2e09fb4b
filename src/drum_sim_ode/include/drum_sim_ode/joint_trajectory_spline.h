// Joint trajectories and their interpolation, as joint_trajectory_controller does it: between two points a
// quintic Hermite polynomial when every point has positions, velocities and accelerations, a cubic one when
// they have positions and velocities, and a straight line when they have positions only (the segments of
// drum_description/quintic.h, which the strike planner plans with). Knows nothing of ROS
// (the node converts trajectory_msgs/JointTrajectory into JointTrajectory) nor of ODE.
#pragma once

#include "drum_description/error.h"
#include "drum_description/quintic.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace drum_sim_ode
{

struct TrajectoryPoint
{
  int64_t time_from_start_ns = 0;
  std::vector<double> positions;      // rad, one per joint name
  std::vector<double> velocities;     // rad/s, empty or one per joint name
  std::vector<double> accelerations;  // rad/s^2, empty or one per joint name
};

struct JointTrajectory
{
  std::vector<std::string> joint_names;
  std::vector<TrajectoryPoint> points;
};

// Why a trajectory was refused; what() is one line meant for a log and for TrialDone.message.
using TrajectoryError = drum_description::Error<struct TrajectoryErrorTag>;

// The position range a trajectory point must stay inside.
struct JointBounds
{
  std::string name;
  double lower = 0.0;
  double upper = 0.0;
};

// Throws TrajectoryError naming the first problem: no joints or points, unknown or repeated joint names,
// point sizes that do not match the names, NaN or infinite values, times that are negative or do not
// strictly increase, accelerations without velocities, or positions outside the joint's bounds.
inline void validateTrajectory(const JointTrajectory& trajectory, const std::vector<JointBounds>& bounds)
{
  auto fail = [](const std::string& message) { throw TrajectoryError(message); };
  if (trajectory.joint_names.empty())
    fail("the trajectory names no joints");
  if (trajectory.points.empty())
    fail("the trajectory has no points");
  std::vector<const JointBounds*> joint(trajectory.joint_names.size(), nullptr);
  std::set<std::string> seen;
  for (std::size_t j = 0; j < trajectory.joint_names.size(); ++j)
  {
    const std::string& name = trajectory.joint_names[j];
    for (const JointBounds& b : bounds)
      if (b.name == name)
        joint[j] = &b;
    if (!joint[j])
    {
      std::string known;
      for (const JointBounds& b : bounds)
        known += (known.empty() ? "" : " ") + b.name;
      fail("unknown joint '" + name + "' (known: " + known + ")");
    }
    if (!seen.insert(name).second)
      fail("joint '" + name + "' is named twice");
  }
  const std::size_t n = trajectory.joint_names.size();
  const bool has_velocities = !trajectory.points.front().velocities.empty();
  const bool has_accelerations = !trajectory.points.front().accelerations.empty();
  int64_t previous_time = -1;
  for (std::size_t k = 0; k < trajectory.points.size(); ++k)
  {
    const TrajectoryPoint& p = trajectory.points[k];
    const std::string at = "point " + std::to_string(k);
    if (p.positions.size() != n)
      fail(at + " has " + std::to_string(p.positions.size()) + " positions for " + std::to_string(n) + " joints");
    if (p.velocities.size() != (has_velocities ? n : 0))
      fail(at + " has " + std::to_string(p.velocities.size()) + " velocities; every point needs " +
           std::to_string(has_velocities ? n : 0) + " (as the first point)");
    if (p.accelerations.size() != (has_accelerations ? n : 0))
      fail(at + " has " + std::to_string(p.accelerations.size()) + " accelerations; every point needs " +
           std::to_string(has_accelerations ? n : 0) + " (as the first point)");
    if (has_accelerations && !has_velocities)
      fail("the points have accelerations but no velocities");
    if (p.time_from_start_ns < 0)
      fail(at + " has a negative time_from_start");
    if (p.time_from_start_ns <= previous_time)
      fail(at + ": time_from_start does not increase (" + std::to_string(p.time_from_start_ns * 1e-9) + " s after " +
           std::to_string(previous_time * 1e-9) + " s)");
    previous_time = p.time_from_start_ns;
    for (std::size_t j = 0; j < n; ++j)
    {
      const std::string what = at + " joint '" + trajectory.joint_names[j] + "'";
      if (!std::isfinite(p.positions[j]) || (has_velocities && !std::isfinite(p.velocities[j])) ||
          (has_accelerations && !std::isfinite(p.accelerations[j])))
        fail(what + " has a value that is NaN or infinite");
      if (p.positions[j] < joint[j]->lower || p.positions[j] > joint[j]->upper)
      {
        std::ostringstream out;
        out << what << " position " << p.positions[j] << " is outside the joint limits [" << joint[j]->lower << ", "
            << joint[j]->upper << "]";
        fail(out.str());
      }
    }
  }
}

enum class Interpolation
{
  Linear,
  Cubic,
  Quintic
};

// A validated trajectory made continuous in time. Time 0 is time_from_start 0. When the first point comes
// after time 0, the first segment starts at `start_positions` at rest (the reference the robot was holding).
// Before time 0 the spline gives the start, after the last point it holds the last point at rest.
class JointTrajectorySpline
{
public:
  JointTrajectorySpline() = default;

  // `trajectory` must have passed validateTrajectory; start_positions has one entry per joint name.
  JointTrajectorySpline(const JointTrajectory& trajectory, const std::vector<double>& start_positions)
    : joint_names_(trajectory.joint_names)
  {
    const std::size_t n = joint_names_.size();
    if (start_positions.size() != n)
      throw TrajectoryError("JointTrajectorySpline: start_positions has the wrong size");
    const TrajectoryPoint& first = trajectory.points.front();
    interpolation_ = !first.accelerations.empty() ? Interpolation::Quintic
                     : !first.velocities.empty()  ? Interpolation::Cubic
                                                  : Interpolation::Linear;
    TrajectoryPoint start;
    start.time_from_start_ns = 0;
    start.positions = start_positions;
    start.velocities.assign(n, 0.0);
    start.accelerations.assign(n, 0.0);
    knots_.reserve(trajectory.points.size() + 1);
    if (first.time_from_start_ns > 0)
      knots_.push_back(start);
    for (const TrajectoryPoint& p : trajectory.points)
    {
      TrajectoryPoint k = p;
      k.velocities.resize(n, 0.0);
      k.accelerations.resize(n, 0.0);
      knots_.push_back(std::move(k));
    }
    segments_.resize(knots_.size() > 1 ? (knots_.size() - 1) * n : 0);
    for (std::size_t s = 0; s + 1 < knots_.size(); ++s)
    {
      const TrajectoryPoint& a = knots_[s];
      const TrajectoryPoint& b = knots_[s + 1];
      const double T = (b.time_from_start_ns - a.time_from_start_ns) * 1e-9;
      for (std::size_t j = 0; j < n; ++j)
      {
        drum_description::QuinticSegment& seg = segments_[s * n + j];
        switch (interpolation_)
        {
          case Interpolation::Quintic:
            seg = drum_description::QuinticSegment(T, { a.positions[j], a.velocities[j], a.accelerations[j] },
                                                   { b.positions[j], b.velocities[j], b.accelerations[j] });
            break;
          case Interpolation::Cubic:
            seg = drum_description::QuinticSegment::cubic(T, a.positions[j], a.velocities[j], b.positions[j],
                                                          b.velocities[j]);
            break;
          case Interpolation::Linear:
            seg = drum_description::QuinticSegment::linear(T, a.positions[j], b.positions[j]);
            break;
        }
      }
    }
  }

  const std::vector<std::string>& jointNames() const { return joint_names_; }
  std::size_t size() const { return joint_names_.size(); }
  Interpolation interpolation() const { return interpolation_; }
  // time_from_start of the last point.
  int64_t durationNs() const { return knots_.empty() ? 0 : knots_.back().time_from_start_ns; }

  // Reference of every joint at t_ns after time_from_start 0; q, qd, qdd each hold size() values.
  void sample(int64_t t_ns, double* q, double* qd, double* qdd) const
  {
    const std::size_t n = size();
    if (knots_.empty())
      return;
    const TrajectoryPoint& front = knots_.front();
    const TrajectoryPoint& back = knots_.back();
    if (t_ns < front.time_from_start_ns || t_ns >= back.time_from_start_ns)
    {
      // Outside the knots the reference rests at the nearer end (and moves as the point says exactly on it).
      const bool before = t_ns < front.time_from_start_ns;
      const TrajectoryPoint& k = before ? front : back;
      const bool on_knot = !before && t_ns == back.time_from_start_ns;
      for (std::size_t j = 0; j < n; ++j)
      {
        q[j] = k.positions[j];
        qd[j] = on_knot ? k.velocities[j] : 0.0;
        qdd[j] = on_knot ? k.accelerations[j] : 0.0;
      }
      return;
    }
    // Calls come in time order at every physics step: start looking from the last segment used.
    std::size_t s = cursor_ < knots_.size() - 1 ? cursor_ : 0;
    if (t_ns < knots_[s].time_from_start_ns)
      s = 0;
    while (t_ns >= knots_[s + 1].time_from_start_ns)
      ++s;
    cursor_ = s;
    const double tau = (t_ns - knots_[s].time_from_start_ns) * 1e-9;
    for (std::size_t j = 0; j < n; ++j)
    {
      const drum_description::QuinticSegment& seg = segments_[s * n + j];
      q[j] = seg.position(tau);
      qd[j] = seg.velocity(tau);
      qdd[j] = seg.acceleration(tau);
    }
  }

private:
  std::vector<std::string> joint_names_;
  Interpolation interpolation_ = Interpolation::Linear;
  std::vector<TrajectoryPoint> knots_;  // the points, preceded by the start when the first comes later
  std::vector<drum_description::QuinticSegment> segments_;  // segment-major: segments_[segment * size() + joint]
  mutable std::size_t cursor_ = 0;
};

}  // namespace drum_sim_ode
