#!/usr/bin/env bash
# The main job on built-in defaults, as far as the pipeline goes today: set-up; the robot and kit
# (URDF check, stick-down reachability); one recorded and verified trial (scripts/record.sh) with its
# audio as WAV; a dataset of simulated trials from two parallel workers (scripts/generate_dataset.sh)
# with its manifest; the check table of one trial. Training and evaluation join here with their issue.
# Everything goes under results/demo/.
set -euo pipefail
source "$(dirname "$0")/env.sh"
cd "$DRUMSIM_ROOT"
bash scripts/setup.sh
drumsim_source_workspace

out=results/demo
trials=${DEMO_TRIALS:-24}
mkdir -p "$out"
description=$(rospack find drum_description)

drumsim_log "1/4 robot and kit (KDL, stick pointing down, 0.1 rad from every joint limit)"
check_urdf "$description/urdf/drummer.urdf" | head -n 2
rosrun drum_description kit_report "$description/urdf/drummer.urdf" "$description/config/kit.yaml" \
  | tee "$out/kit_report.txt"

drumsim_log "2/4 one trial: tabs/rock_basic.tab -> $out/rock_basic.bag"
scripts/record.sh tabs/rock_basic.tab "$out/rock_basic.bag" --seed 1
rosrun drum_audio bag_to_wav "$out/rock_basic.bag" "$out/rock_basic.wav"
rosrun drum_audio synth_score tabs/rock_basic.tab "$out/rock_basic_desired.wav" --noise 0

drumsim_log "3/4 a dataset of $trials trials (tabs/ and generated ones) with 2 workers -> $out/dataset"
scripts/generate_dataset.sh --out "$out/dataset" --trials "$trials" -j 2 --seed 0 --tabs 'tabs/*.tab'

drumsim_log "4/4 the check of one dataset trial"
first=$(python -c "import csv,sys; print(next(csv.DictReader(open(sys.argv[1])))['bag'])" "$out/dataset/manifest.csv")
scripts/check_bag.sh "$out/dataset/$first" | tee "$out/check_first_trial.txt"

python - "$out/dataset/manifest.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
ok = sum(r["ok"] == "True" for r in rows)
beats = sum(int(r["beats"]) for r in rows)
sim = sum(float(r["duration_s"]) for r in rows)
f1 = sum(float(r["f1_2ms"]) * int(r["beats"]) for r in rows) / max(1, beats)
err = sum(float(r["mean_abs_error_ms"]) * int(r["beats"]) for r in rows) / max(1, beats)
print(f"\n{'dataset':<28} {len(rows)} trials, {sim:.1f} s of sim time, {beats} beats")
print(f"{'trials passing check_bag':<28} {ok} of {len(rows)}")
print(f"{'onset F1 at 2 ms':<28} {f1:.3f}")
print(f"{'mean |timing error|':<28} {err:.4f} ms")
PY
drumsim_log "written under $out: kit_report.txt, rock_basic.bag/.wav, rock_basic_desired.wav, dataset/, check_first_trial.txt"
drumsim_log "not there yet: training and evaluation of the multimodal network on the dataset (its issue is open)"
