#!/usr/bin/env bash
# Runs every benchmark under bench/ (each an executable that prints a table and writes
# results/bench/NAME.json). Benchmarks, not tests: compare ratios measured in one run.
set -euo pipefail
source "$(dirname "$0")/../scripts/env.sh"
cd "$DRUMSIM_ROOT"
bash scripts/setup.sh
mkdir -p results/bench
ran=0
for bench in bench/*; do
  [ -f "$bench" ] && [ -x "$bench" ] && [ "$(basename "$bench")" != run.sh ] || continue
  drumsim_log "benchmark $(basename "$bench")"
  "$bench"
  ran=$((ran + 1))
done
drumsim_log "$ran benchmark(s) ran; results in results/bench/"
