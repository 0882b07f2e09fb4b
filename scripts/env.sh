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

# The built workspace. catkin's setup.bash runs two Python programs (its _setup_util.py and a hook that builds
# ROS_PACKAGE_PATH), 80-90 ms before any script's first step, each dataset's too; what it exports depends only on the
# variables it reads and on the files of the devel space and the hooks, so the exports it made are kept in
# build/workspace_env/ under a checksum of those variables and replayed while no such file is newer than them.
# setup.bash reads unset variables, so nounset is lifted around it.
drumsim_source_workspace() {
  [ -f "$DRUMSIM_ROOT/devel/setup.bash" ] || drumsim_die "the workspace is not built: run scripts/setup.sh"
  local had_u=0 name inputs cache sum
  case $- in *u*) had_u=1; set +u ;; esac
  inputs="$PATH|$CMAKE_PREFIX_PATH|$LD_LIBRARY_PATH|$PKG_CONFIG_PATH|$PYTHONPATH|$ROS_PACKAGE_PATH|$ROS_MASTER_URI"
  inputs+="|$ROS_DISTRO|$ROS_ETC_DIR|$ROS_VERSION|$ROS_PYTHON_VERSION|$CATKIN_SHELL|$_CATKIN_SETUP_DIR|$TMPDIR"
  sum=$(cksum <<< "$inputs") && sum=${sum%% *}
  cache="$DRUMSIM_ROOT/build/workspace_env/$sum.sh"
  if [ -n "$sum" ] && drumsim_cache_is_fresh "$cache"; then
    # shellcheck disable=SC1090
    source "$cache"
  else
    local -A before=()
    for name in $(compgen -e); do before[$name]=${!name}; done
    # shellcheck disable=SC1091
    source "$DRUMSIM_ROOT/devel/setup.bash"
    if [ -n "$sum" ] && mkdir -p "${cache%/*}" 2> /dev/null; then
      {
        for name in $(compgen -e); do
          [ "${before[$name]+set}" = set ] && [ "${before[$name]}" = "${!name}" ] || printf 'export %s=%q\n' "$name" "${!name}"
        done
      } > "$cache.$$" && mv -f "$cache.$$" "$cache" || rm -f "$cache.$$"
    fi
  fi
  [ "$had_u" = 1 ] && set -u
  return 0
}

# The cache file exists and nothing setup.bash reads has changed since it was written: the devel space's setup files
# and hooks (a rebuild rewrites them), and the hooks of the installed ROS packages.
drumsim_cache_is_fresh() {
  local f
  [ -f "$1" ] || return 1
  for f in "$DRUMSIM_ROOT"/devel/{setup.sh,setup.bash,_setup_util.py,.catkin,etc/catkin/profile.d} /etc/catkin/profile.d \
    /etc/catkin/profile.d/*; do
    [ -e "$f" ] && [ "$f" -nt "$1" ] && return 1
  done
  return 0
}
