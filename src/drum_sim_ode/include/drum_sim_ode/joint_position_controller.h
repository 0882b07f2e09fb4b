// Joint position mode, as on the real robot: every joint tracks its reference with a stiff, implicit velocity
// motor. For the step from t to t + dt the motor is asked for the velocity
//     (q_ref(t + dt) - q_ref(t)) / dt + position_gain * (q_ref(t) - q(t))
// which the constraint solver reaches within the step unless that needs more than the joint's effort limit.
// The first term is the reference's own motion over the step (feedforward), the second removes a share
// position_gain * dt of the error per step, so an unsaturated joint follows any reference with no lag. The
// motor's torque is bounded by the joint's URDF effort limit. Gravity compensation, as on Baxter (whose gravity
// model runs underneath its joint controllers), adds the torque that holds the arm against gravity on top of
// it: without it the shoulders would spend up to 47 of their 50 N m holding the arm over the far drums.
// ROS-free.
#pragma once

#include "drum_sim_ode/robot_world.h"

#include <vector>

namespace drum_sim_ode
{

struct ControllerParams
{
  double position_gain = 200.0;  // 1/s; at most 1/dt (1/dt corrects the whole error in one step)
  bool gravity_compensation = true;
};

class JointPositionController
{
public:
  JointPositionController(const RobotWorld& world, const ControllerParams& params);

  // Works out, for the step of dt seconds from angles q with the reference q_ref now and q_ref_next at the
  // end of the step, every joint's motor velocity, its torque budget and the gravity compensation torque.
  void plan(const RobotWorld& world, const double* q, const double* q_ref, const double* q_ref_next, double dt);
  // Hands the plan to the ODE motors (and adds the gravity torques) for RobotWorld::step.
  void apply(RobotWorld& world) const;
  // Actuator torque of each joint during a step ODE solved: motor and limit plus gravity compensation.
  void efforts(const RobotWorld& world, double* effort) const;

  const std::vector<double>& motorVelocities() const { return velocity_; }
  const std::vector<double>& motorTorqueLimits() const { return max_torque_; }
  const std::vector<double>& gravityTorques() const { return gravity_; }
  const ControllerParams& params() const { return params_; }

private:
  ControllerParams params_;
  std::vector<double> effort_limit_;
  std::vector<double> velocity_;
  std::vector<double> max_torque_;
  std::vector<double> gravity_;  // compensation torque per joint
};

}  // namespace drum_sim_ode
