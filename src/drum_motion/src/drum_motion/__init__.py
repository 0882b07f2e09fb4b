"""drum_motion's Python tools: random playable tabs for datasets (random_tab) and General MIDI drum files as tabs
(midi_to_tab); tab_files holds what both read and write. `rosrun drum_motion random_tab|midi_to_tab` runs them."""
