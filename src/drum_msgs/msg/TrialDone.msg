# Published by the simulator on /drum_sim/trial_done when a trial's trajectory and tail have run.
Header header         # stamp = sim time the trial ended
uint32 trial          # counts trials since the simulator started, from 0
time start            # sim time the trajectory started
time end              # sim time the trial ended (start + trajectory duration + tail)
uint32 hits           # DrumHit contacts detected during the trial
bool ok               # false when the trial was cut short (e.g. a reset request)
string message
