# drum_synth's parameters: the node's private parameters (launch/synth.launch loads this file) and what
# synth_score reads. The drums' own voices are in drum_description's kit.yaml (synth: ...).
# test_synth_config checks that these values are the library's built-in defaults.

# Hz, of /drum/audio and of every WAV the tools write.
sample_rate: 44100
# RMS of the white background noise mixed under the drums, as in the original framework (full scale 1;
# 0.003 is about -50 dBFS). 0 turns it off.
noise_level: 0.003
# Seeds all noise (the floor, the snare's wires, the cymbals' wash). Same hits, parameters and seed: the
# same samples, bit for bit.
seed: 0
# m/s: a hit this fast plays a drum of gain 1 at master_gain (and at its full brightness); just above the
# planner's accent (drum_tabs::impactSpeedOf(1) = 0.4 m/s), so that accents use most of the headroom.
reference_speed: 0.5
# Level grows as (speed / reference_speed) ^ loudness_exponent ...
loudness_exponent: 1.0
# ... up to this multiple of the reference level (a harder hit is no louder).
max_level: 2.0
# Headroom: the level of a reference hit. Several drums at once add up; the limiter takes the rest.
master_gain: 0.4
# The mix never exceeds this (a peak limiter with no look-ahead: it adds no latency and leaves everything
# below the threshold untouched).
limiter_threshold: 0.98
# s: how fast the limiter's gain recovers after a peak.
limiter_release_s: 0.08
# Where a hit with no contact point strikes (synth_score), as a fraction of the drum's radius (0 = the
# centre, which excites only the round modes). 0.5 is where the planner's primitives put the contact
# (drum_motion's contact_offset) and where every recorded hit lands, so desired audio sounds as recorded.
strike_radius: 0.5
# dBFS: a decaying drum below this is cut to exact silence (so that it costs nothing and the output
# returns to digital zero between hits when the noise floor is off).
silence_db: -120.0
# Relative `sample:` paths in the kit are read from here (synth.launch sets the kit's own folder;
# synth_score uses the folder of the kit file). Empty: the working directory.
sample_dir: ""
