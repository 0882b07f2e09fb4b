# Acceleration limits for planning (rad/s^2), in MoveIt's joint_limits.yaml layout. The URDF holds the
# position, velocity and effort limits of Baxter; Baxter publishes no acceleration limits, so these are
# derived from the URDF's inertias and effort limits (drum_motion::deriveAccelerationLimits, KDL's
# ChainDynParam): each joint's effort limit over the largest inertia its motor turns (M_ii of the
# joint-space inertia matrix) among the configurations the kit may need (the contact pose of every stick
# attitude make_primitives chooses among, on every drum of the arm's stick), divided by a margin of 2.00: the rest of the torque
# is left to the coupling with the arm's other joints, the velocity terms and the motors' correction of
# tracking error. Gravity takes nothing: the simulator compensates it on top of the effort limit, as
# Baxter does. Rounded down to 1 rad/s^2; each line's comment: effort / inertia.
# Written by `rosrun drum_motion make_joint_limits`; do not edit (test_joint_limits checks it).
joint_limits:
  left_s0:  {has_acceleration_limits: true, max_acceleration: 6.0}  # 50 N m / 3.8947 kg m^2
  left_s1:  {has_acceleration_limits: true, max_acceleration: 7.0}  # 50 N m / 3.2004 kg m^2
  left_e0:  {has_acceleration_limits: true, max_acceleration: 23.0}  # 50 N m / 1.0831 kg m^2
  left_e1:  {has_acceleration_limits: true, max_acceleration: 31.0}  # 50 N m / 0.7828 kg m^2
  left_w0:  {has_acceleration_limits: true, max_acceleration: 108.0}  # 15 N m / 0.0689 kg m^2
  left_w1:  {has_acceleration_limits: true, max_acceleration: 130.0}  # 15 N m / 0.0577 kg m^2
  left_w2:  {has_acceleration_limits: true, max_acceleration: 3148.0}  # 15 N m / 0.0024 kg m^2
  right_s0: {has_acceleration_limits: true, max_acceleration: 6.0}  # 50 N m / 3.9700 kg m^2
  right_s1: {has_acceleration_limits: true, max_acceleration: 7.0}  # 50 N m / 3.2328 kg m^2
  right_e0: {has_acceleration_limits: true, max_acceleration: 23.0}  # 50 N m / 1.0829 kg m^2
  right_e1: {has_acceleration_limits: true, max_acceleration: 31.0}  # 50 N m / 0.7831 kg m^2
  right_w0: {has_acceleration_limits: true, max_acceleration: 108.0}  # 15 N m / 0.0689 kg m^2
  right_w1: {has_acceleration_limits: true, max_acceleration: 130.0}  # 15 N m / 0.0577 kg m^2
  right_w2: {has_acceleration_limits: true, max_acceleration: 3148.0}  # 15 N m / 0.0024 kg m^2
  head_pan: {has_acceleration_limits: true, max_acceleration: 1464.0}  # 10 N m / 0.0034 kg m^2
