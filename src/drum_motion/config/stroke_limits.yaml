# The fastest intervals (s) the strike planner plays: 8 strokes in a row on one drum per loudness
# mark, and normal strokes alternating between two drums of a stick; each rounded up to the ms and
# played at that value as `drum_tab check` plays a tab. Written by `rosrun drum_motion drum_tab
# limits --yaml`; random_tab draws its tabs within them (test_stroke_limits.py plays each).
single_stroke:
  SD: {ghost: 0.070, normal: 0.115, accent: 0.155}
  HH: {ghost: 0.067, normal: 0.109, accent: 0.161}
  CC: {ghost: 0.062, normal: 0.108, accent: 0.156}
  RC: {ghost: 0.073, normal: 0.123, accent: 0.173}
  T1: {ghost: 0.067, normal: 0.110, accent: 0.146}
  T2: {ghost: 0.061, normal: 0.103, accent: 0.142}
drum_change:
  SD-T2: 0.264
  HH-T1: 0.197
  CC-HH: 0.257
  CC-T1: 0.284
  RC-SD: 0.351
  RC-T2: 0.242
first_beat:  # the earliest time of a stick's first beat on each drum, from the ready pose
  SD: 0.277
  HH: 0.208
  CC: 0.258
  RC: 0.253
  T1: 0.276
  T2: 0.206
