#!/usr/bin/env bash
# Installs what is missing (Debian packages as root, a venv for the pip-only pieces) and builds the
# catkin workspace in Release with its tests. Idempotent: with nothing to do it finishes in seconds.
set -euo pipefail
source "$(dirname "$0")/env.sh"
cd "$DRUMSIM_ROOT"

# What to install comes from the package.xml files, resolved through deps/rosdep.yaml (scripts/deps.sh).
debian=$(bash scripts/deps.sh debian) || drumsim_die "the package.xml dependencies do not resolve (deps/rosdep.yaml)"
pip=$(bash scripts/deps.sh pip) || drumsim_die "the package.xml dependencies do not resolve (deps/rosdep.yaml)"
mapfile -t APT_PACKAGES <<<"$debian"
mapfile -t PIP_PACKAGES <<<"$pip"

install_debian_packages() {
  local missing=()
  mapfile -t missing < <(dpkg-query -W -f='${db:Status-Status} ${Package}\n' "${APT_PACKAGES[@]}" 2>/dev/null \
    | awk '$1 == "installed" {print $2}' | sort -u | comm -13 - <(printf '%s\n' "${APT_PACKAGES[@]}" | sort -u))
  [ ${#missing[@]} -eq 0 ] && return 0
  [ "$(id -u)" -eq 0 ] || drumsim_die "missing Debian packages (run as root to install): ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  mkdir -p build
  drumsim_step "installing ${#missing[@]} Debian packages: ${missing[*]}" "$DRUMSIM_ROOT/build/apt.log"
  local start=$SECONDS
  { apt-get update -qq && apt-get install -y -q --no-install-recommends "${missing[@]}"; } > build/apt.log 2>&1 \
    || { tail -n 30 build/apt.log >&2; drumsim_die "apt-get could not install the packages; the whole log is in build/apt.log"; }
  drumsim_log "installed in $((SECONDS - start)) s"
}

# The venv is remade when what deps/rosdep.yaml asks of pip changes (its stamp holds the requirements) or when a
# requirement is no longer installed in it.
venv_is_current() {
  local stamp=$DRUMSIM_VENV/.drumsim_pip_requirements
  [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$pip" ] || return 1
  "$DRUMSIM_VENV/bin/python" - "${PIP_PACKAGES[@]}" <<'PY' 2>/dev/null
import importlib.metadata, importlib.util, re, sys
assert all(importlib.util.find_spec(m) for m in ("rospy", "torch"))  # Debian's, through --system-site-packages
for requirement in filter(None, sys.argv[1:]):
    importlib.metadata.version(re.split(r"[=<>!~ ]", requirement)[0])
PY
}

make_venv() {
  venv_is_current && return 0
  drumsim_step "making the venv $DRUMSIM_VENV (Debian's python3, with its site packages) and installing ${PIP_PACKAGES[*]}"
  local start=$SECONDS
  rm -rf "$DRUMSIM_VENV"
  /usr/bin/python3 -m venv --system-site-packages "$DRUMSIM_VENV"
  if [ -n "$pip" ]; then "$DRUMSIM_VENV/bin/pip" install -q --disable-pip-version-check "${PIP_PACKAGES[@]}"; fi
  printf '%s' "$pip" > "$DRUMSIM_VENV/.drumsim_pip_requirements"
  drumsim_log "made in $((SECONDS - start)) s"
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
  drumsim_step "building the workspace (Release, with tests)" "$DRUMSIM_ROOT/build/build.log"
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
