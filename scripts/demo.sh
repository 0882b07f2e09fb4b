#!/usr/bin/env bash
# The main job on built-in defaults:
#   scripts/demo.sh [--only kit|trial|learning]
# set-up, then three stages, everything under results/demo/ (a rerun resumes what is complete):
#   kit       the robot and the kit: the URDF checked (check_urdf), stick-down reachability of every drum (KDL)
#   trial     one recorded and verified trial (scripts/record.sh) with its audio as WAV, the tab's ideal audio and
#             its video (bag_to_video: the head camera 8x with the recorded audio, H.264/AAC)
#   learning  python -m drum_learning.demo: a dataset of simulated trials from two parallel workers, the LSTM and
#             the BiLSTM networks trained side by side with the event networks (video and audio to drum contacts),
#             their evaluation (reconstruction, retrieval, the closed loop: desired audio or video -> learned motion
#             or decoded beats for the planner -> simulator -> hits, on held-out, never-seen and held-out-family
#             tabs, one trial filmed), report.md
# Environment: DEMO_TRIALS, DEMO_EPOCHS, DEMO_BILSTM_EPOCHS (defaults 300, 5, 4) size the learning stage, and
# DEMO_EVENT_EPOCHS the event networks' (default: the demo's, 4 for video and 8 for audio);
# DEMO_HELDOUT_TABS (default 12) held-out trials played in the closed loop; DEMO_TABS (default tabs/*.tab)
# the never-trained tabs; DEMO_OUT (default results/demo) the output folder.
set -euo pipefail
source "$(dirname "$0")/env.sh"
cd "$DRUMSIM_ROOT"

only=
case ${1:-} in
  "") ;;
  --only) only=${2:?--only needs kit, trial or learning}
          case $only in kit|trial|learning) ;; *) drumsim_die "--only: unknown stage '$only' (kit, trial, learning)" ;; esac ;;
  -h|--help) sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
  *) drumsim_die "unknown option '$1' (scripts/demo.sh --help)" ;;
esac

out=${DEMO_OUT:-results/demo}
trials=${DEMO_TRIALS:-300}
epochs=${DEMO_EPOCHS:-5}
bilstm_epochs=${DEMO_BILSTM_EPOCHS:-4}
heldout_tabs=${DEMO_HELDOUT_TABS:-12}
tabs=${DEMO_TABS-tabs/*.tab}

stage_kit() {
  local description urdf_log
  description=$(rospack find drum_description)
  urdf_log="$out/check_urdf.txt"
  drumsim_step "1/3 robot and kit (KDL, stick pointing down, 0.1 rad from every joint limit)" "$urdf_log"
  # Into a file first: a reader that stops early (| head) would kill check_urdf with SIGPIPE.
  check_urdf "$description/urdf/drummer.urdf" > "$urdf_log"
  sed -n '1,2p' "$urdf_log"
  drumsim_step "1/3 kit report" "$out/kit_report.txt"
  rosrun drum_description kit_report "$description/urdf/drummer.urdf" "$description/config/kit.yaml" \
    > "$out/kit_report.txt"
  cat "$out/kit_report.txt"
}

stage_trial() {
  drumsim_step "2/3 one trial: tabs/rock_basic.tab -> $out/rock_basic.bag"
  scripts/record.sh tabs/rock_basic.tab "$out/rock_basic.bag" --seed 1
  drumsim_step "2/3 the trial's audio: $out/rock_basic.wav, the tab's ideal audio: $out/rock_basic_desired.wav"
  rosrun drum_audio bag_to_wav "$out/rock_basic.bag" "$out/rock_basic.wav"
  rosrun drum_audio synth_score tabs/rock_basic.tab "$out/rock_basic_desired.wav" --noise 0
  drumsim_step "2/3 the trial's video (head camera 8x, its audio, the hits): $out/rock_basic.mp4"
  rosrun drum_audio bag_to_video "$out/rock_basic.bag" "$out/rock_basic.mp4"
  drumsim_step "2/3 checking $out/rock_basic.bag" "$out/check_rock_basic.txt"
  scripts/check_bag.sh "$out/rock_basic.bag" > "$out/check_rock_basic.txt"
  cat "$out/check_rock_basic.txt"
}

stage_learning() {
  drumsim_step "3/3 learning: $trials trials, the LSTM ($epochs epochs) and the BiLSTM ($bilstm_epochs), evaluation and the closed loop" \
    "$out/logs"
  python -m drum_learning.demo --out "$out" --trials "$trials" -j 2 --epochs "$epochs" \
    --bilstm-epochs "$bilstm_epochs" --heldout-tabs "$heldout_tabs" --tabs "$tabs" \
    ${DEMO_EVENT_EPOCHS:+--event-epochs "$DEMO_EVENT_EPOCHS"}
  drumsim_log "written under $out: kit_report.txt, rock_basic.bag/.wav/.mp4, rock_basic_desired.wav, check_rock_basic.txt,"
  drumsim_log "  dataset/ (bags and manifest.csv), model.pt, model_bilstm.pt, event_net_*.pt, stroke_library.npz, metrics.json,"
  drumsim_log "  report.md, fig_*.png, closed_loop_*.mp4"
}

drumsim_step "set-up"
bash scripts/setup.sh
drumsim_source_workspace
mkdir -p "$out"
if [ -n "$only" ]; then
  "stage_$only"
else
  stage_kit
  stage_trial
  stage_learning
fi
