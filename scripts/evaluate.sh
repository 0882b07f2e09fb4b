#!/usr/bin/env bash
# Evaluates a trained network on the held-out trials of a dataset and closes the loop through the simulator:
# a thin wrapper of `python -m drum_learning.evaluate` (run it with --help for every option).
#   scripts/evaluate.sh --checkpoint results/train/run1/checkpoint_best.pt --data results/dataset --out results/eval
#   scripts/evaluate.sh --checkpoint F --bilstm-checkpoint F2 --data DIR --tabs 'tabs/*.tab' --out DIR -j 2
# Writes DIR/metrics.json, DIR/report.md and its figures; the closed loop is skipped (and says so) without the nodes.
set -euo pipefail
source "$(dirname "$0")/env.sh"
cd "$DRUMSIM_ROOT"
bash scripts/setup.sh
drumsim_source_workspace
exec python -m drum_learning.evaluate "$@"
