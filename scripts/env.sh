# Sourced by every drumsim script: where things are, and an environment that never picks the pyenv
# python3 that comes first on PATH on these machines (see ROS_ON_DEBIAN.md, traps 1 and 2).
DRUMSIM_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
DRUMSIM_VENV="$DRUMSIM_ROOT/.venv"
export PATH="$DRUMSIM_VENV/bin:/usr/bin:/bin:/usr/sbin:/sbin:$PATH"
export PYTHONUNBUFFERED=1
export PYTHONDONTWRITEBYTECODE=1   # no __pycache__ among the sources
export ROS_IP=127.0.0.1
export ROS_HOSTNAME=127.0.0.1
export ROS_HOME="${ROS_HOME:-$DRUMSIM_ROOT/build/ros_home}"
export LP_NUM_THREADS="${LP_NUM_THREADS:-0}"   # llvmpipe renders on the calling thread

drumsim_log() { printf '\033[1m[drumsim]\033[0m %s\n' "$*" >&2; }
drumsim_die() { printf '\033[1;31m[drumsim] error:\033[0m %s\n' "$*" >&2; exit 1; }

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
