#!/usr/bin/env bash
# Trains the multimodal integration network on trial bags: a thin wrapper of `python -m drum_learning.train`
# (run it with --help for every option). Builds the workspace first if needed.
#   scripts/train.sh --bags results/dataset --epochs 30 --out-dir results/train/run1
#   scripts/train.sh --config my.yaml --resume auto
# Data parallel on one machine: python -m torch.distributed.run --nproc_per_node 2 -m drum_learning.train ...
set -euo pipefail
source "$(dirname "$0")/env.sh"
cd "$DRUMSIM_ROOT"
bash scripts/setup.sh
drumsim_source_workspace
exec python -m drum_learning.train "$@"
