# Sourced by every drumsim script: where things are, and an environment that never picks the pyenv
# python3 that may come first on PATH (pyenv and the like): catkin's CMake and the rosrun wrappers must see
# Debian's /usr/bin/python3, which owns rospy, rosbag and torch (docs/debian.md).
DRUMSIM_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
DRUMSIM_VENV="$DRUMSIM_ROOT/.venv"
export PATH="$DRUMSIM_VENV/bin:/usr/bin:/bin:/usr/sbin:/sbin:$PATH"
export PYTHONUNBUFFERED=1
# Compiled bytecode goes under build/, none among the sources; without it every Python process compiled the modules
# it imported anew (0.04 s of CPU in each dataset worker).
unset PYTHONDONTWRITEBYTECODE
export PYTHONPYCACHEPREFIX="$DRUMSIM_ROOT/build/pycache"
export ROS_IP=127.0.0.1
export ROS_HOSTNAME=127.0.0.1
export ROS_HOME="${ROS_HOME:-$DRUMSIM_ROOT/build/ros_home}"
export LP_NUM_THREADS="${LP_NUM_THREADS:-0}"   # llvmpipe renders on the calling thread

drumsim_log() { printf '\033[1m[drumsim]\033[0m %s\n' "$*" >&2; }
drumsim_die() { DRUMSIM_REPORTED=1; printf '\033[1;31m[drumsim] error:\033[0m %s\n' "$*" >&2; exit 1; }

# drumsim_step NAME [LOG]: what the script does now, and where its output goes, for the error report below.
drumsim_step() {
  DRUMSIM_STEP=$1 DRUMSIM_STEP_LOG=${2:-}
  drumsim_log "$1"
}

# No script dies silently: under `set -e` a failing command reports the step, the exit status, the place and
# the log to read, once (errtrace carries the trap into functions; the first report wins).
drumsim_on_error() {
  local rc=$1 line=$2 cmd=$3 file=${BASH_SOURCE[1]:-$0}
  # A subshell (a pipeline stage, $(...), <(...)) leaves the report to the command that it fails, if any.
  [ "${DRUMSIM_REPORTED:-0}" = 1 ] || [ "$BASH_SUBSHELL" -gt 0 ] && return 0
  DRUMSIM_REPORTED=1
  printf '\033[1;31m[drumsim] error:\033[0m %s failed with exit status %d at %s:%d: %s\n' \
    "${DRUMSIM_STEP:-$(basename "$0")}" "$rc" "$file" "$line" "$cmd" >&2
  [ -n "${DRUMSIM_STEP_LOG:-}" ] && printf '[drumsim] its log: %s\n' "$DRUMSIM_STEP_LOG" >&2
  return 0
}
if [[ $- == *e* ]]; then
  set -o errtrace
  trap 'drumsim_on_error $? $LINENO "$BASH_COMMAND"' ERR
fi

# The built workspace; setup.bash reads unset variables, so nounset is lifted around it.
drumsim_source_workspace() {
  [ -f "$DRUMSIM_ROOT/devel/setup.bash" ] || drumsim_die "the workspace is not built: run scripts/setup.sh"
  local had_u=0
  case $- in *u*) had_u=1; set +u ;; esac
  # shellcheck disable=SC1091
  source "$DRUMSIM_ROOT/devel/setup.bash"
  [ "$had_u" = 1 ] && set -u
  return 0
}
