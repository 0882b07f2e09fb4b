// A planned motion: one stick's quintic segments between its waypoints, and the plan sampled for the simulator.
#include "drum_motion/strike_planner.h"

#include <algorithm>
#include <stdexcept>

namespace drum_motion
{

using drum_description::QuinticSegment;

StickTrajectory::StickTrajectory(std::string side, std::vector<std::string> joints, const Waypoint& first)
  : side_(std::move(side))
  , joints_(std::move(joints))
  , waypoints_{ first }
{
}

void StickTrajectory::append(const Waypoint& to)
{
  const Waypoint& from = waypoints_.back();
  const double T = to.t - from.t;
  if (!(T > 1e-9))
    throw std::logic_error("StickTrajectory::append: waypoints must follow one another in time");
  std::vector<QuinticSegment> segment;
  for (unsigned int j = 0; j < from.q.rows(); ++j)
    segment.emplace_back(T, jointState(from, j), jointState(to, j));
  segments_.push_back(std::move(segment));
  waypoints_.push_back(to);
}

void StickTrajectory::hold(double until)
{
  if (until <= waypoints_.back().t + 1e-9)
    return;
  Waypoint rest = waypoints_.back();
  rest.t = until;
  rest.qd.data.setZero();
  rest.qdd.data.setZero();
  append(rest);
}

StickTrajectory::Place StickTrajectory::placeOf(double t) const
{
  if (t <= waypoints_.front().t)
    return { &waypoints_.front() };
  if (t >= waypoints_.back().t)
    return { &waypoints_.back() };
  const auto it = std::upper_bound(waypoints_.begin(), waypoints_.end(), t,
                                   [](double time, const Waypoint& w) { return time < w.t; });
  const std::size_t k = static_cast<std::size_t>(it - waypoints_.begin()) - 1;
  return { nullptr, k, t - waypoints_[k].t };
}

void StickTrajectory::state(double t, KDL::JntArray& q, KDL::JntArray& qd, KDL::JntArray& qdd) const
{
  const Place at = placeOf(t);
  if (at.rest)
  {
    q = at.rest->q;
    qd = at.rest->qd;
    qdd = at.rest->qdd;
    return;
  }
  const unsigned int n = waypoints_[at.k].q.rows();
  q.resize(n);
  qd.resize(n);
  qdd.resize(n);
  for (unsigned int j = 0; j < n; ++j)
  {
    const QuinticSegment& s = segments_[at.k][j];
    q(j) = s.position(at.tau);
    qd(j) = s.velocity(at.tau);
    qdd(j) = s.acceleration(at.tau);
  }
}

KDL::JntArray StickTrajectory::position(double t) const
{
  // As state() has it, without the velocities and accelerations: the contact checks ask for positions alone, at
  // every sample, and those cost them a quarter of their time.
  const Place at = placeOf(t);
  if (at.rest)
    return at.rest->q;
  KDL::JntArray q(waypoints_[at.k].q.rows());
  for (unsigned int j = 0; j < q.rows(); ++j)
    q.data(j) = segments_[at.k][j].position(at.tau);
  return q;
}

std::vector<std::string> StrikePlan::jointNames() const
{
  std::vector<std::string> names = left.jointNames();
  names.insert(names.end(), right.jointNames().begin(), right.jointNames().end());
  return names;
}

std::vector<TrajectorySample> StrikePlan::sample(double period) const
{
  // Waypoint times first: between two points every segment of both sticks is then a single quintic,
  // which the simulator's quintic Hermite interpolation rebuilds exactly from the points' states.
  // Waypoints closer than 0.1 ms merge (the plan is smooth there to far below a microradian).
  std::vector<double> waypoint_times{ 0.0, duration };
  for (const StickTrajectory* s : { &left, &right })
    for (const Waypoint& w : s->waypoints())
      if (w.t > 0.0 && w.t < duration)
        waypoint_times.push_back(w.t);
  std::sort(waypoint_times.begin(), waypoint_times.end());
  std::vector<double> kept;
  for (double t : waypoint_times)
    if (kept.empty() || t - kept.back() > 1e-4)
      kept.push_back(t);
  std::vector<double> times = kept;
  for (long k = 1; k * period < duration; ++k)
  {
    const double t = k * period;
    const auto it = std::lower_bound(kept.begin(), kept.end(), t);
    const double gap = std::min(it == kept.end() ? INFINITY : *it - t, it == kept.begin() ? INFINITY : t - *(it - 1));
    if (gap > 0.25 * period)  // no point crowds a waypoint
      times.push_back(t);
  }
  std::sort(times.begin(), times.end());

  std::vector<TrajectorySample> samples;
  samples.reserve(times.size());
  KDL::JntArray q, qd, qdd;
  for (double t : times)
  {
    TrajectorySample s;
    s.t = t;
    const std::size_t joints = left.jointNames().size() + right.jointNames().size();
    s.q.reserve(joints);
    s.qd.reserve(joints);
    s.qdd.reserve(joints);
    for (const StickTrajectory* stick : { &left, &right })
    {
      stick->state(t, q, qd, qdd);
      s.q.insert(s.q.end(), q.data.data(), q.data.data() + q.rows());
      s.qd.insert(s.qd.end(), qd.data.data(), qd.data.data() + qd.rows());
      s.qdd.insert(s.qdd.end(), qdd.data.data(), qdd.data.data() + qdd.rows());
    }
    samples.push_back(std::move(s));
  }
  return samples;
}

}  // namespace drum_motion
