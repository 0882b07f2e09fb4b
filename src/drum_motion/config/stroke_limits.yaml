# The fastest intervals (s) the strike planner plays: 8 strokes in a row on one drum per loudness
# mark, and normal strokes alternating between two drums of a stick; each rounded up to the ms and
# played at that value as `drum_tab check` plays a tab. Written by `rosrun drum_motion drum_tab
# limits --yaml`; random_tab draws its tabs within them (test_stroke_limits.py plays each).
single_stroke:
  SD: {ghost: 0.141, normal: 0.212, accent: 0.274}
  HH: {ghost: 0.082, normal: 0.128, accent: 0.173}
  CC: {ghost: 0.066, normal: 0.107, accent: 0.155}
  RC: {ghost: 0.072, normal: 0.114, accent: 0.167}
  T1: {ghost: 0.111, normal: 0.169, accent: 0.220}
  T2: {ghost: 0.148, normal: 0.222, accent: 0.280}
drum_change:
  SD-T2: 0.555
  HH-T1: 0.525
  CC-HH: 0.735
  CC-T1: 0.842
  RC-SD: 0.761
  RC-T2: 0.708
first_beat:  # the earliest time of a stick's first beat on each drum, from the ready pose
  SD: 0.292
  HH: 0.347
  CC: 0.354
  RC: 0.298
  T1: 0.407
  T2: 0.425
