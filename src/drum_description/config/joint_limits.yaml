# Acceleration limits for planning (rad/s^2), in MoveIt's joint_limits.yaml layout. The URDF holds the
# position, velocity and effort limits of Baxter; Baxter publishes no acceleration limits (MoveIt's
# generated config uses a placeholder of 1.0 everywhere), so these are ours: what the simulated joints
# reach at their URDF effort limits with margin, the wrist being light and fast.
joint_limits:
  left_s0:  {has_acceleration_limits: true, max_acceleration: 4.0}
  left_s1:  {has_acceleration_limits: true, max_acceleration: 4.0}
  left_e0:  {has_acceleration_limits: true, max_acceleration: 4.0}
  left_e1:  {has_acceleration_limits: true, max_acceleration: 4.0}
  left_w0:  {has_acceleration_limits: true, max_acceleration: 12.0}
  left_w1:  {has_acceleration_limits: true, max_acceleration: 12.0}
  left_w2:  {has_acceleration_limits: true, max_acceleration: 12.0}
  right_s0: {has_acceleration_limits: true, max_acceleration: 4.0}
  right_s1: {has_acceleration_limits: true, max_acceleration: 4.0}
  right_e0: {has_acceleration_limits: true, max_acceleration: 4.0}
  right_e1: {has_acceleration_limits: true, max_acceleration: 4.0}
  right_w0: {has_acceleration_limits: true, max_acceleration: 12.0}
  right_w1: {has_acceleration_limits: true, max_acceleration: 12.0}
  right_w2: {has_acceleration_limits: true, max_acceleration: 12.0}
  head_pan: {has_acceleration_limits: true, max_acceleration: 2.0}
