# The six-piece kit of the original experiment, in front of the drummer.
# Loaded as the string parameter `kit_description` (see launch/description.launch) and parsed by
# drum_description::Kit. Every drum's frame has its origin at the centre of the playing surface and
# its z axis along the surface normal; the sticks strike that surface from above.
#
# Per drum:
#   code         tab row code (tabs/*.tab)
#   name         human name
#   stick        left | right: which stick plays it (left: hi-hat, crash, tom1; right: snare, ride, tom2)
#   position     centre of the playing surface in the `frame` frame, metres
#   rpy          orientation of the drum frame (roll, pitch, yaw, radians); optional, default flat
#   radius       playing-surface radius, metres
#   shell_depth  depth of the drawn shell below the surface, metres (visual only)
#   colour       rgb 0..1 of the playing surface, distinct and saturated so that the camera tells them apart
#   restitution  fraction of the normal impact speed the stick keeps on rebound (ODE bounce)
#   synth        the synthesised voice (drum_audio):
#     voice          membrane | snare | hihat | crash | ride
#     pitch_hz       fundamental of a membrane; lowest partial of a metal
#     decay_s        60 dB decay time of the fundamental
#     noise_level    level of the noise part (snare wires, cymbal wash) relative to the tonal part
#     noise_decay_s  60 dB decay time of the noise part (default decay_s)
#     brightness     0..1, share of energy that reaches the upper modes at full speed (default 0.5)
#     gain           mix level (default 1)
#     sample         optional path of a WAV file that replaces the synthetic voice
frame: base
drums:
  - code: SD
    name: snare
    stick: right
    position: [0.60, -0.18, -0.18]
    radius: 0.15
    shell_depth: 0.14
    colour: [0.95, 0.05, 0.05]    # red
    restitution: 0.55
    synth: {voice: snare, pitch_hz: 185.0, decay_s: 0.35, noise_level: 0.8, noise_decay_s: 0.22, brightness: 0.6, gain: 1.0}
  - code: HH
    name: hihat
    stick: left
    position: [0.62, 0.40, -0.08]
    radius: 0.13
    shell_depth: 0.02
    colour: [0.95, 0.90, 0.05]    # yellow
    restitution: 0.35
    synth: {voice: hihat, pitch_hz: 410.0, decay_s: 0.12, noise_level: 0.9, noise_decay_s: 0.08, brightness: 0.8, gain: 0.6}
  - code: CC
    name: crash
    stick: left
    position: [0.88, 0.56, 0.05]
    radius: 0.16
    shell_depth: 0.02
    colour: [0.90, 0.05, 0.90]    # magenta
    restitution: 0.30
    synth: {voice: crash, pitch_hz: 320.0, decay_s: 2.2, noise_level: 1.0, noise_decay_s: 1.6, brightness: 0.9, gain: 0.7}
  - code: RC
    name: ride
    stick: right
    position: [0.84, -0.55, 0.02]
    radius: 0.18
    shell_depth: 0.02
    colour: [0.05, 0.20, 0.95]    # blue
    restitution: 0.30
    synth: {voice: ride, pitch_hz: 520.0, decay_s: 2.8, noise_level: 0.35, noise_decay_s: 1.2, brightness: 0.7, gain: 0.6}
  - code: T1
    name: tom1
    stick: left
    position: [0.84, 0.14, -0.10]
    radius: 0.12
    shell_depth: 0.20
    colour: [0.05, 0.85, 0.10]    # green
    restitution: 0.50
    synth: {voice: membrane, pitch_hz: 160.0, decay_s: 0.6, noise_level: 0.05, noise_decay_s: 0.04, brightness: 0.45, gain: 1.0}
  - code: T2
    name: tom2
    stick: right
    position: [0.92, -0.18, -0.12]
    radius: 0.13
    shell_depth: 0.22
    colour: [0.05, 0.85, 0.90]    # cyan
    restitution: 0.50
    synth: {voice: membrane, pitch_hz: 120.0, decay_s: 0.7, noise_level: 0.05, noise_decay_s: 0.04, brightness: 0.45, gain: 1.0}
