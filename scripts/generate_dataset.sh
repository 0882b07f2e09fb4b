#!/usr/bin/env bash
# Many trials with parallel workers, resumable (see --help): drum_learning.generate_dataset.
set -euo pipefail
source "$(dirname "$0")/env.sh"
drumsim_source_workspace
exec python -m drum_learning.generate_dataset "$@"
