#!/usr/bin/env bash
# The main job on built-in defaults: set-up; the robot and kit (URDF check, stick-down reachability); one
# recorded and verified trial (scripts/record.sh) with its audio as WAV; then the learning demo
# (python -m drum_learning.demo): a dataset of simulated trials from two parallel workers, the LSTM and the
# BiLSTM networks trained side by side, their evaluation (reconstruction, retrieval, the closed loop audio ->
# motion -> simulator -> audio on held-out and never-seen tabs) and the report, ending with the headline table.
# Everything goes under results/demo/; a rerun resumes what is complete. DEMO_TRIALS, DEMO_EPOCHS and
# DEMO_BILSTM_EPOCHS change the dataset size and the training (defaults 300, 5, 4).
set -euo pipefail
source "$(dirname "$0")/env.sh"
cd "$DRUMSIM_ROOT"
bash scripts/setup.sh
drumsim_source_workspace

out=results/demo
trials=${DEMO_TRIALS:-300}
epochs=${DEMO_EPOCHS:-5}
bilstm_epochs=${DEMO_BILSTM_EPOCHS:-4}
mkdir -p "$out"
description=$(rospack find drum_description)

drumsim_log "1/3 robot and kit (KDL, stick pointing down, 0.1 rad from every joint limit)"
check_urdf "$description/urdf/drummer.urdf" | head -n 2
rosrun drum_description kit_report "$description/urdf/drummer.urdf" "$description/config/kit.yaml" \
  | tee "$out/kit_report.txt"

drumsim_log "2/3 one trial: tabs/rock_basic.tab -> $out/rock_basic.bag"
scripts/record.sh tabs/rock_basic.tab "$out/rock_basic.bag" --seed 1
rosrun drum_audio bag_to_wav "$out/rock_basic.bag" "$out/rock_basic.wav"
rosrun drum_audio synth_score tabs/rock_basic.tab "$out/rock_basic_desired.wav" --noise 0
scripts/check_bag.sh "$out/rock_basic.bag" | tee "$out/check_rock_basic.txt"

drumsim_log "3/3 learning: $trials trials, the LSTM ($epochs epochs) and the BiLSTM ($bilstm_epochs), evaluation and the closed loop"
python -m drum_learning.demo --out "$out" --trials "$trials" -j 2 --epochs "$epochs" --bilstm-epochs "$bilstm_epochs" --tabs 'tabs/*.tab'
drumsim_log "written under $out: kit_report.txt, rock_basic.bag/.wav, rock_basic_desired.wav, check_rock_basic.txt,"
drumsim_log "  dataset/ (bags and manifest.csv), model.pt, model_bilstm.pt, metrics.json, report.md, fig_*.png"
