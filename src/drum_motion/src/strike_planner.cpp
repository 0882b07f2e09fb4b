// The strike planner: per stick, the waypoints of every beat's primitive, the transitions between them and the
// checks that keep each motion inside the limits and off the drums (the plan's sampling is strike_plan.cpp).
#include "drum_motion/strike_planner.h"

#include "drum_motion/plan_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <iterator>
#include <map>
#include <tuple>

namespace drum_motion
{

using drum_description::QuinticSegment;

namespace
{

constexpr double kContactLoad = 0.9;     // share of an acceleration limit the contact acceleration may take
constexpr double kStrokeLoad = 0.95;     // share of the limits a natural stroke may take
constexpr double kLiftClearance = 0.02;  // m a lifted transition keeps the tip above the drums it passes

// How hard a motion works the joints: the largest share of a velocity or acceleration limit it uses
// (> 1: infeasible), and what to say about the worst joint (put in words only when asked: most loads are
// compared, never shown).
struct Load
{
  enum class Worst
  {
    None,
    NoTime,
    Velocity,
    Acceleration,
    Position
  };
  double ratio = 0.0;
  bool position_ok = true;
  Worst worst = Worst::None;
  double needed = 0.0, limit = 0.0;
  const std::string* joint = nullptr;

  bool feasible() const { return position_ok && ratio <= 1.0 + 1e-9; }
  double badness() const { return position_ok ? ratio : 1e3 + ratio; }
  void set(Worst kind, double value, const std::string& name, double bound)
  {
    worst = kind;
    needed = value;
    joint = &name;
    limit = bound;
  }
  // "needs 5.10 rad/s at right_w1, limit 4.00"
  std::string what() const;
};

Waypoint restAt(double t, const KDL::JntArray& q)
{
  Waypoint w;
  w.t = t;
  w.q = q;
  w.qd = KDL::JntArray(q.rows());
  w.qdd = KDL::JntArray(q.rows());
  return w;
}

std::string Load::what() const
{
  const char* fmt = nullptr;
  switch (worst)
  {
    case Worst::None:
      return "is within every limit";
    case Worst::NoTime:
      return "has no time to move";
    case Worst::Velocity:
      fmt = "needs %.2f rad/s at %s, limit %.2f";
      break;
    case Worst::Acceleration:
      fmt = "needs %.2f rad/s^2 at %s, limit %.2f";
      break;
    case Worst::Position:
      fmt = "needs %.3f rad at %s, limit %.3f";
      break;
  }
  char buf[160];
  std::snprintf(buf, sizeof buf, fmt, needed, joint->c_str(), limit);
  return buf;
}

bool samePose(const KDL::JntArray& a, const KDL::JntArray& b)
{
  return (a.data - b.data).cwiseAbs().maxCoeff() < 1e-9;
}

// Waypoints through `poses` from `from` to `to` (both kept as they are, `to` not returned): each pose gets
// a share of the time that grows with the square root of its largest acceleration-weighted joint move
// (the shape of a rest-to-rest move's duration), and each joint passes it at the harmonic mean of the
// chord slopes on either side when it moves the same way on both (monotone cubic interpolation), else at
// rest, decelerating like a thrown stick at its top by `gamma` of the parabola through its neighbours.
std::vector<Waypoint> through(const Arm& arm, const Waypoint& from, const std::vector<KDL::JntArray>& poses,
                              const Waypoint& to, double gamma = 0.0, const std::vector<double>* shares = nullptr,
                              double pace = 1.0)
{
  std::vector<const KDL::JntArray*> chain;
  chain.reserve(poses.size() + 2);  // the vectors of this function are sized up front: it runs for every candidate
  chain.push_back(&from.q);
  for (const KDL::JntArray& p : poses)
    chain.push_back(&p);
  chain.push_back(&to.q);
  std::vector<double> weight;
  weight.reserve(chain.size());
  double total = 0.0;
  for (std::size_t k = 1; k < chain.size(); ++k)
  {
    double w = 0.05;
    for (unsigned int j = 0; j < arm.size(); ++j)
      w = std::max(w, std::sqrt(std::abs(chain[k]->data(j) - chain[k - 1]->data(j)) / arm.limits()[j].acceleration));
    if (shares)
      w = (*shares)[k - 1];
    weight.push_back(w);
    total += w;
  }
  std::vector<double> times;
  times.reserve(chain.size());
  times.push_back(from.t);
  for (double w : weight)
    times.push_back(times.back() + (to.t - from.t) * w / total);
  std::vector<Waypoint> out;
  out.reserve(chain.size());
  for (std::size_t k = 1; k + 1 < chain.size(); ++k)
  {
    Waypoint w = restAt(times[k], *chain[k]);
    for (unsigned int j = 0; j < arm.size(); ++j)
    {
      const double s1 = (chain[k]->data(j) - chain[k - 1]->data(j)) / (times[k] - times[k - 1]);
      const double s2 = (chain[k + 1]->data(j) - chain[k]->data(j)) / (times[k + 1] - times[k]);
      if (s1 * s2 > 0.0)
        w.qd.data(j) = pace * 2.0 * s1 * s2 / (s1 + s2);
      else
      {
        const double span = times[k + 1] - times[k - 1];
        w.qdd.data(j) =
            -gamma * 8.0 * (chain[k]->data(j) - 0.5 * (chain[k - 1]->data(j) + chain[k + 1]->data(j))) / (span * span);
      }
    }
    out.push_back(w);
  }
  return out;
}

}  // namespace

struct StrikePlanner::Impl
{
  std::shared_ptr<const DrummerModel> model_ptr;
  const DrummerModel& model;
  const MotionPrimitives primitives;
  const PlannerParams params;
  std::map<std::string, std::array<Stroke, 3>> strokes;  // drum -> per Mark
  std::map<std::string, DrumContacts> contacts;          // side -> the drums as its tip meets them

  // Poses that above() lifted, kept for the planner's life: a dataset's tabs change between the same drums again
  // and again, and each lift is tens of inverse-kinematics steps (most of the planning time of a drum change).
  // A lift is a function of the arm, the pose and the height, so a kept one is the one that would be worked out.
  // No lock: a planner is for one thread at a time (StrikePlanner::plan).
  using LiftKey = std::tuple<std::string, std::vector<double>, double>;  // side, pose, height of the tip
  static constexpr std::size_t kMaxLifts = 20000;                        // about 5 MB
  mutable std::map<LiftKey, KDL::JntArray> lifted;

  Impl(std::shared_ptr<const DrummerModel> m, MotionPrimitives p, const PlannerParams& pp)
    : model_ptr(std::move(m))
    , model(*model_ptr)
    , primitives(std::move(p))
    , params(pp)
  {
    for (const std::string side : { "left", "right" })
      contacts.emplace(side, DrumContacts(model, model.arm(side).tipRadius() + params.touch_margin));
    for (const auto& drum : model.kit().drums())
    {
      const MotionPrimitive& prim = primitives.of(drum.code);
      const Arm& arm = model.arm(prim.stick);
      for (drum_tabs::Mark mark : kMarks)
        strokes[drum.code][indexOf(mark)] = makeStroke(arm, prim, mark);
    }
  }

  double velocityLimit(const Arm& arm, unsigned int j) const
  {
    return arm.limits()[j].velocity * params.velocity_scale;
  }
  double accelerationLimit(const Arm& arm, unsigned int j) const
  {
    return arm.limits()[j].acceleration * params.acceleration_scale;
  }

  // The largest a <= `wanted` with |a u_j - b_j| within kContactLoad of every acceleration limit.
  double turnAround(const Arm& arm, const KDL::JntArray& u, const KDL::JntArray& b, double wanted) const
  {
    double a = wanted;
    for (unsigned int j = 0; j < arm.size(); ++j)
    {
      const double limit = kContactLoad * accelerationLimit(arm, j);
      if (std::abs(u(j)) > 1e-12)
        a = std::min(a, u(j) > 0 ? (limit + b(j)) / u(j) : (b(j) - limit) / u(j));
    }
    return std::max(a, 0.0);
  }

  Stroke makeStroke(const Arm& arm, const MotionPrimitive& prim, drum_tabs::Mark mark) const
  {
    Stroke s;
    s.speed = drum_tabs::impactSpeedOf(drum_tabs::velocityOf(mark));
    KDL::JntArray q = prim.contact;
    if (params.extra_depth > 0.0)
      q = MotionPrimitives::alongLine(arm, q, -prim.normal, params.extra_depth);
    // Through the contact the tip moves down at the impact speed and already accelerates upward at `a`
    // (q̈ = a u - b, where b cancels J̇q̇), and keeps doing so down to the bottom of a short dip, at rest
    // v/a later and v²/2a deeper: the sharpest turn-around the joints allow, so that the planned tip
    // stays below the surface, pressing the real stick onto the drum, as briefly as possible.
    const KDL::JntArray qd = weightedTipInverse(arm, q, -prim.normal * s.speed);
    const KDL::JntArray u = weightedTipInverse(arm, q, prim.normal);
    const KDL::JntArray b = weightedTipInverse(arm, q, arm.biasAcceleration(q, qd));
    // The quintic from the contact to the bottom only roughly follows the parabola of a constant
    // acceleration: where it strays past the limits, a gentler turn-around.
    for (double wanted = params.contact_deceleration;; wanted *= 0.95)
    {
      s.deceleration = turnAround(arm, u, b, wanted);
      s.contact.q = q;
      s.contact.qd = qd;
      s.contact.qdd = KDL::JntArray(arm.size());
      for (unsigned int j = 0; j < arm.size(); ++j)
        s.contact.qdd(j) = s.deceleration * u(j) - b(j);
      const double a = std::max(s.deceleration, 0.5);
      s.dip = s.speed * s.speed / (2.0 * a);
      s.bottom = restAt(s.speed / a, MotionPrimitives::alongLine(arm, q, -prim.normal, s.dip));
      const KDL::JntArray u_bottom = weightedTipInverse(arm, s.bottom.q, prim.normal);
      const double a_bottom = turnAround(arm, u_bottom, KDL::JntArray(arm.size()), s.deceleration);
      for (unsigned int j = 0; j < arm.size(); ++j)
        s.bottom.qdd(j) = a_bottom * u_bottom(j);
      if (load(arm, s.contact, { s.bottom }).ratio <= kStrokeLoad || s.deceleration <= 0.5)
        break;
    }

    // The natural stroke durations: the shortest within kStrokeLoad of the limits, else the lightest.
    const Waypoint start = restAt(0.0, prim.startPose(mark));
    double best_down = INFINITY, best_up = INFINITY;
    bool down_found = false, up_found = false;
    for (double T = 0.04; T <= 1.0 + 1e-9 && !(down_found && up_found); T += 0.0025)
    {
      Waypoint c = s.contact;
      c.t = T;
      const double down = load(arm, start, { c }).badness();
      Waypoint from = s.bottom;
      from.t = 0.0;
      Waypoint end = start;
      end.t = T;
      const double up = load(arm, from, { end }).badness();
      if (!down_found && (down < best_down || down <= kStrokeLoad))
      {
        best_down = down;
        s.down_time = T;
        down_found = down <= kStrokeLoad;
      }
      if (!up_found && (up < best_up || up <= kStrokeLoad))
      {
        best_up = up;
        s.up_time = T;
        up_found = up <= kStrokeLoad;
      }
    }
    return s;
  }

  // At most the load's ratio, and cheap: what each segment's velocity and acceleration use of the limits at its
  // ends and its middle (the load looks there too, and between). A candidate whose bound is heavier than a known
  // load needs no load of its own.
  double loadLowerBound(const Arm& arm, const Waypoint& from, const std::vector<Waypoint>& path) const
  {
    double bound = 0.0;
    const Waypoint* a = &from;
    for (const Waypoint& b : path)
    {
      const double T = b.t - a->t;
      if (!(T > 1e-9))
        return 0.0;
      for (unsigned int j = 0; j < arm.size(); ++j)
      {
        const QuinticSegment s(T, jointState(*a, j), jointState(b, j));
        const double v = std::max({ std::abs(a->qd.data(j)), std::abs(b.qd.data(j)), std::abs(s.velocity(0.5 * T)) });
        const double acc =
            std::max({ std::abs(a->qdd.data(j)), std::abs(b.qdd.data(j)), std::abs(s.acceleration(0.5 * T)) });
        bound = std::max({ bound, v / velocityLimit(arm, j), acc / accelerationLimit(arm, j) });
      }
      a = &b;
    }
    return bound * (1.0 - 1e-9);  // the load's own evaluation of the same points rounds differently
  }

  // The load of the motion from `from` through `path`. With `give_up`, it stops as soon as it knows the motion
  // infeasible beyond it (a ratio above give_up, or a position limit crossed): the load is then only a lower bound.
  Load load(const Arm& arm, const Waypoint& from, const std::vector<Waypoint>& path, double give_up = INFINITY) const
  {
    Load worst;
    const Waypoint* a = &from;
    for (const Waypoint& b : path)
    {
      const double T = b.t - a->t;
      if (!(T > 1e-9))
      {
        worst.ratio = INFINITY;
        worst.position_ok = false;
        worst.worst = Load::Worst::NoTime;
        return worst;
      }
      for (unsigned int j = 0; j < arm.size(); ++j)
      {
        const QuinticSegment s(T, jointState(*a, j), jointState(b, j));
        const std::string& name = arm.limits()[j].name;
        const double vl = velocityLimit(arm, j), al = accelerationLimit(arm, j);
        const double lo = arm.limits()[j].lower + params.position_margin;
        const double hi = arm.limits()[j].upper - params.position_margin;
        // The exact extremes only where the cheap enclosure cannot tell that this joint changes nothing: the
        // load is the same, at a fraction of the cost (most candidates' joints are far inside their limits).
        const QuinticSegment::Extremes bound = s.enclosure();
        constexpr double kSlack = 1.0 + 1e-9;  // the enclosure's own rounding
        if (bound.max_abs_velocity * kSlack < worst.ratio * vl &&
            bound.max_abs_acceleration * kSlack < worst.ratio * al &&
            (!worst.position_ok || (bound.min_position - 1e-9 > lo && bound.max_position + 1e-9 < hi)))
          continue;
        const QuinticSegment::Extremes x = s.extremes();
        const double v = x.max_abs_velocity, acc = x.max_abs_acceleration;
        if (v / vl > worst.ratio)
        {
          worst.ratio = v / vl;
          if (worst.position_ok)
            worst.set(Load::Worst::Velocity, v, name, vl);
        }
        if (acc / al > worst.ratio)
        {
          worst.ratio = acc / al;
          if (worst.position_ok)
            worst.set(Load::Worst::Acceleration, acc, name, al);
        }
        const double pmin = x.min_position, pmax = x.max_position;
        if (worst.position_ok && (pmin < lo || pmax > hi))
        {
          worst.position_ok = false;
          if (pmin < lo)
            worst.set(Load::Worst::Position, pmin, name, lo);
          else
            worst.set(Load::Worst::Position, pmax, name, hi);
        }
        if (!worst.position_ok || worst.ratio > give_up)
          return worst;
      }
      a = &b;
    }
    return worst;
  }

  // Checks by forward kinematics that along the motion the tip enters no drum, except that it may start
  // inside `from_drum` (just after striking it; no deeper than `max_dip` below its contact height) and enter
  // `to_drum` in the last `entry_window` seconds (the contact itself, a little earlier when extra_depth aims
  // below the surface). Empty when fine.
  std::string touchesElsewhere(const Arm& arm, const Waypoint& from, const std::vector<Waypoint>& path,
                               std::size_t from_drum, std::size_t to_drum, double entry_window, double max_dip) const
  {
    const DrumContacts& drums = contacts.at(arm.side());
    StickTrajectory motion(arm.side(), {}, from);
    for (const Waypoint& w : path)
      motion.append(w);
    const double t0 = from.t, t1 = path.back().t;
    const double step = params.touch_check_period;
    constexpr double kEdge = 1e-6;
    const std::uint32_t to_bit = to_drum < drums.size() ? (1u << to_drum) : 0u;
    const std::uint32_t from_bit = from_drum < drums.size() ? (1u << from_drum) : 0u;
    std::uint32_t previous = 0;
    const int n = std::max(2, static_cast<int>(std::ceil((t1 - t0) / step)));
    // Samples at which the tip cannot yet reach a drum would find nothing: they are not computed.
    const TipReach reach(arm, motion);
    double clear_until = -INFINITY;
    for (int i = 0; i <= n; ++i)
    {
      const double t = i == 0 ? t0 + kEdge : i == n ? t1 - kEdge : t0 + (t1 - t0) * i / n;
      if (t < clear_until)
      {
        previous = 0;
        continue;
      }
      const KDL::Vector tip = arm.tipFrame(motion.position(t)).p;
      const std::uint32_t now = drums.touching(tip);
      if (!now)
        clear_until = reach.clearUntil(t, drums.clearance(tip));
      // A stick that drives on into the drum it struck would stay on it (a cymbal's is only a plate).
      if ((now & from_bit) && drums.height(from_drum, tip) < arm.tipRadius() - max_dip)
      {
        char buf[128];
        std::snprintf(buf, sizeof buf, "the tip would dip more than %.1f mm into %s after its beat", 1e3 * max_dip,
                      drums.code(from_drum).c_str());
        return buf;
      }
      // The tip is on the surface of from_drum at t0 (entering it) and may enter to_drum at the end.
      const std::uint32_t ok = (t <= t0 + 2e-3 ? from_bit : 0u) | (t >= t1 - entry_window ? to_bit : 0u);
      const std::uint32_t entered = (i == 0 ? now : now & ~previous) & ~ok;
      for (std::size_t k = 0; k < drums.size(); ++k)
        if (entered & (1u << k))
        {
          char buf[128];
          std::snprintf(buf, sizeof buf, "the tip would touch %s at %.3f s on the way", drums.code(k).c_str(), t);
          return buf;
        }
      previous = now;
    }
    if (previous & ~to_bit)
      return "the tip would still be in a drum when it should strike";
    return {};
  }

  // The height of the tip centre `clearance` above the highest of `drums`.
  double clearTop(const Arm& arm, const std::vector<std::string>& drums, double clearance) const
  {
    double top = -INFINITY;
    for (const std::string& code : drums)
      top = std::max(top, model.drumFrame(*model.kit().find(code)).p.z() + arm.tipRadius() + clearance);
    return top;
  }

  // `q` moved straight up until its tip is `clearance` above the highest of `drums`; `q` when it is already.
  KDL::JntArray above(const Arm& arm, const KDL::JntArray& q, const std::vector<std::string>& drums,
                      double clearance) const
  {
    const double z = arm.tipFrame(q).p.z(), top = clearTop(arm, drums, clearance);
    if (z >= top)
      return q;
    LiftKey key{ arm.side(), std::vector<double>(q.data.data(), q.data.data() + q.rows()), top };
    const auto kept = lifted.find(key);
    if (kept != lifted.end())
      return kept->second;
    if (lifted.size() >= kMaxLifts)
      lifted.clear();
    return lifted.emplace(std::move(key), MotionPrimitives::alongLine(arm, q, KDL::Vector(0.0, 0.0, 1.0), top - z))
        .first->second;
  }

  // Poses above `from_pose` and `to_pose` (each only when its tip is lower) at the height of the highest of
  // `drums` plus `clearance`: a transition through them does not pass under or through a drum.
  // `lift(q, clearance)` stands for above(arm, q, drums, clearance) where the caller keeps the poses it lifted.
  std::vector<KDL::JntArray> lifts(
      const Arm& arm, const KDL::JntArray& from_pose, const KDL::JntArray& to_pose,
      const std::vector<std::string>& drums, double clearance = kLiftClearance,
      const std::function<const KDL::JntArray&(const KDL::JntArray&, double)>& lift = nullptr) const
  {
    const double top = clearTop(arm, drums, clearance);
    std::vector<KDL::JntArray> out;
    for (const KDL::JntArray* q : { &from_pose, &to_pose })
      if (arm.tipFrame(*q).p.z() < top)
        out.push_back(lift ? lift(*q, clearance) : above(arm, *q, drums, clearance));
    return out;
  }
};

StrikePlanner::StrikePlanner(std::shared_ptr<const DrummerModel> model, MotionPrimitives primitives,
                             PlannerParams params)
{
  for (const std::string& name : PlannerParams::names())
    params.set(name, params.get(name));  // validates every value
  primitives.verify(*model);
  impl_ = std::make_shared<const Impl>(std::move(model), std::move(primitives), params);
}

const DrummerModel& StrikePlanner::model() const
{
  return impl_->model;
}
const MotionPrimitives& StrikePlanner::primitives() const
{
  return impl_->primitives;
}
const PlannerParams& StrikePlanner::params() const
{
  return impl_->params;
}

const StrikePlanner::Stroke& StrikePlanner::stroke(const std::string& drum, drum_tabs::Mark mark) const
{
  const auto it = impl_->strokes.find(drum);
  if (it == impl_->strokes.end())
    throw PlanError("no drum " + drum + " in the kit");
  return it->second[indexOf(mark)];
}

namespace
{
struct Candidate
{
  std::vector<Waypoint> path;  // after the start state, ending with the contact (or the rest pose)
  Load load;
};

// a, then b (moved: the waypoints of a candidate's way through its poses are made for it alone).
std::vector<Waypoint> joined(std::vector<Waypoint> a, std::vector<Waypoint>&& b)
{
  a.reserve(a.size() + b.size() + 1);  // and the contact that follows
  a.insert(a.end(), std::make_move_iterator(b.begin()), std::make_move_iterator(b.end()));
  return a;
}
}  // namespace

StrikePlan StrikePlanner::plan(const drum_tabs::Tab& tab) const
{
  const Impl& impl = *impl_;
  StrikePlan result;
  result.title = tab.title;

  const auto beatName = [&](std::size_t index) {
    const drum_tabs::TabBeat& b = tab.beats[index];
    char buf[256];
    std::snprintf(buf, sizeof buf, "%s:%d:%d: beat %zu, %s at %.3f s, %s stick: ", tab.source.c_str(), b.line, b.column,
                  index + 1, b.drum.c_str(), b.time, b.stick.c_str());
    return std::string(buf);
  };
  const auto strokeOf = [&](const drum_tabs::TabBeat& b) -> const Stroke& {
    return impl.strokes.at(b.drum)[indexOf(b.mark)];
  };

  for (const std::string side : { "left", "right" })
  {
    const Arm& arm = impl.model.arm(side);
    const DrumContacts& drums = impl.contacts.at(side);
    StickTrajectory trajectory(side, arm.chain().jointNames(), restAt(0.0, arm.ready()));

    Waypoint from = trajectory.waypoints().back();
    const drum_tabs::TabBeat* previous = nullptr;
    std::size_t previous_index = 0;
    // After a contact the tip dips to the bottom of its stroke, whatever comes next (only a drum change thrown
    // straight from the contact leaves it out, and then dips no deeper).
    const auto dipAfter = [&](const Waypoint& contact, const drum_tabs::TabBeat& beat) {
      Waypoint bottom = strokeOf(beat).bottom;
      bottom.t += contact.t;
      return bottom;
    };
    const auto choose = [&](std::vector<Candidate>& candidates, std::size_t canonical, std::size_t from_drum,
                            std::size_t to_drum, double entry_window, const std::string& name) {
      // After a beat the tip dips no deeper than its stroke's planned dip below the contact (and a millimetre).
      const double max_dip = previous ? strokeOf(*previous).dip + impl.params.extra_depth + 1e-3 : INFINITY;
      // An infeasible candidate's load is only known to be infeasible: every one of them comes after every feasible
      // one, whatever their loads, and the exact loads are worked out only to explain a failure.
      constexpr double kFeasible = 1.0 + 1e-9;
      std::string touch;
      const auto plays = [&](const Candidate& c) {
        const std::string problem = impl.touchesElsewhere(arm, from, c.path, from_drum, to_drum, entry_window, max_dip);
        if (!problem.empty() && touch.empty())
          touch = problem;
        return problem.empty();
      };
      // The canonical motions first, in their order, when they are feasible.
      const std::size_t first_rest = std::min(canonical, candidates.size());
      for (std::size_t i = 0; i < first_rest; ++i)
      {
        candidates[i].load = impl.load(arm, from, candidates[i].path, kFeasible);
        if (candidates[i].load.feasible() && plays(candidates[i]))
          return candidates[i].path;
      }
      // Then the rest from the lightest load (ties in their order), each load worked out only once a lower bound
      // says it could come next: most of a drum change's many throws are never needed.
      std::vector<std::pair<double, std::size_t>> pending;  // (lower bound, index), lightest last
      for (std::size_t i = first_rest; i < candidates.size(); ++i)
        pending.emplace_back(impl.loadLowerBound(arm, from, candidates[i].path), i);
      std::sort(pending.begin(), pending.end(), std::greater<>());
      std::vector<std::pair<double, std::size_t>> known;  // (badness, index), a heap with the lightest on top
      for (;;)
      {
        while (!pending.empty() && (known.empty() || pending.back().first <= known.front().first))
        {
          Candidate& c = candidates[pending.back().second];
          c.load = impl.load(arm, from, c.path, kFeasible);
          known.emplace_back(c.load.badness(), pending.back().second);
          std::push_heap(known.begin(), known.end(), std::greater<>());
          pending.pop_back();
        }
        if (known.empty())
          break;
        std::pop_heap(known.begin(), known.end(), std::greater<>());
        const Candidate& c = candidates[known.back().second];
        known.pop_back();
        if (!c.load.feasible())
          break;  // and so is every other: the known ones are heavier, the pending ones' bounds heavier still
        if (plays(c))
          return c.path;
      }
      if (candidates.empty())
        throw PlanError(name + "has no time to move");
      for (std::size_t i = 0; i < candidates.size(); ++i)
        if (i >= first_rest || !candidates[i].load.feasible())
          candidates[i].load = impl.load(arm, from, candidates[i].path);
      const Candidate& best =
          *std::min_element(candidates.begin(), candidates.end(),
                            [](const Candidate& a, const Candidate& b) { return a.load.badness() < b.load.badness(); });
      throw PlanError(name + (best.load.feasible() ? touch : best.load.what()));
    };

    for (std::size_t index = 0; index < tab.beats.size(); ++index)
    {
      const drum_tabs::TabBeat& beat = tab.beats[index];
      if (beat.stick != side)
        continue;
      if (!impl.model.kit().find(beat.drum))
        throw PlanError(beatName(index) + "no drum " + beat.drum + " in the kit");
      const Stroke& stroke = strokeOf(beat);
      const MotionPrimitive& prim = impl.primitives.of(beat.drum);
      Waypoint contact = stroke.contact;
      contact.t = beat.time - impl.params.time_advance;

      std::vector<Waypoint> pre;  // the previous stroke's dip
      if (previous)
        pre.push_back(dipAfter(from, *previous));
      const Waypoint& base = pre.empty() ? from : pre.back();
      if (contact.t <= base.t + 1e-3)
        throw PlanError(beatName(index) + (previous ? "comes before the stick is back from its previous beat"
                                                    : "comes before the stick can leave the ready pose"));

      // The poses around this interval: where the previous stroke ends, where this one starts.
      const KDL::JntArray& start = prim.startPose(beat.mark);
      const KDL::JntArray& end = previous ? impl.primitives.of(previous->drum).startPose(previous->mark) : arm.ready();
      const double up = previous ? strokeOf(*previous).up_time : 0.0;
      const double down = stroke.down_time;
      std::vector<std::string> passing{ beat.drum };
      if (previous)
        passing.push_back(previous->drum);
      const std::vector<KDL::JntArray> lifted =
          samePose(end, start) ? std::vector<KDL::JntArray>{} : impl.lifts(arm, end, start, passing);

      std::vector<Candidate> candidates;
      // The paper's primitive: up to the end pose, over to the next start pose, down to the contact.
      const double spare = contact.t - base.t - up - down;
      if (spare >= 0.0)
      {
        std::vector<double> moves;
        if (samePose(end, start))
          moves.push_back(0.0);
        else if (spare > 0.05)
          moves = spare > impl.params.transition_time ? std::vector<double>{ impl.params.transition_time, spare }
                                                      : std::vector<double>{ spare };
        const std::vector<KDL::JntArray> direct;
        for (const std::vector<KDL::JntArray>* via : { &direct, &lifted })
        {
          if (via == &lifted && via->empty())
            continue;
          for (double move : moves)
          {
            Candidate c;
            c.path = pre;
            double t = base.t;
            if (up > 0.0)
              c.path.push_back(restAt(t += up, end));
            if (move > 0.0)
            {
              const Waypoint arrive = restAt(t += move, start);
              c.path = joined(c.path, through(arm, c.path.empty() ? base : c.path.back(), *via, arrive));
              c.path.push_back(arrive);
            }
            if (contact.t - down > t + 1e-6)
              c.path.push_back(restAt(contact.t - down, start));
            c.path.push_back(contact);
            candidates.push_back(std::move(c));
          }
        }
      }
      const std::size_t canonical = candidates.size();
      // Beats too close for that: straight from the dip to the next start pose as the apex of a stroke
      // (through lifted poses when the way passes a higher drum), at a few splits of the time, speeds
      // through the apex and decelerations at it.
      for (double gamma : { 0.0, 0.5, 1.0, 1.5 })
        for (double pace : { 1.0, 1.5 })
        {
          for (double share : { 0.5, 0.4, 0.6, 0.3, 0.7 })
          {
            const std::vector<double> shares{ share, 1.0 - share };
            Candidate c;
            c.path = joined(pre, through(arm, base, { start }, contact, gamma, &shares, pace));
            c.path.push_back(contact);
            candidates.push_back(std::move(c));
          }
          if (!lifted.empty())
          {
            std::vector<KDL::JntArray> poses = lifted;
            poses.push_back(start);
            Candidate c;
            c.path = joined(pre, through(arm, base, poses, contact, gamma, nullptr, pace));
            c.path.push_back(contact);
            candidates.push_back(std::move(c));
          }
        }

      // A quick drum change: one apex from the last contact (or its dip) to the next, lifted just clear of the
      // higher of the two drums, so that the wrist swings the stick over in one throw. The apex lies halfway
      // in joint space, or above either end (climbing to a higher drum, the tip must be over it first).
      // With time to spare the same throw starts from the end pose at rest, `window` before the contact
      // (so that a change that plays at one interval plays at every longer one).
      // Tried only when none of the motions above plays: they are many, and most tabs never need them.
      const auto throwCandidates = [&] {
        std::vector<Candidate> throws_out;
        // The lifted poses, each worked out once: the leaves share their poses (every wait is at the end pose) and
        // one apex lies over the contact whatever the leave.
        std::vector<std::tuple<KDL::JntArray, double, KDL::JntArray>> lifted_once;
        const auto liftedAbove = [&](const KDL::JntArray& q, double clearance) -> const KDL::JntArray& {
          for (const auto& [pose, c, result] : lifted_once)
            if (c == clearance && pose.data == q.data)
              return result;
          lifted_once.emplace_back(q, clearance, impl.above(arm, q, passing, clearance));
          return std::get<2>(lifted_once.back());
        };
        // the state the throw leaves, the path to it
        std::vector<std::pair<Waypoint, std::vector<Waypoint>>> leaves{ { from, {} }, { base, pre } };
        for (double window : { 0.12, 0.16, 0.2, 0.25, 0.3 })
          if (contact.t - window > base.t + up + 1e-6)
          {
            std::vector<Waypoint> wait = pre;
            wait.push_back(restAt(base.t + up, end));
            wait.push_back(restAt(contact.t - window, end));
            leaves.push_back({ wait.back(), wait });
          }
        for (const auto& [leave, before] : leaves)
          for (double clearance : { 0.005, 0.015, 0.03, 0.05, 0.08 })
          {
            // (poses, shares of the time between them)
            std::vector<std::pair<std::vector<KDL::JntArray>, std::vector<std::vector<double>>>> throws;
            const std::vector<std::vector<double>> one_apex{ { 0.5, 0.5 }, { 0.4, 0.6 }, { 0.6, 0.4 } };
            for (double where : { 0.5, 1.0, 0.0, 0.75, 0.25 })
            {
              KDL::JntArray middle(arm.size());
              middle.data = (1.0 - where) * leave.q.data + where * contact.q.data;
              throws.push_back({ { liftedAbove(middle, clearance) }, one_apex });
            }
            // Up over the higher drum first, across, then down: a climb onto a cymbal.
            const std::vector<KDL::JntArray> over =
                impl.lifts(arm, leave.q, contact.q, passing, clearance, liftedAbove);
            if (over.size() == 2)
              throws.push_back({ over, { { 0.35, 0.3, 0.35 }, { 0.3, 0.3, 0.4 }, { 0.4, 0.3, 0.3 } } });
            for (const auto& [poses, splits] : throws)
              for (double gamma : { 0.0, 0.5, 1.0 })
                for (const std::vector<double>& shares : splits)
                {
                  Candidate c;
                  c.path = joined(before, through(arm, leave, poses, contact, gamma, &shares));
                  c.path.push_back(contact);
                  throws_out.push_back(std::move(c));
                }
          }
        return throws_out;
      };

      const std::size_t from_drum = previous ? drums.indexOf(previous->drum) : drums.size();
      const double entry_window =
          1e-3 + (impl.params.extra_depth + impl.params.touch_margin) / std::max(stroke.speed, 1e-3);
      std::vector<Waypoint> chosen;
      try
      {
        chosen = choose(candidates, canonical, from_drum, drums.indexOf(beat.drum), entry_window, beatName(index));
      }
      catch (const PlanError&)
      {
        if (!previous || previous->drum == beat.drum)
          throw;
        std::vector<Candidate> throws = throwCandidates();
        chosen = choose(throws, 0, from_drum, drums.indexOf(beat.drum), entry_window, beatName(index));
      }
      for (const Waypoint& w : chosen)
        trajectory.append(w);

      PlannedBeat planned;
      planned.index = index;
      planned.beat_time = beat.time;
      planned.contact_time = contact.t;
      planned.surface_time = contact.t;
      planned.drum = beat.drum;
      planned.stick = side;
      planned.speed = stroke.speed;
      result.beats.push_back(planned);
      from = contact;
      previous = &beat;
      previous_index = index;
    }

    // Back to the ready pose: the last dip, up to the end pose, then at rest to the ready pose in the
    // transition time (longer when the limits ask for it).
    if (previous)
    {
      const Waypoint bottom = dipAfter(from, *previous);
      const KDL::JntArray& end = impl.primitives.of(previous->drum).startPose(previous->mark);
      const Waypoint top = restAt(bottom.t + strokeOf(*previous).up_time, end);
      const std::vector<KDL::JntArray> lifted = impl.lifts(arm, end, arm.ready(), { previous->drum });
      std::vector<Candidate> candidates;
      for (double move = impl.params.transition_time; move < 10.0; move *= 1.25)
        for (const bool via : { false, true })
        {
          if (via && lifted.empty())
            continue;
          Candidate c;
          c.path = { bottom, top };
          const Waypoint ready = restAt(top.t + move, arm.ready());
          if (via)
            c.path = joined(std::move(c.path), through(arm, top, lifted, ready));
          c.path.push_back(ready);
          candidates.push_back(std::move(c));
        }
      for (const Waypoint& w : choose(candidates, candidates.size(), drums.indexOf(previous->drum), drums.size(), 0.0,
                                      beatName(previous_index) + "on the way back to the ready pose, "))
        trajectory.append(w);
    }
    (side == std::string("left") ? result.left : result.right) = std::move(trajectory);
  }

  // With the contact below the surface the planned tip reaches the surface a little before it.
  if (impl.params.extra_depth > 0.0)
    for (PlannedBeat& beat : result.beats)
    {
      const Arm& arm = impl.model.arm(beat.stick);
      const DrumContacts& drums = impl.contacts.at(beat.stick);
      const std::size_t k = drums.indexOf(beat.drum);
      const StickTrajectory& stick = result.stick(beat.stick);
      const auto above = [&](double t) { return drums.height(k, arm.tipFrame(stick.position(t)).p) > arm.tipRadius(); };
      double hi = beat.contact_time, lo = hi;  // above at lo, not above at hi
      while (!above(lo) && lo > hi - 0.2)
        lo -= 1e-3;
      for (int it = 0; it < 60; ++it)
        (above(0.5 * (lo + hi)) ? lo : hi) = 0.5 * (lo + hi);
      beat.surface_time = hi;
    }
  std::sort(result.beats.begin(), result.beats.end(),
            [](const PlannedBeat& a, const PlannedBeat& b) { return a.index < b.index; });
  result.duration = std::max({ tab.duration(), result.left.endTime(), result.right.endTime() });
  result.left.hold(result.duration);
  result.right.hold(result.duration);
  return result;
}

}  // namespace drum_motion
