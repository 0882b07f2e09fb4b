#!/usr/bin/env bash
# Verifies a recorded trial against the quality bars of docs/contract.md (drum_learning.check_bag; rosbags, no master).
set -euo pipefail
source "$(dirname "$0")/env.sh"
drumsim_source_workspace
exec python -m drum_learning.check_bag "$@"
