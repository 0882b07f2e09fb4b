#include "drum_sim_ode/demo_trajectory.h"

#include <drum_description/stick_chain.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace drum_sim_ode
{
namespace
{

struct Arm
{
  drum_description::StickChain chain;
  KDL::JntArray ready;
  KDL::Rotation attitude;  // the tip frame's orientation in the ready pose
  KDL::JntArray top;       // where the arm waits now
};

}  // namespace

JointTrajectory makeDemoTrajectory(const std::string& urdf_xml, const drum_description::Kit& kit,
                                   const std::map<std::string, double>& ready_pose,
                                   const std::vector<DemoStroke>& strokes, const DemoStrokeShape& shape)
{
  std::map<std::string, Arm> arms;
  JointTrajectory out;
  for (const std::string side : { "left", "right" })
  {
    Arm arm{ drum_description::StickChain(urdf_xml, side), {}, {}, {} };
    arm.ready.resize(arm.chain.size());
    for (unsigned int i = 0; i < arm.chain.size(); ++i)
    {
      const auto it = ready_pose.find(arm.chain.jointNames()[i]);
      if (it == ready_pose.end())
        throw TrajectoryError("ready pose has no joint '" + arm.chain.jointNames()[i] + "'");
      arm.ready(i) = it->second;
      out.joint_names.push_back(arm.chain.jointNames()[i]);
    }
    arm.attitude = arm.chain.forward(arm.ready).M;
    arm.top = arm.ready;
    arms.emplace(side, std::move(arm));
  }

  auto solve = [&](Arm& arm, const KDL::Vector& tip, const std::string& what) {
    const auto q = arm.chain.inverse(KDL::Frame(arm.attitude, tip), arm.top, 0.0);
    if (!q)
      throw TrajectoryError("demo stroke: no inverse kinematics for " + what);
    return *q;
  };
  auto point = [&](double t, const std::string& striker, const KDL::JntArray& striker_q) {
    TrajectoryPoint p;
    p.time_from_start_ns = std::llround(t * 1e9);
    for (const std::string side : { "left", "right" })
    {
      const KDL::JntArray& q = side == striker ? striker_q : arms.at(side).top;
      for (unsigned int i = 0; i < q.rows(); ++i)
        p.positions.push_back(q(i));
    }
    p.velocities.assign(p.positions.size(), 0.0);
    p.accelerations.assign(p.positions.size(), 0.0);
    if (!out.points.empty() && p.time_from_start_ns <= out.points.back().time_from_start_ns)
    {
      std::ostringstream msg;
      msg << "demo stroke at " << t << " s comes too soon after the one before";
      throw TrajectoryError(msg.str());
    }
    out.points.push_back(p);
  };

  for (const DemoStroke& stroke : strokes)
  {
    const drum_description::Drum* drum = kit.find(stroke.drum);
    if (!drum)
      throw TrajectoryError("demo stroke: no drum '" + stroke.drum + "' in the kit");
    Arm& arm = arms.at(drum->stick);
    const KDL::Frame surface(KDL::Rotation::RPY(drum->rpy[0], drum->rpy[1], drum->rpy[2]),
                             KDL::Vector(drum->position[0], drum->position[1], drum->position[2]));
    const std::string what = drum->stick + " stick on " + drum->code;
    const KDL::JntArray top = solve(arm, surface * KDL::Vector(0, 0, shape.lift), what);
    arm.top = top;
    const KDL::JntArray bottom = solve(arm, surface * KDL::Vector(0, 0, -shape.depth), what);
    point(stroke.time - shape.down_time, drum->stick, top);
    point(stroke.time, drum->stick, bottom);
    point(stroke.time + shape.up_time, drum->stick, top);
  }
  if (!strokes.empty())
  {
    for (auto& entry : arms)
      entry.second.top = entry.second.ready;
    point(strokes.back().time + shape.up_time + shape.settle_time, "", KDL::JntArray());
  }
  return out;
}

std::map<std::string, double> readyPoseFromYaml(const std::string& yaml_text, const std::string& source)
{
  std::map<std::string, double> pose;
  std::istringstream in(yaml_text);
  std::string line;
  int number = 0;
  while (std::getline(in, line))
  {
    ++number;
    const auto hash = line.find('#');
    if (hash != std::string::npos)
      line.erase(hash);
    const auto colon = line.find(':');
    if (line.find_first_not_of(" \t\r") == std::string::npos)
      continue;
    if (colon == std::string::npos)
      throw TrajectoryError(source + ":" + std::to_string(number) + ": expected 'joint: angle'");
    std::string name = line.substr(0, colon);
    name.erase(0, name.find_first_not_of(" \t"));
    name.erase(name.find_last_not_of(" \t") + 1);
    try
    {
      pose[name] = std::stod(line.substr(colon + 1));
    }
    catch (const std::exception&)
    {
      throw TrajectoryError(source + ":" + std::to_string(number) + ": '" + name + "' has no numeric angle");
    }
  }
  return pose;
}

}  // namespace drum_sim_ode
