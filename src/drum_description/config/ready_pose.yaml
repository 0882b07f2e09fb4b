# The pose the drummer holds between trials and where every trajectory starts and ends: each stick
# tip 0.15 m above the middle of its drums, among the strike planner's motion primitives (the mean
# of their start poses, moved with KDL until the tip is there), so that every drum is a short
# move away. Written by `rosrun drum_motion make_primitives --ready-out FILE`.
# Loaded under the parameter namespace `ready_pose` (a map joint name -> radians).
head_pan: 0.0
left_s0: -0.3753
left_s1: 0.5956
left_e0: -1.0913
left_e1: 1.4015
left_w0: -2.2084
left_w1: 1.5161
left_w2: -0.4278
right_s0: 0.0201
right_s1: 0.2061
right_e0: 0.2728
right_e1: 1.6033
right_w0: 1.1356
right_w1: 1.7843
right_w2: 1.5106
