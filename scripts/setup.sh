#!/usr/bin/env bash
# Installs what is missing (Debian packages as root, a venv for the pip-only pieces) and builds the
# catkin workspace in Release with its tests. Idempotent: with nothing to do it finishes in seconds.
set -euo pipefail
source "$(dirname "$0")/env.sh"
cd "$DRUMSIM_ROOT"

APT_PACKAGES=(
  build-essential cmake pkg-config catkin ros-cmake-modules
  libroscpp-dev librosconsole-dev libroslib-dev ros-message-generation ros-message-runtime
  python3-genmsg python3-gencpp python3-genpy python3-catkin-pkg
  libstd-msgs-dev python3-std-msgs libgeometry-msgs-dev python3-geometry-msgs
  libsensor-msgs-dev python3-sensor-msgs libtrajectory-msgs-dev python3-trajectory-msgs
  libros-rosgraph-msgs-dev python3-rosgraph-msgs libtf2-ros-dev python3-tf2-ros libtf2-msgs-dev python3-tf2-msgs
  librosbag-dev python3-rosbag python3-rospy python3-roslaunch python3-rosmaster python3-rostopic
  python3-rosnode python3-rosparam rosout rosbash ros-robot-state-publisher
  libgtest-dev librostest-dev python3-rostest python3-pytest libtopic-tools-dev
  liborocos-kdl-dev libkdl-parser-dev liburdfdom-dev liburdfdom-tools libyaml-cpp-dev
  libode-dev libopencv-dev libosmesa6-dev libsndfile1-dev
  python3-numpy python3-yaml python3-torch python3-scipy python3-matplotlib python3-tqdm
  python3-mir-eval python3-soundfile python3-mido python3-venv python3-pip
)
PIP_PACKAGES=(rosbags==0.11.9)

install_debian_packages() {
  local missing=()
  mapfile -t missing < <(dpkg-query -W -f='${db:Status-Status} ${Package}\n' "${APT_PACKAGES[@]}" 2>/dev/null \
    | awk '$1 == "installed" {print $2}' | sort -u | comm -13 - <(printf '%s\n' "${APT_PACKAGES[@]}" | sort -u))
  [ ${#missing[@]} -eq 0 ] && return 0
  [ "$(id -u)" -eq 0 ] || drumsim_die "missing Debian packages (run as root to install): ${missing[*]}"
  drumsim_log "installing ${#missing[@]} Debian packages: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
}

make_venv() {
  if "$DRUMSIM_VENV/bin/python" -c 'import rosbags, rospy, torch' 2>/dev/null; then return 0; fi
  drumsim_log "making the venv $DRUMSIM_VENV (Debian's python3, with its site packages) and installing ${PIP_PACKAGES[*]}"
  rm -rf "$DRUMSIM_VENV"
  /usr/bin/python3 -m venv --system-site-packages "$DRUMSIM_VENV"
  "$DRUMSIM_VENV/bin/pip" install -q --disable-pip-version-check "${PIP_PACKAGES[@]}"
}

# A fingerprint of the sources (names, sizes, times), so that a build with nothing new is skipped. What
# Python and pytest write next to the sources is not a source: a test run must not make the next set-up build.
source_fingerprint() {
  find src \( -name __pycache__ -o -name .pytest_cache -o -name '*.pyc' \) -prune -o -type f -printf '%P %s %T@\n' \
    | sort | md5sum | cut -d' ' -f1
}

build_workspace() {
  local stamp=build/.drumsim_source_fingerprint fingerprint
  fingerprint=$(source_fingerprint)
  if [ -f devel/setup.bash ] && [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$fingerprint" ]; then return 0; fi
  mkdir -p build
  drumsim_log "building the workspace (Release, with tests)"
  local start=$SECONDS
  catkin_make -DCMAKE_BUILD_TYPE=Release -DPYTHON_EXECUTABLE=/usr/bin/python3 \
    -DPython3_EXECUTABLE=/usr/bin/python3 -DCATKIN_ENABLE_TESTING=ON -j"$(nproc)" all tests \
    > build/build.log 2>&1 || { tail -n 60 build/build.log >&2; drumsim_die "the build failed; the whole log is in build/build.log"; }
  echo "$fingerprint" > "$stamp"
  drumsim_log "built in $((SECONDS - start)) s"
}

install_debian_packages
make_venv
build_workspace
