#include "drum_sim_ode/demo_trajectory.h"

#include <drum_description/stick_chain.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>

namespace drum_sim_ode
{
namespace
{

struct StrokePoses
{
  KDL::JntArray top, bottom;  // the top of a stroke and its lowest point
};

struct Arm
{
  drum_description::StickChain chain;
  KDL::JntArray ready;
  KDL::Rotation attitude;                      // the tip frame's orientation in the ready pose
  JointTrajectory timeline;                    // this arm's own rest points
  std::string at = "ready";                    // where the stick waits: a drum code or "ready"
  KDL::JntArray top;                           // ... with these angles
  std::map<std::string, StrokePoses> strokes;  // on each drum, once solved
};

// The wrist stroke around a contact pose `touch`: the top raises the wrist (w1) by lift_angle, the bottom lowers
// it so far that the reference tip would be `depth` below the surface. Nothing when either leaves the limits.
std::optional<StrokePoses> wristStroke(const Arm& arm, const KDL::JntArray& touch, const DemoStrokeShape& shape)
{
  // The wrist lifts the tip one way and lowers it the other; how far the tip drops per radian there.
  const unsigned int w1 = 5;
  const double eps = 1e-4;
  KDL::JntArray probe = touch;
  probe(w1) += eps;
  const double rate = (arm.chain.forward(probe).p.z() - arm.chain.forward(touch).p.z()) / eps;
  const double up = rate > 0 ? 1.0 : -1.0;
  StrokePoses stroke{ touch, touch };
  stroke.top(w1) += up * shape.lift_angle;
  stroke.bottom(w1) -= up * shape.depth / std::max(std::abs(rate), 0.05);
  if (arm.chain.limitClearance(stroke.top) < 0.0 || arm.chain.limitClearance(stroke.bottom) < 0.0)
    return std::nullopt;
  return stroke;
}

// The stroke with the tip touching `point` of a drum. A stick comes to a drum from the ready pose, so it keeps
// the ready pose's attitude where it can (the solution nearest that pose), or else the nearest attitude whose
// stroke fits in the limits: turned about the vertical and tilted, 0.1 rad at a time, up to 1 rad.
std::optional<StrokePoses> strokePoses(Arm& arm, const std::string& drum, const KDL::Vector& point,
                                       const DemoStrokeShape& shape)
{
  const auto known = arm.strokes.find(drum);
  if (known != arm.strokes.end())
    return known->second;
  for (int ring = 0; ring <= 10; ++ring)
    for (int turn = -ring; turn <= ring; ++turn)
      for (int tilt = -ring; tilt <= ring; ++tilt)
      {
        if (std::max(std::abs(turn), std::abs(tilt)) != ring)
          continue;  // each ring once, nearest first
        const KDL::Rotation attitude = KDL::Rotation::RotZ(0.1 * turn) * arm.attitude * KDL::Rotation::RotY(0.1 * tilt);
        if (const auto touch = arm.chain.inverse(KDL::Frame(attitude, point), arm.ready, 0.0))
          if (const auto stroke = wristStroke(arm, *touch, shape))
            return arm.strokes.emplace(drum, *stroke).first->second;
      }
  return std::nullopt;
}

TrajectoryPoint restPoint(double t, const KDL::JntArray& q)
{
  TrajectoryPoint p;
  p.time_from_start_ns = std::llround(t * 1e9);
  for (unsigned int i = 0; i < q.rows(); ++i)
    p.positions.push_back(q(i));
  p.velocities.assign(q.rows(), 0.0);
  p.accelerations.assign(q.rows(), 0.0);
  return p;
}

}  // namespace

JointTrajectory makeDemoTrajectory(const std::string& urdf_xml, const drum_description::Kit& kit,
                                   const std::map<std::string, double>& ready_pose,
                                   const std::vector<DemoStroke>& strokes, const DemoStrokeShape& shape)
{
  std::vector<Arm> arms;
  for (const std::string side : { "left", "right" })
  {
    Arm arm{ drum_description::StickChain(urdf_xml, side), {}, {}, {}, "ready", {}, {} };
    arm.ready.resize(arm.chain.size());
    for (unsigned int i = 0; i < arm.chain.size(); ++i)
    {
      const auto it = ready_pose.find(arm.chain.jointNames()[i]);
      if (it == ready_pose.end())
        throw TrajectoryError("ready pose has no joint '" + arm.chain.jointNames()[i] + "'");
      arm.ready(i) = it->second;
    }
    arm.attitude = arm.chain.forward(arm.ready).M;
    arm.top = arm.ready;
    arm.timeline.joint_names = arm.chain.jointNames();
    arm.timeline.points.push_back(restPoint(0.0, arm.ready));
    arms.push_back(std::move(arm));
  }

  auto add = [](Arm& arm, double t, const KDL::JntArray& q, const std::string& what) {
    TrajectoryPoint p = restPoint(t, q);
    if (p.time_from_start_ns <= arm.timeline.points.back().time_from_start_ns)
    {
      std::ostringstream msg;
      msg << "demo " << what << " at " << t << " s comes too soon after the " << arm.chain.jointNames()[0]
          << " arm's previous point";
      throw TrajectoryError(msg.str());
    }
    arm.timeline.points.push_back(p);
  };
  // A quintic from rest to rest over T peaks at 10/sqrt(3) d/T^2 of acceleration.
  auto travelTime = [&](const KDL::JntArray& a, const KDL::JntArray& b) {
    double d = 0.0;
    for (unsigned int i = 0; i < a.rows(); ++i)
      d = std::max(d, std::abs(a(i) - b(i)));
    return std::max(shape.min_travel_time, std::sqrt(10.0 / std::sqrt(3.0) * d / shape.max_acceleration));
  };
  for (const DemoStroke& stroke : strokes)
  {
    const drum_description::Drum* drum = kit.find(stroke.drum);
    if (!drum)
      throw TrajectoryError("demo stroke: no drum '" + stroke.drum + "' in the kit");
    Arm& arm = arms[drum->stick == "left" ? 0 : 1];
    const KDL::Frame surface(KDL::Rotation::RPY(drum->rpy[0], drum->rpy[1], drum->rpy[2]),
                             KDL::Vector(drum->position[0], drum->position[1], drum->position[2]));
    const std::string what = drum->stick + " stick on " + drum->code;
    const auto stroke_poses = strokePoses(arm, drum->code, surface * KDL::Vector(0, 0, shape.tip_radius), shape);
    if (!stroke_poses)
      throw TrajectoryError("demo stroke: no inverse kinematics for the " + what +
                            " with the wrist free to swing through the stroke");
    const KDL::JntArray& top = stroke_poses->top;
    const KDL::JntArray& bottom = stroke_poses->bottom;
    const double top_time = stroke.time - shape.down_time;
    if (arm.at != drum->code)
    {
      // Between drums through the ready pose, which holds the tip above every surface.
      if (arm.at != "ready")
      {
        const double left_at = arm.timeline.points.back().time_from_start_ns * 1e-9;
        add(arm, left_at + travelTime(arm.top, arm.ready), arm.ready, "move to " + drum->code);
        arm.top = arm.ready;
      }
      const double left_at = arm.timeline.points.back().time_from_start_ns * 1e-9;
      add(arm, std::max(top_time, left_at + travelTime(arm.top, top)), top, "move to " + drum->code);
      arm.at = drum->code;
      arm.top = top;
    }
    if (arm.timeline.points.back().time_from_start_ns < std::llround(top_time * 1e9))
      add(arm, top_time, arm.top, "stroke on " + drum->code);
    add(arm, stroke.time, bottom, "stroke on " + drum->code);
    add(arm, stroke.time + shape.up_time, arm.top, "stroke on " + drum->code);
  }
  double end = 0.0;
  for (Arm& arm : arms)
  {
    if (arm.at != "ready")
      add(arm, arm.timeline.points.back().time_from_start_ns * 1e-9 + travelTime(arm.top, arm.ready), arm.ready,
          "return");
    end = std::max(end, arm.timeline.points.back().time_from_start_ns * 1e-9);
  }

  // Merge: every knot time of either arm, each arm's state there sampled from its own quintic spline.
  std::vector<int64_t> times;
  for (const Arm& arm : arms)
    for (const TrajectoryPoint& p : arm.timeline.points)
      times.push_back(p.time_from_start_ns);
  times.push_back(std::llround(end * 1e9));
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());
  JointTrajectory out;
  for (const Arm& arm : arms)
    out.joint_names.insert(out.joint_names.end(), arm.timeline.joint_names.begin(), arm.timeline.joint_names.end());
  std::vector<JointTrajectorySpline> splines;
  for (const Arm& arm : arms)
  {
    std::vector<double> start(arm.ready.data.data(), arm.ready.data.data() + arm.ready.rows());
    splines.emplace_back(arm.timeline, start);
  }
  for (int64_t t : times)
  {
    if (t == 0)
      continue;  // the trajectory starts from the held ready pose
    TrajectoryPoint p;
    p.time_from_start_ns = t;
    for (const JointTrajectorySpline& s : splines)
    {
      std::vector<double> q(s.size()), qd(s.size()), qdd(s.size());
      s.sample(t, q.data(), qd.data(), qdd.data());
      p.positions.insert(p.positions.end(), q.begin(), q.end());
      p.velocities.insert(p.velocities.end(), qd.begin(), qd.end());
      p.accelerations.insert(p.accelerations.end(), qdd.begin(), qdd.end());
    }
    out.points.push_back(std::move(p));
  }
  return out;
}

std::vector<DemoStroke> benchGroove(double seconds)
{
  std::vector<DemoStroke> strokes;
  const char* order[] = { "SD", "HH", "T2", "T1", "RC", "CC" };
  double t = 1.5;
  for (int k = 0; t + 1.5 < seconds; ++k)
  {
    for (int s = 0; s < 4; ++s)
      strokes.push_back({ t + 0.25 * s, order[k % 6] });
    t += 1.7;
  }
  std::sort(strokes.begin(), strokes.end(), [](const DemoStroke& a, const DemoStroke& b) { return a.time < b.time; });
  return strokes;
}

}  // namespace drum_sim_ode
