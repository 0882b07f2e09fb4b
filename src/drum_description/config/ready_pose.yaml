# The pose the drummer holds between trials and where every trajectory starts and ends: each stick tip
# 0.15 m above the middle of its drums (found with KDL by drum_description::mostComfortableStrike).
# Loaded under the parameter namespace `ready_pose` (a map joint name -> radians).
head_pan: 0.0
left_s0: 0.0722
left_s1: -0.7677
left_e0: -1.2036
left_e1: 1.4891
left_w0: 0.0349
left_w1: 1.0121
left_w2: 1.5801
right_s0: 0.0126
right_s1: -0.6541
right_e0: 1.2223
right_e1: 1.5339
right_w0: -0.1602
right_w1: 0.9205
right_w2: -1.5433
