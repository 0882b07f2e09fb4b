#!/usr/bin/env bash
# The main job on built-in defaults. Today: set-up, then the robot and kit description (URDF check and the
# stick-down reachability of every drum). Each later part of the pipeline joins here as it lands.
set -euo pipefail
source "$(dirname "$0")/env.sh"
cd "$DRUMSIM_ROOT"
bash scripts/setup.sh
drumsim_source_workspace

out=results/demo
mkdir -p "$out"
description=$(rospack find drum_description)

drumsim_log "robot description: $description/urdf/drummer.urdf"
check_urdf "$description/urdf/drummer.urdf" | head -n 3
drumsim_log "kit and reachability (KDL, stick pointing down, 0.1 rad from every joint limit)"
rosrun drum_description kit_report "$description/urdf/drummer.urdf" "$description/config/kit.yaml" \
  | tee "$out/kit_report.txt"

drumsim_log "written: $out/kit_report.txt"
drumsim_log "not there yet: the simulator (drum_sim_ode), the planner (drum_motion), the synth (drum_audio),"
drumsim_log "  recording, dataset, training and evaluation (drum_learning); each lands with its issue."
