# Private parameters of drum_planner (loaded under ~ by launch/planner.launch); `drum_tab check` reads
# this file too, so that a tab it accepts is one the node plays. drum_motion::PlannerParams holds the
# same defaults.

# Seconds between trajectory points. Every waypoint of the plan (each contact, apex, start and end
# pose) is a point as well, so that the simulator's quintic Hermite interpolation rebuilds the plan
# exactly.
sample_period: 0.005

# Tracking-lag compensation (calibrate against drum_sim_ode; 0 plans the ideal contact). Calibrated: 0 and 0,
# as drum_sim_ode follows the trajectory with no lag (every tab of tabs/: worst onset error 0.003 ms, mean
# 0.000 ms). Measure with `.venv/bin/python -m pytest src/drum_learning/test/test_tabs_in_simulator.py`
# (its summary table), or scripts/record.sh TAB BAG then scripts/check_bag.sh BAG; see drum_motion's README.
# time_advance: every contact is planned this many seconds before its beat (negative: later), for a
#   simulated arm that follows its command with a delay.
time_advance: 0.0
# extra_depth: metres below the playing surface the contact pose aims at (0..0.02), for a simulated tip
#   that stops short of its command; the planned tip then reaches the surface slightly before the beat.
extra_depth: 0.0

# Upward tip acceleration through each contact (m/s^2), capped where a joint would pass 80% of its
# acceleration limit: the larger, the shorter and shallower the planned dip below the surface after a
# beat (the drum stops the real stick there).
contact_deceleration: 9.0

# Fractions of the URDF velocity limits and of joint_limits' max_acceleration the plan may use.
velocity_scale: 1.0
acceleration_scale: 1.0

# Radians every joint keeps from its position limits.
position_margin: 0.02

# Seconds of a rest-to-rest move between two poses (from one drum's end pose to the next drum's start
# pose, to and from the ready pose) when the beats leave time for it.
transition_time: 0.6

# Metres the planner keeps the tip sphere from every drum but at a beat, checking each candidate motion
# every millisecond: a motion that would only graze a drum between those samples is refused while the
# planner can still choose another, not later by the whole plan's check (0: touching only).
touch_margin: 0.001

# Seconds between the samples of that check along each candidate motion.
touch_check_period: 0.001

# Read by drum_planner itself:
# primitives: the motion primitives file; empty: drum_motion's config/primitives.yaml.
primitives: ""
# wait_timeout: wall-clock seconds to wait for the simulator's /clock before giving up on a tab (the node
#   exits 1, the service answers ok=false). The trajectory is latched: a simulator that subscribes late
#   still gets it.
wait_timeout: 30.0
# tab (not set here): `rosrun drum_motion drum_planner _tab:=FILE` plays FILE once at start-up.
