# The pose the drummer holds between trials and where every trajectory starts and ends: each stick
# tip 0.15 m above the middle of its drums, among the strike planner's motion primitives (the mean
# of their start poses, moved with KDL until the tip is there), so that every drum is a short
# move away. Written by `rosrun drum_motion make_primitives --ready-out FILE`.
# Loaded under the parameter namespace `ready_pose` (a map joint name -> radians).
head_pan: 0.0
left_s0: -0.5686
left_s1: 0.4898
left_e0: -1.0720
left_e1: 1.2429
left_w0: -2.4930
left_w1: 1.5989
left_w2: -0.4556
right_s0: 0.2195
right_s1: -0.3653
right_e0: -0.2162
right_e1: 1.7660
right_w0: 1.0404
right_w1: 1.4769
right_w2: 1.3815
