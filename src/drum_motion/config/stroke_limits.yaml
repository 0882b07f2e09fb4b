# The fastest intervals (s) the strike planner plays: 8 strokes in a row on one drum per loudness
# mark, and normal strokes alternating between two drums of a stick; each rounded up to the ms and
# played at that value as `drum_tab check` plays a tab. Written by `rosrun drum_motion drum_tab
# limits --yaml`; random_tab draws its tabs within them (test_stroke_limits.py plays each).
single_stroke:
  SD: {ghost: 0.067, normal: 0.111, accent: 0.150}
  HH: {ghost: 0.067, normal: 0.109, accent: 0.161}
  CC: {ghost: 0.063, normal: 0.110, accent: 0.158}
  RC: {ghost: 0.072, normal: 0.122, accent: 0.172}
  T1: {ghost: 0.067, normal: 0.110, accent: 0.147}
  T2: {ghost: 0.064, normal: 0.106, accent: 0.145}
drum_change:
  SD-T2: 0.249
  HH-T1: 0.201
  CC-HH: 0.249
  CC-T1: 0.312
  RC-SD: 0.368
  RC-T2: 0.239
first_beat:  # the earliest time of a stick's first beat on each drum, from the ready pose
  SD: 0.286
  HH: 0.199
  CC: 0.320
  RC: 0.330
  T1: 0.264
  T2: 0.283
