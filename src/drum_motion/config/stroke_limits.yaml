# The fastest intervals (s) the strike planner plays: 8 strokes in a row on one drum per loudness
# mark, and normal strokes alternating between two drums of a stick; each rounded up to the ms and
# played at that value as `drum_tab check` plays a tab. Written by `rosrun drum_motion drum_tab
# limits --yaml`; random_tab draws its tabs within them (test_stroke_limits.py plays each).
single_stroke:
  SD: {ghost: 0.291, normal: 0.403, accent: 0.527}
  HH: {ghost: 0.265, normal: 0.372, accent: 0.483}
  CC: {ghost: 0.255, normal: 0.360, accent: 0.465}
  RC: {ghost: 0.267, normal: 0.371, accent: 0.480}
  T1: {ghost: 0.314, normal: 0.430, accent: 0.564}
  T2: {ghost: 0.306, normal: 0.417, accent: 0.540}
drum_change:
  SD-T2: 0.681
  HH-T1: 0.842
  CC-HH: 0.956
  CC-T1: 1.002
  RC-SD: 1.260
  RC-T2: 1.056
first_beat:  # the earliest time of a stick's first beat on each drum, from the ready pose
  SD: 0.669
  HH: 0.681
  CC: 0.664
  RC: 0.696
  T1: 0.628
  T2: 0.659
