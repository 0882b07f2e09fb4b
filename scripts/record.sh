#!/usr/bin/env bash
# One trial to a verified rosbag:
#   scripts/record.sh TAB OUT.bag [--seed N] [--timeout S] [--param name=value ...]
# Checks the tab, starts a private ROS master on a free port bound to 127.0.0.1, loads the description and
# every node's config (with use_sim_time), and plays the trial in one process, drum_recording's trial_pipeline:
# the recorder, the synth, the simulator and the planner as nodelets of one manager, every topic of
# docs/contract.md recorded to OUT.bag.partial. It then stops the master, checks the bag and only then renames it
# to OUT.bag. A bad tab fails before the trial starts; a trial that fails leaves no bag and prints the log's end.
# --param takes a parameter path, e.g. drum_sim/camera/width=120 or drum_synth/noise_level=0.
# --timeout: wall-clock seconds the trial may take once its trajectory is published (default 120).
set -euo pipefail
source "$(dirname "$0")/env.sh"

usage() { sed -n '2,3p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
[ $# -ge 2 ] || usage
tab=$1 out=$2
shift 2
seed=0 timeout_s=120 params=()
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
rm -f "$partial"

libexec() {  # libexec PKG EXE: the workspace's build of it (rosrun's own look-up takes longer than a trial's check)
  local path=$DRUMSIM_ROOT/devel/lib/$1/$2
  [ -x "$path" ] || path=$(catkin_find --first-only --libexec "$1")/$2
  [ -x "$path" ] || drumsim_die "$1/$2 is not built (scripts/setup.sh builds the workspace)"
  echo "$path"
}

# The parameter upload and the bag check do no linear algebra: OpenBLAS's thread pool, which numpy starts, would cost
# them more CPU than their work.
export OPENBLAS_NUM_THREADS=${OPENBLAS_NUM_THREADS:-1}
logs=$(mktemp -d "${TMPDIR:-/tmp}/drumsim_record.XXXXXX")
port=$(python -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI="http://127.0.0.1:$port" ROS_IP=127.0.0.1 ROS_LOG_DIR="$logs/ros"
master=

stop_master() {
  [ -n "$master" ] || return 0
  kill -TERM -- "-$master" 2>/dev/null || true
  wait "$master" 2>/dev/null || true
  master=
}

fail() {
  drumsim_log "error: $*"
  local log
  for log in "$logs"/*.log; do
    [ -s "$log" ] && { echo "--- $(basename "$log") (last lines)" >&2; tail -n 12 "$log" >&2; }
  done
  stop_master
  rm -f "$partial"
  echo "logs: $logs" >&2
  exit 1
}
trap 'stop_master; rm -f "$partial"' INT TERM
trap 'stop_master' EXIT

# A bare master: roscore's roslaunch and rosout cost more than the trial, and nothing here reads them. It starts
# while the tab is parsed and planned: a malformed or infeasible tab stops here, with the planner's message.
setsid rosmaster --core -p "$port" > "$logs/rosmaster.log" 2>&1 < /dev/null &
master=$!
if ! "$(libexec drum_motion drum_tab)" check "$tab" > /dev/null; then
  stop_master
  rm -rf "$logs"
  exit 1
fi
python -m drum_learning.ros.rosworker --master "$ROS_MASTER_URI" --seed "$seed" "${params[@]}" \
  || fail "could not load the parameters"

drumsim_log "recording $tab (master on port $port, logs in $logs)"
"$(libexec drum_recording trial_pipeline)" --tab "$(realpath "$tab")" --bag "$partial" --timeout "$timeout_s" > "$logs/trial_pipeline.log" 2>&1 \
  || fail "the trial failed (trial_pipeline exited with $?)"
stop_master
[ -s "$partial" ] || fail "the recorder wrote nothing"

if python -m drum_learning.check_bag "$partial"; then
  mv "$partial" "$out"
  drumsim_log "wrote $out"
  rm -rf "$logs"
else
  rm -f "$partial"
  drumsim_die "the bag failed its check; nothing was written (logs: $logs)"
fi
