# The fastest intervals (s) the strike planner plays: 8 strokes in a row on one drum per loudness
# mark, and normal strokes alternating between two drums of a stick; each rounded up to the ms and
# played at that value as `drum_tab check` plays a tab. Written by `rosrun drum_motion drum_tab
# limits --yaml`; random_tab draws its tabs within them (test_stroke_limits.py plays each).
single_stroke:
  SD: {ghost: 0.129, normal: 0.199, accent: 0.262}
  HH: {ghost: 0.063, normal: 0.106, accent: 0.159}
  CC: {ghost: 0.061, normal: 0.102, accent: 0.146}
  RC: {ghost: 0.067, normal: 0.109, accent: 0.156}
  T1: {ghost: 0.070, normal: 0.114, accent: 0.149}
  T2: {ghost: 0.135, normal: 0.206, accent: 0.268}
drum_change:
  SD-T2: 0.579
  HH-T1: 0.479
  CC-HH: 0.924
  CC-T1: 0.890
  RC-SD: 0.770
  RC-T2: 0.753
first_beat:  # the earliest time of a stick's first beat on each drum, from the ready pose
  SD: 0.286
  HH: 0.386
  CC: 0.544
  RC: 0.293
  T1: 0.413
  T2: 0.422
