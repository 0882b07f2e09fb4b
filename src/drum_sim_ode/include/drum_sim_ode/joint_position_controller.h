// Joint position mode, as on the real robot: every joint tracks its reference with a stiff, implicit velocity
// motor. For the step from t to t + dt the motor is asked for the velocity
//     (q_ref(t + dt) - q_ref(t)) / dt + position_gain * (q_ref(t) - q(t))
// which the constraint solver reaches within the step unless that needs more than the joint's effort limit.
// The first term is the reference's own motion over the step (feedforward), the second removes a share
// position_gain * dt of the error per step, so an unsaturated joint follows any reference with no lag. Gravity
// compensation, like Baxter's, adds the torque that holds the arm against gravity, and the motor may use only
// what of the URDF effort limit is left. ROS-free.
#pragma once

#include "drum_sim_ode/robot_world.h"

#include <vector>

namespace drum_sim_ode
{

struct ControllerParams
{
  double position_gain = 200.0;     // 1/s; at most 1/dt (1/dt corrects the whole error in one step)
  bool gravity_compensation = true;
};

class JointPositionController
{
public:
  JointPositionController(const RobotWorld& world, const ControllerParams& params);

  // Sets every joint's motor (and gravity torque) for the step of dt seconds from angles q, with the
  // reference q_ref now and q_ref_next at the end of the step.
  void command(RobotWorld& world, const double* q, const double* q_ref, const double* q_ref_next, double dt);
  // Actuator torque of each joint during the last commanded step: motor and limit plus gravity compensation.
  void efforts(const RobotWorld& world, double* effort) const;

  const ControllerParams& params() const { return params_; }

private:
  ControllerParams params_;
  std::vector<double> effort_limit_;
  std::vector<double> gravity_;  // compensation torque per joint, last step
};

}  // namespace drum_sim_ode
