#!/usr/bin/env bash
# One trial to a verified rosbag:
#   scripts/record.sh TAB OUT.bag [--seed N] [--timeout S] [--param name=value ...]
# Starts a private roscore on a free port bound to 127.0.0.1, loads the description and every node's config
# (with use_sim_time), starts rosbag record of every topic of docs/contract.md, drum_synth, drum_sim and drum_planner, waits
# for the trial, stops every process it started (by PID), checks the bag and only then renames
# OUT.bag.partial to OUT.bag. A bad tab fails before anything starts; any node dying fails the run.
# --param takes a parameter path, e.g. drum_sim/camera/width=120 or drum_synth/noise_level=0.
# --timeout: wall-clock seconds the trial may take once the simulator starts (default 120); past it the
# run fails with the nodes' logs.
set -euo pipefail
source "$(dirname "$0")/env.sh"

usage() { sed -n '2,3p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
[ $# -ge 2 ] || usage
tab=$1 out=$2
shift 2
# rosbag record subscribes with a queue of 100 messages per topic, which an unpaced simulator (30x or more)
# overflows on a busy machine: by default the trial is paced at 4x real time (a 3 s trial then takes less
# than the start-up of the nodes). The dataset generator's own recorder has no such limit.
seed=0 timeout_s=120 params=(--param drum_sim/real_time_factor=4)
while [ $# -gt 0 ]; do
  case $1 in
    --seed) seed=${2:?--seed needs a value}; shift 2 ;;
    --timeout) timeout_s=${2:?--timeout needs seconds}; shift 2 ;;
    --param) params+=(--param "${2:?--param needs name=value}"); shift 2 ;;
    -h|--help) usage ;;
    *) drumsim_die "unknown option '$1'" ;;
  esac
done
[[ "$out" == *.bag ]] || drumsim_die "$out: the output must end in .bag"
[ -f "$tab" ] || drumsim_die "$tab: no such tab"
drumsim_source_workspace
partial="$out.partial"
mkdir -p "$(dirname "$out")"
rm -f "$partial" "$partial.bag"

# Parse and plan first: a malformed or infeasible tab stops here, with the planner's message.
rosrun drum_motion drum_tab check "$tab" > /dev/null

logs=$(mktemp -d "${TMPDIR:-/tmp}/drumsim_record.XXXXXX")
port=$(python -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI="http://127.0.0.1:$port" ROS_LOG_DIR="$logs/ros"
pids=() names=()

start() {  # start NAME CMD...: in its own process group, logged to $logs/NAME.log
  local name=$1
  shift
  # Line-buffered, so that a log read after a failure holds everything the node printed.
  PYTHONUNBUFFERED=1 setsid stdbuf -oL -eL "$@" > "$logs/$name.log" 2>&1 < /dev/null &
  pids+=($!)
  names+=("$name")
}

stop_all() {
  local i pid
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
    pid=${pids[i]}
    kill -0 "$pid" 2>/dev/null || continue
    kill -INT -- "-$pid" 2>/dev/null || true
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -KILL -- "-$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || true
  done
  pids=()
}

fail() {
  drumsim_log "error: $*"
  local name
  for name in "${names[@]}"; do
    [ -s "$logs/$name.log" ] && { echo "--- $name.log (last lines)" >&2; tail -n 8 "$logs/$name.log" >&2; }
  done
  stop_all
  rm -f "$partial" "$partial.bag" "$partial.bag.active"
  echo "logs: $logs" >&2
  exit 1
}
trap 'stop_all; rm -f "$partial" "$partial.bag" "$partial.bag.active"' INT TERM
trap 'stop_all' EXIT

start roscore roscore -p "$port"
for _ in $(seq 100); do
  python -c 'import os, rosgraph; rosgraph.Master("/probe", master_uri=os.environ["ROS_MASTER_URI"]).getPid()' \
    2>/dev/null && break
  sleep 0.1
done
python -m drum_learning.ros.rosworker --master "$ROS_MASTER_URI" --seed "$seed" "${params[@]}" \
  || fail "could not load the parameters"

topics=(/clock /joint_states /head_camera/image_raw /head_camera/camera_info /tf /tf_static
        /drum_sim/joint_trajectory /drum/score /drum/hits /drum/audio /drum_sim/trial_done)
# rosbag's C++ recorder (its Python wrapper does not survive SIGINT cleanly) names its file NAME.bag
# (NAME.bag.active while it records); it becomes OUT.bag.partial once closed.
start rosbag rosrun rosbag record -O "$partial.bag" "${topics[@]}" __name:=recorder
start drum_synth rosrun drum_audio drum_synth __name:=drum_synth
start drum_planner rosrun drum_motion drum_planner __name:=drum_planner _tab:="$(realpath "$tab")"
# The recorder and the synth subscribe before the simulator exists, which waits for them; the synth's audio
# reaches the recorder over a connection of its own, so that one is waited for here.
python -m drum_learning.ros.rosworker --master "$ROS_MASTER_URI" --wait-for-connection /drum_synth /drum/audio \
  || fail "the recorder did not connect to the synth's /drum/audio"
start drum_sim rosrun drum_sim_ode drum_sim __name:=drum_sim
sim_pid=${pids[-1]}

drumsim_log "recording $tab (master on port $port, logs in $logs)"
deadline=$((SECONDS + timeout_s))
while kill -0 "$sim_pid" 2>/dev/null; do
  [ "$SECONDS" -le "$deadline" ] || fail "the trial did not finish within $timeout_s s of wall time"
  for i in "${!pids[@]}"; do
    kill -0 "${pids[i]}" 2>/dev/null || [ "${pids[i]}" = "$sim_pid" ] || fail "${names[i]} died during the trial"
  done
  sleep 0.1
done
wait "$sim_pid" || fail "drum_sim failed"
sleep 0.3   # the synth renders the last window; the recorder writes it
stop_all
[ -s "$partial.bag" ] || fail "rosbag record wrote nothing"
mv "$partial.bag" "$partial"

if python -m drum_learning.check_bag "$partial"; then
  mv "$partial" "$out"
  drumsim_log "wrote $out"
  rm -rf "$logs"
else
  rm -f "$partial"
  drumsim_die "the bag failed its check; nothing was written (logs: $logs)"
fi
