# The pose the drummer holds between trials and where every trajectory starts and ends: each stick
# tip about 0.15 m (within 1 cm) above the middle of its drums, among the strike planner's motion primitives (the mean
# of their start poses, moved with KDL until the tip is there), so that every drum is a short
# move away. Written by `rosrun drum_motion make_primitives --ready-out FILE`.
# Loaded under the parameter namespace `ready_pose` (a map joint name -> radians).
head_pan: 0.0
left_s0: -0.6520
left_s1: -0.2194
left_e0: -0.9996
left_e1: 1.5589
left_w0: 2.6461
left_w1: 1.4548
left_w2: -0.6928
right_s0: 0.1210
right_s1: -0.5361
right_e0: -0.0484
right_e1: 1.4344
right_w0: 0.5621
right_w1: 1.8023
right_w2: 2.0558
