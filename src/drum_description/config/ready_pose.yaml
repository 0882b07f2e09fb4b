# The pose the drummer holds between trials and where every trajectory starts and ends: each stick
# tip 0.15 m above the middle of its drums, among the strike planner's motion primitives (the mean
# of their start poses, moved with KDL until the tip is there), so that every drum is a short
# move away. Written by `rosrun drum_motion make_primitives --ready-out FILE`.
# Loaded under the parameter namespace `ready_pose` (a map joint name -> radians).
head_pan: 0.0
left_s0: -0.4436
left_s1: 0.6066
left_e0: -1.1406
left_e1: 1.3371
left_w0: -2.2405
left_w1: 1.5597
left_w2: -0.4531
right_s0: 0.0182
right_s1: 0.2040
right_e0: 0.1979
right_e1: 1.5779
right_w0: 1.1654
right_w1: 1.8216
right_w2: 1.4485
