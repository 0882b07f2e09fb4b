#include "drum_motion/plan_check.h"

#include "drum_motion/strike_planner.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <limits>
#include <map>

namespace drum_motion
{

DrumContacts::DrumContacts(const DrummerModel& model, double tip_radius) : tip_radius_(tip_radius)
{
  for (const auto& drum : model.kit().drums())
    drums_.push_back({ drum.code, model.drumFrame(drum).Inverse(), drum.radius, drum.shell_depth });
}

std::uint32_t DrumContacts::touching(const KDL::Vector& tip) const
{
  // The region under a playing surface counts as the drum whatever its shell depth: a tip below a
  // cymbal means the stick passes through it, and a planned tip dipping below the surface after a
  // beat stays "in" the drum until it comes back up through the surface.
  std::uint32_t mask = 0;
  for (std::size_t k = 0; k < drums_.size(); ++k)
  {
    const KDL::Vector local = drums_[k].to_drum * tip;
    if (local.z() <= tip_radius_ && std::hypot(local.x(), local.y()) <= drums_[k].radius + tip_radius_)
      mask |= 1u << k;
  }
  return mask;
}

double DrumContacts::clearance(const KDL::Vector& tip) const
{
  double nearest = std::numeric_limits<double>::infinity();
  for (const Solid& drum : drums_)
  {
    const KDL::Vector local = drum.to_drum * tip;
    const double above = std::max(0.0, local.z() - tip_radius_);
    const double outside = std::max(0.0, std::hypot(local.x(), local.y()) - (drum.radius + tip_radius_));
    nearest = std::min(nearest, std::hypot(above, outside));
  }
  return nearest;
}

double DrumContacts::height(std::size_t k, const KDL::Vector& tip) const
{
  return (drums_[k].to_drum * tip).z();
}

std::size_t DrumContacts::indexOf(const std::string& code) const
{
  for (std::size_t k = 0; k < drums_.size(); ++k)
    if (drums_[k].code == code)
      return k;
  return drums_.size();
}

namespace
{

std::string line(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
std::string line(const char* fmt, ...)
{
  char buf[256];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, args);
  va_end(args);
  return buf;
}

}  // namespace

TipReach::TipReach(const Arm& arm, const StickTrajectory& stick)
{
  const auto& waypoints = stick.waypoints();
  for (std::size_t k = 0; k < stick.segments().size(); ++k)
  {
    double speed = 0.0;
    for (unsigned int j = 0; j < arm.size(); ++j)
      speed += stick.segments()[k][j].maxAbsVelocity() * arm.leverArms()[j];
    start_.push_back(waypoints[k].t);
    speed_.push_back(speed);
  }
  start_.push_back(stick.endTime());
}

double TipReach::clearUntil(double t, double clearance) const
{
  double budget = clearance - 1e-6;
  if (budget <= 0.0)
    return t;
  // The segment that holds t, then on along the segments until the tip could have moved `budget`.
  std::size_t k = std::upper_bound(start_.begin(), start_.end() - 1, t) - start_.begin();
  k = k == 0 ? 0 : k - 1;
  for (double now = t; k < speed_.size(); ++k)
  {
    const double span = start_[k + 1] - now;
    if (speed_[k] * span >= budget)
      return now + budget / speed_[k];
    budget -= speed_[k] * span;
    now = start_[k + 1];
  }
  return std::numeric_limits<double>::infinity();
}

PlanCheckResult checkPlan(const DrummerModel& model, const StrikePlan& plan, double time_step, double tolerance,
                          bool skip_clear_steps)
{
  PlanCheckResult r;
  r.beats = plan.beats.size();

  for (const StickTrajectory* stick : { &plan.left, &plan.right })
  {
    const Arm& arm = model.arm(stick->side());
    const DrumContacts drums(model, arm.tipRadius());
    const auto tipAt = [&](double t) { return arm.tipFrame(stick->position(t)).p; };

    // Joint extremes, exactly from the segments.
    for (const auto& segment : stick->segments())
      for (unsigned int j = 0; j < segment.size(); ++j)
      {
        const JointLimits& l = arm.limits()[j];
        const double clearance = std::min(segment[j].minPosition() - l.lower, l.upper - segment[j].maxPosition());
        if (clearance < r.min_position_clearance)
        {
          r.min_position_clearance = clearance;
          r.min_position_joint = l.name;
        }
        const double v = segment[j].maxAbsVelocity() / l.velocity;
        if (v > r.max_velocity_ratio)
        {
          r.max_velocity_ratio = v;
          r.max_velocity_joint = l.name;
        }
        const double a = segment[j].maxAbsAcceleration() / l.acceleration;
        if (a > r.max_acceleration_ratio)
        {
          r.max_acceleration_ratio = a;
          r.max_acceleration_joint = l.name;
        }
      }

    // Contacts: every drum the tip sphere starts touching, refined by bisection.
    std::map<std::size_t, std::size_t> open;  // drum -> index of its hit in r.hits while the tip is inside
    std::uint32_t previous = drums.touching(tipAt(0.0));
    if (previous)
      r.problems.push_back(line("the %s tip starts inside a drum", stick->side().c_str()));
    const TipReach reach(arm, *stick);
    const long n = static_cast<long>(std::ceil(plan.duration / time_step));
    double t_prev = 0.0;
    double clear_until = -1.0;  // no drum can be touched before then
    for (long i = 1; i <= n; ++i)
    {
      const double t = std::min(plan.duration, i * time_step);
      if (t < clear_until)
      {
        t_prev = t;  // previous stays 0: the step is known to touch nothing
        continue;
      }
      const KDL::Vector tip = tipAt(t);
      const std::uint32_t now = drums.touching(tip);
      for (std::size_t k = 0; k < drums.size(); ++k)
      {
        const std::uint32_t bit = 1u << k;
        if ((now & bit) && !(previous & bit))
        {
          double lo = t_prev, hi = t;  // not touching at lo, touching at hi
          for (int it = 0; it < 40; ++it)
          {
            const double mid = 0.5 * (lo + hi);
            ((drums.touching(tipAt(mid)) & bit) ? hi : lo) = mid;
          }
          DetectedHit hit;
          hit.time = hi;
          hit.drum = drums.code(k);
          hit.stick = stick->side();
          hit.through_surface = drums.height(k, tipAt(hi)) > arm.tipRadius() - 1e-4;
          KDL::JntArray q, qd, qdd;
          stick->state(hi, q, qd, qdd);
          const Eigen::Matrix3Xd jac = arm.tipJacobian(q);
          const KDL::Vector v(jac.row(0).dot(qd.data), jac.row(1).dot(qd.data), jac.row(2).dot(qd.data));
          const drum_description::Drum* drum = model.kit().find(hit.drum);
          hit.speed = -KDL::dot(model.drumFrame(*drum).M.UnitZ(), v);
          open[k] = r.hits.size();
          r.hits.push_back(hit);
        }
        if (now & bit)
        {
          DetectedHit& hit = r.hits[open[k]];
          hit.depth = std::max(hit.depth, arm.tipRadius() - drums.height(k, tip));
          hit.time_inside = t - hit.time;
        }
      }
      if (skip_clear_steps && !now)
        clear_until = reach.clearUntil(t, drums.clearance(tip));
      previous = now;
      t_prev = t;
    }
    if (previous)
      r.problems.push_back(line("the %s tip ends inside a drum", stick->side().c_str()));
  }

  // Each hit belongs to the nearest planned beat of its stick; each beat must get exactly one, on its drum,
  // within the tolerance of the time the planned tip reaches the surface.
  std::vector<std::vector<const DetectedHit*>> assigned(plan.beats.size());
  for (const DetectedHit& hit : r.hits)
  {
    std::size_t best = plan.beats.size();
    for (std::size_t b = 0; b < plan.beats.size(); ++b)
      if (plan.beats[b].stick == hit.stick &&
          (best == plan.beats.size() ||
           std::abs(plan.beats[b].surface_time - hit.time) < std::abs(plan.beats[best].surface_time - hit.time)))
        best = b;
    if (best == plan.beats.size())
      r.problems.push_back(
          line("%s stick hits %s at %.4f s with no beat to play", hit.stick.c_str(), hit.drum.c_str(), hit.time));
    else
      assigned[best].push_back(&hit);
  }
  double error_sum = 0.0;
  for (std::size_t b = 0; b < plan.beats.size(); ++b)
  {
    const PlannedBeat& beat = plan.beats[b];
    const std::string name = line("beat %zu (%s at %.3f s, %s stick)", beat.index + 1, beat.drum.c_str(),
                                  beat.beat_time, beat.stick.c_str());
    if (assigned[b].size() != 1)
    {
      r.problems.push_back(line("%s: %zu hits instead of 1", name.c_str(), assigned[b].size()));
      continue;
    }
    const DetectedHit& hit = *assigned[b].front();
    const double error = std::abs(hit.time - beat.surface_time);
    if (hit.drum != beat.drum)
      r.problems.push_back(line("%s: hits %s instead", name.c_str(), hit.drum.c_str()));
    else if (!hit.through_surface)
      r.problems.push_back(line("%s: the tip enters the drum from the side", name.c_str()));
    else if (error > tolerance)
      r.problems.push_back(line("%s: the tip reaches the surface %.3f ms off", name.c_str(), 1000.0 * error));
    else
    {
      ++r.matched;
      error_sum += error;
      r.max_timing_error = std::max(r.max_timing_error, error);
      r.max_speed_error = std::max(r.max_speed_error, std::abs(hit.speed - beat.speed));
      r.max_depth = std::max(r.max_depth, hit.depth);
      r.max_time_inside = std::max(r.max_time_inside, hit.time_inside);
    }
  }
  r.mean_timing_error = r.matched ? error_sum / static_cast<double>(r.matched) : 0.0;
  if (r.min_position_clearance < 0.0)
    r.problems.push_back(
        line("%s leaves its position limits by %.4f rad", r.min_position_joint.c_str(), -r.min_position_clearance));
  if (r.max_velocity_ratio > 1.0 + 1e-9)
    r.problems.push_back(
        line("%s reaches %.1f%% of its velocity limit", r.max_velocity_joint.c_str(), 100.0 * r.max_velocity_ratio));
  if (r.max_acceleration_ratio > 1.0 + 1e-9)
    r.problems.push_back(line("%s reaches %.1f%% of its acceleration limit", r.max_acceleration_joint.c_str(),
                              100.0 * r.max_acceleration_ratio));
  return r;
}

StrikePlan checkedPlan(const StrikePlanner& planner, const drum_tabs::Tab& tab)
{
  StrikePlan plan = planner.plan(tab);
  const PlanCheckResult fk = checkPlan(planner.model(), plan);
  if (!fk.ok())
    throw PlanError(tab.source + ": " + fk.problems.front() + " (forward kinematics of the planned trajectory)");
  return plan;
}

}  // namespace drum_motion
