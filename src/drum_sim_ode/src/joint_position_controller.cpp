#include "drum_sim_ode/joint_position_controller.h"

#include <algorithm>
#include <cmath>

namespace drum_sim_ode
{

JointPositionController::JointPositionController(const RobotWorld& world, const ControllerParams& params)
  : params_(params)
{
  if (!(params_.position_gain >= 0.0) || !std::isfinite(params_.position_gain))
    throw ModelError("position_gain must be a finite number >= 0, got " + std::to_string(params_.position_gain));
  for (const JointInfo& j : world.joints())
    effort_limit_.push_back(j.effort_limit);
  const std::size_t n = effort_limit_.size();
  velocity_.assign(n, 0.0);
  max_torque_ = effort_limit_;
  gravity_.assign(n, 0.0);
}

void JointPositionController::plan(const RobotWorld& world, const double* q, const double* q_ref,
                                   const double* q_ref_next, double dt)
{
  const std::size_t n = effort_limit_.size();
  if (params_.gravity_compensation)
  {
    world.gravityTorques(gravity_.data());
    for (std::size_t j = 0; j < n; ++j)
      gravity_[j] = -gravity_[j];
  }
  const double gain = std::min(params_.position_gain, 1.0 / dt);
  for (std::size_t j = 0; j < n; ++j)
  {
    velocity_[j] = (q_ref_next[j] - q_ref[j]) / dt + gain * (q_ref[j] - q[j]);
  }
}

void JointPositionController::apply(RobotWorld& world) const
{
  for (std::size_t j = 0; j < effort_limit_.size(); ++j)
  {
    world.setMotor(static_cast<int>(j), velocity_[j], max_torque_[j]);
    if (gravity_[j] != 0.0)
      world.addTorque(static_cast<int>(j), gravity_[j]);
  }
}

void JointPositionController::efforts(const RobotWorld& world, double* effort) const
{
  for (std::size_t j = 0; j < effort_limit_.size(); ++j)
    effort[j] = world.constraintTorque(static_cast<int>(j)) + gravity_[j];
}

}  // namespace drum_sim_ode
