#include "drum_sim_ode/simulation.h"

#include <cmath>
#include <sstream>

namespace drum_sim_ode
{

Simulation::Simulation(const std::string& urdf_xml, const drum_description::Kit& kit,
                       const std::map<std::string, double>& ready_pose, const SimulationParams& params,
                       const std::string& source)
  : params_(params)
{
  if (params_.step_ns <= 0)
    throw ModelError("physics_step must be positive");
  world_ = std::make_unique<RobotWorld>(urdf_xml, kit, params_.world, source);
  controller_ = std::make_unique<JointPositionController>(*world_, params_.controller);

  for (const JointInfo& j : world_->joints())
  {
    joint_names_.push_back(j.name);
    bounds_.push_back({ j.name, j.lower, j.upper });
    const auto it = ready_pose.find(j.name);
    if (it == ready_pose.end())
      throw ModelError("ready_pose/" + j.name + " is missing (every joint needs a ready-pose angle)");
    if (!std::isfinite(it->second) || it->second < j.lower || it->second > j.upper)
    {
      std::ostringstream out;
      out << "ready_pose/" << j.name << " = " << it->second << " is outside the joint limits [" << j.lower << ", "
          << j.upper << "]";
      throw ModelError(out.str());
    }
    ready_.push_back(it->second);
  }
  for (const auto& entry : ready_pose)
    if (world_->jointIndex(entry.first) < 0)
      throw ModelError("ready_pose/" + entry.first + " names no revolute joint of " + source);

  std::vector<ContactDetector::Surface> surfaces;
  for (const DrumSurface& d : world_->drums())
    surfaces.push_back({ d.code, d.pose, d.radius });
  std::vector<ContactDetector::Tip> tips;
  for (const StickTip& t : world_->tips())
    tips.push_back({ t.stick, t.radius });
  detector_ = std::make_unique<ContactDetector>(surfaces, tips, params_.rearm_height);

  const std::size_t n = joint_names_.size();
  q_.assign(n, 0.0);
  qd_.assign(n, 0.0);
  effort_.assign(n, 0.0);
  q_ref_.assign(n, 0.0);
  q_ref_next_.assign(n, 0.0);
  qdd_.assign(n, 0.0);
  tau_.assign(n, 0.0);
  q_next_.assign(n, 0.0);
  solved_effort_.assign(n, 0.0);
  solve_.assign(world_->groups().size(), 0);
  fast_.assign(world_->groups().size(), 0);
  reset();
}

void Simulation::reset()
{
  spline_.reset();
  spline_joint_.clear();
  start_ns_ = time_ns_;
  hold_ = ready_;
  world_->setPositions(ready_);
  readState();
  q_ref_ = ready_;
  // Efforts at rest: what holding the pose takes (gravity compensation) before the first step.
  std::vector<double> gravity(q_.size());
  world_->gravityTorques(gravity.data());
  for (std::size_t j = 0; j < q_.size(); ++j)
    effort_[j] = params_.controller.gravity_compensation ? -gravity[j] : 0.0;
  hits_.clear();
  detector_->reset(tipPositions(), time_ns_);
}

void Simulation::setTrajectory(const JointTrajectory& trajectory, int64_t start_ns)
{
  if (start_ns < time_ns_)
  {
    std::ostringstream out;
    out << "the trajectory starts in the past (at " << start_ns * 1e-9 << " s, sim time is " << time_ns_ * 1e-9
        << " s)";
    throw TrajectoryError(out.str());
  }
  validateTrajectory(trajectory, bounds_);
  // Joints keep what they follow now as the start of the new trajectory.
  std::vector<double> now(joint_names_.size());
  reference(start_ns, now.data());
  std::vector<int> index;
  std::vector<double> start;
  for (const std::string& name : trajectory.joint_names)
  {
    index.push_back(world_->jointIndex(name));
    start.push_back(now[index.back()]);
  }
  hold_ = now;
  spline_ = std::make_unique<JointTrajectorySpline>(trajectory, start);
  spline_joint_ = index;
  start_ns_ = start_ns;
  scratch_q_.resize(spline_->size());
  scratch_qd_.resize(spline_->size());
  scratch_qdd_.resize(spline_->size());
}

void Simulation::reference(int64_t t_ns, double* q) const
{
  for (std::size_t j = 0; j < hold_.size(); ++j)
    q[j] = hold_[j];
  if (!spline_ || t_ns < start_ns_)
    return;
  spline_->sample(t_ns - start_ns_, scratch_q_.data(), scratch_qd_.data(), scratch_qdd_.data());
  for (std::size_t k = 0; k < spline_joint_.size(); ++k)
    q[spline_joint_[k]] = scratch_q_[k];
}

void Simulation::step()
{
  const int64_t next_ns = time_ns_ + params_.step_ns;
  const double dt = params_.step_ns * 1e-9;
  reference(next_ns, q_ref_next_.data());
  controller_->plan(*world_, q_.data(), q_ref_.data(), q_ref_next_.data(), dt);
  const std::vector<double>& velocity = controller_->motorVelocities();
  const std::size_t n = q_.size();

  // Each group (arm, head) is an island of its own: decide for each whether ODE has anything to solve.
  const std::vector<RobotWorld::Group>& groups = world_->groups();
  bool inverse_dynamics_done = false;
  bool any_fast = false, any_slow = false;
  for (std::size_t g = 0; g < groups.size(); ++g)
  {
    uint64_t* slow = nullptr;  // why ODE solves this group now
    if (!params_.fast_path)
      slow = &counts_.disabled;
    else if (world_->contactPossible(static_cast<int>(g)))
      slow = &counts_.contact;
    for (int j : groups[g].joints)
      if (!slow && !(q_[j] > bounds_[j].lower && q_[j] < bounds_[j].upper))  // ODE adds a limit row at a stop
        slow = &counts_.limit;
    if (!slow)
    {
      if (!inverse_dynamics_done)
      {
        for (std::size_t j = 0; j < n; ++j)
          qdd_[j] = (velocity[j] - qd_[j]) / dt;
        world_->inverseDynamics(qd_.data(), qdd_.data(), tau_.data());
        inverse_dynamics_done = true;
      }
      const std::vector<double>& gravity = controller_->gravityTorques();
      const std::vector<double>& budget = controller_->motorTorqueLimits();
      for (int j : groups[g].joints)
        if (!slow && std::abs(tau_[j] - gravity[j]) > params_.fast_path_torque_share * budget[j])
          slow = &counts_.torque;
    }
    solve_[g] = slow != nullptr;
    if (slow)
      ++*slow;
    else
      ++counts_.fast;
    any_fast = any_fast || !slow;
    any_slow = any_slow || slow;
  }
  if (any_slow)
  {
    controller_->apply(*world_);
    world_->step(dt, &solve_);
  }
  if (any_fast)
  {
    for (std::size_t j = 0; j < n; ++j)
      q_next_[j] = q_[j] + dt * velocity[j];
    for (std::size_t g = 0; g < groups.size(); ++g)
      fast_[g] = !solve_[g];
    world_->setState(q_next_, velocity, &fast_);
  }
  ++steps_;
  time_ns_ = next_ns;
  q_ref_.swap(q_ref_next_);
  readState();
  if (any_slow)
    controller_->efforts(*world_, solved_effort_.data());
  for (std::size_t j = 0; j < n; ++j)
    effort_[j] = solve_[world_->groupOfJoint(static_cast<int>(j))] ? solved_effort_[j] : tau_[j];
  detector_->update(tipPositions(), time_ns_, hits_);
}

void Simulation::readState()
{
  world_->readJoints(q_.data(), qd_.data());
}

KDL::Frame Simulation::linkPose(const std::string& link) const
{
  const int index = world_->linkIndex(link);
  if (index < 0)
    throw ModelError("the robot has no link '" + link + "'");
  return world_->linkPose(index);
}

std::vector<KDL::Vector> Simulation::tipPositions() const
{
  std::vector<KDL::Vector> out;
  for (std::size_t t = 0; t < world_->tips().size(); ++t)
    out.push_back(world_->tipPosition(static_cast<int>(t)));
  return out;
}

}  // namespace drum_sim_ode
