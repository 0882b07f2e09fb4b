# The fastest intervals (s) the strike planner plays: 8 strokes in a row on one drum per loudness
# mark, and normal strokes alternating between two drums of a stick; each rounded up to the ms and
# played at that value as `drum_tab check` plays a tab. Written by `rosrun drum_motion drum_tab
# limits --yaml`; random_tab draws its tabs within them (test_stroke_limits.py plays each).
single_stroke:
  SD: {ghost: 0.068, normal: 0.112, accent: 0.153}
  HH: {ghost: 0.067, normal: 0.109, accent: 0.160}
  CC: {ghost: 0.066, normal: 0.114, accent: 0.163}
  RC: {ghost: 0.073, normal: 0.123, accent: 0.174}
  T1: {ghost: 0.067, normal: 0.110, accent: 0.146}
  T2: {ghost: 0.060, normal: 0.101, accent: 0.139}
drum_change:
  SD-T2: 0.247
  HH-T1: 0.192
  CC-HH: 0.255
  CC-T1: 0.275
  RC-SD: 0.349
  RC-T2: 0.242
first_beat:  # the earliest time of a stick's first beat on each drum, from the ready pose
  SD: 0.276
  HH: 0.202
  CC: 0.246
  RC: 0.243
  T1: 0.272
  T2: 0.202
