#!/usr/bin/env bash
# Resolves the dependencies that the workspace's package.xml files declare to what installs them:
#   scripts/deps.sh debian|pip|keys [--src DIR] [--map FILE]
# debian: the Debian packages (one a line); pip: the venv's pip requirements; keys: every dependency key
# with the package.xml that declares it. Keys naming a package of the workspace itself are skipped. A key
# without an entry in the map (deps/rosdep.yaml) is an error naming the package.xml and its line.
# Bash and awk only: it runs before anything is installed.
set -euo pipefail
source "$(dirname "$0")/env.sh"
here=$DRUMSIM_ROOT
mode=${1:-}
case $mode in debian|pip|keys) shift ;; *) echo "usage: scripts/deps.sh debian|pip|keys [--src DIR] [--map FILE]" >&2; exit 2 ;; esac
src=$here/src map=$here/deps/rosdep.yaml
while [ $# -gt 0 ]; do
  case $1 in
    --src) src=${2:?--src needs a folder}; shift 2 ;;
    --map) map=${2:?--map needs a file}; shift 2 ;;
    *) echo "scripts/deps.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done
[ -f "$map" ] || { echo "scripts/deps.sh: $map: no such file" >&2; exit 1; }
mapfile -t manifests < <(find "$src" -name package.xml -not -path '*/build/*' | sort)
[ ${#manifests[@]} -gt 0 ] || { echo "scripts/deps.sh: no package.xml under $src" >&2; exit 1; }

awk -v mode="$mode" -v map="$map" '
  # The map: "key: {debian: [a, b]}" or "key: {debian: {pip: {packages: [a]}}}", one line a key.
  FILENAME == map {
    if ($0 ~ /^[ \t]*(#|$)/) next
    if (!match($0, /^[A-Za-z0-9_.+-]+:/)) { printf "%s:%d: expected \"key: {debian: [...]}\"\n", map, FNR > "/dev/stderr"; bad = 1; next }
    key = substr($0, 1, RLENGTH - 1)
    list = $0
    if (!sub(/^[^[]*\[/, "", list) || !sub(/\].*$/, "", list)) { printf "%s:%d: %s: no [package, ...] list\n", map, FNR, key > "/dev/stderr"; bad = 1; next }
    if (key in kind) { printf "%s:%d: %s: entered twice\n", map, FNR, key > "/dev/stderr"; bad = 1 }
    kind[key] = ($0 ~ /pip:/) ? "pip" : "debian"
    gsub(/[ \t]/, "", list)
    pkgs[key] = list
    next
  }
  # The manifests: first the names of the workspace own packages, then their dependencies.
  FNR == 1 { file = FILENAME }
  /<name>/ { n = $0; gsub(/.*<name>[ \t]*|[ \t]*<\/name>.*/, "", n); own[n] = 1 }
  {
    line = $0
    while (match(line, /<(build_|exec_|test_|buildtool_|build_export_|buildtool_export_|run_|doc_)?depend[^>]*>[^<]+</)) {
      dep = substr(line, RSTART, RLENGTH)
      line = substr(line, RSTART + RLENGTH)
      sub(/^[^>]*>[ \t]*/, "", dep); sub(/[ \t]*<$/, "", dep)
      ndeps++; dkey[ndeps] = dep; dwhere[ndeps] = file ":" FNR
    }
  }
  END {
    for (i = 1; i <= ndeps; i++) {
      k = dkey[i]
      if (k in own) continue
      if (!(k in kind)) { printf "%s: dependency \"%s\" has no entry in %s\n", dwhere[i], k, map > "/dev/stderr"; bad = 1; continue }
      if (mode == "keys") print k "\t" dwhere[i]
      used[k] = 1
    }
    used["drumsim-workspace"] = 1
    if ("drumsim-workspace-pip" in kind) used["drumsim-workspace-pip"] = 1
    if (!("drumsim-workspace" in kind)) { printf "%s: no drumsim-workspace entry\n", map > "/dev/stderr"; bad = 1 }
    if (bad) exit 1
    if (mode == "keys") exit 0
    for (k in used) if (kind[k] == mode) { n = split(pkgs[k], p, ","); for (j = 1; j <= n; j++) if (p[j] != "") out[p[j]] = 1 }
    for (p2 in out) print p2
  }
' "$map" "${manifests[@]}" | sort -u
