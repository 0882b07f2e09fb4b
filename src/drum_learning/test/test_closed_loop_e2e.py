"""The closed loop on one short tab, end to end with the real nodes (skipped, saying which are missing, until
they are built): the planner's own trial; the same motion replayed as a raw trajectory through
DrumWorker.play_trajectory strikes the same beats; the network's motion from the tab's desired audio
(synth_score) runs through the simulator worker pool and is scored; the whole evaluation with the real tools."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from conftest import TINY
from drum_learning import evaluate, train
from drum_learning.config import build_config
from drum_learning.evaluation import closed_loop as cl
from drum_learning.evaluation import decoders, tabs
from drum_learning.evaluation.sim_pool import SimJob, SimResult, run_jobs
from drum_learning.evaluation.tabs import Beats
from drum_learning.io.bagreader import ARM_JOINTS
from drum_learning.motion.kinematics import Description
from drum_learning.motion.trajectory import TrajectoryOptions, check_trajectory, make_trajectory
from drum_learning.nets import inference

FIXTURES = Path(__file__).resolve().parent / "fixtures"
TAB = FIXTURES / "short.tab"

MISSING = tabs.missing_nodes()
pytestmark = pytest.mark.skipif(bool(MISSING), reason="needs the nodes, not built yet: " + ", ".join(MISSING))


@pytest.fixture(scope="module")
def work(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("closed_loop")


@pytest.fixture(scope="module")
def planner_trial(work: Path) -> SimResult:
    results = run_jobs(
        [SimJob("planner", "tab", tab_text=TAB.read_text(), keep_bag=True)], work, workers=1, progress=False
    )
    return results["planner"]


def test_the_planner_plays_the_tab(planner_trial: SimResult) -> None:
    assert planner_trial.ok, planner_trial.message
    reference = tabs.tab_beats(TAB)
    assert len(reference) == 4
    score = decoders.score_beats(reference, planner_trial.hits)
    assert score.onset_f1_20ms == 1.0 and score.right_drum_accuracy == 1.0, score


def test_the_planner_strikes_at_the_speeds_the_decoders_assume(planner_trial: SimResult) -> None:
    """Hits read back as the loudness the tab asked for: FULL_STRIKE_SPEED is drum_motion's kFullStrikeSpeed."""
    reference = tabs.tab_beats(TAB)
    order = np.argsort(planner_trial.hits.time_s)
    np.testing.assert_allclose(planner_trial.hits.velocity[order], reference.velocity, atol=0.05)


def test_a_replayed_raw_trajectory_strikes_the_same_beats(planner_trial: SimResult, work: Path) -> None:
    desc = Description.find(ARM_JOINTS)
    traj = make_trajectory(
        planner_trial.joint_time_s,
        planner_trial.joint_position,
        desc.limits,
        TrajectoryOptions(smoothing_s=0.0, blend_s=0.05),
    )
    assert check_trajectory(traj, desc.limits) == []
    result = run_jobs([SimJob("replay", "trajectory", trajectory=traj)], work, workers=1, progress=False)["replay"]
    assert result.ok, result.message
    score = decoders.score_beats(tabs.tab_beats(TAB), result.hits)
    assert score.onset_f1_50ms >= 0.9, score
    assert abs(score.mean_signed_error_ms) < 20.0


def test_a_recorded_command_through_the_conversion_strikes_what_it_struck(planner_trial: SimResult, work: Path) -> None:
    """The conversion replay: the planner trial's command, sampled as a learned motion is, through CONVERSION."""
    from drum_learning.data.trials import COMMAND_PERIOD_S, load_trial

    trial = load_trial(planner_trial.bag)
    t = np.arange(len(trial.command_position)) * COMMAND_PERIOD_S
    desc = Description.find(ARM_JOINTS)
    traj = cl.learned_trajectory(t, trial.command_position, trial.joints, desc.limits, t[-1])
    assert check_trajectory(traj, desc.limits) == []
    result = run_jobs([SimJob("conversion", "trajectory", trajectory=traj)], work, workers=1, progress=False)[
        "conversion"
    ]
    score = decoders.score_beats(tabs.tab_beats(TAB), result.hits)
    assert score.onset_f1_50ms >= 0.99 and score.mean_timing_error_ms <= 2.0, score


def test_a_stroke_library_learned_from_one_recording_drums_new_beat_times(planner_trial: SimResult, work: Path) -> None:
    """Learned motion on a short tab: the library of the planner's one recording, asked for the tab's beats 60 ms
    later, makes a motion that strikes them in the simulator (no planner involved)."""
    from drum_learning.data.trials import COMMAND_PERIOD_S, load_trial
    from drum_learning.motion.stroke_library import StrokeLibrary

    library = StrokeLibrary.fit([load_trial(planner_trial.bag)], COMMAND_PERIOD_S)
    reference = tabs.tab_beats(TAB)
    later = Beats(reference.time_s + 0.06, reference.drum, reference.stick, reference.velocity)
    duration = float(later.time_s.max()) + 1.0
    t, q = library.generate(cl.events_of(later), duration)
    traj = cl.learned_trajectory(t, q, library.joint_names, Description.find(ARM_JOINTS).limits, duration)
    result = run_jobs([SimJob("library", "trajectory", trajectory=traj)], work, workers=1, progress=False)["library"]
    score = decoders.score_beats(later, result.hits)
    assert score.onset_f1_50ms >= 0.9 and score.right_drum_accuracy == 1.0, score


def test_audio_to_motion_to_hits(bag_dir: Path, work: Path) -> None:
    out = work / "model"
    train.train(
        build_config(
            {
                **TINY,
                "bags": [str(bag_dir)],
                "cache_dir": str(work / "cache"),
                "out_dir": str(out),
                "threads": 1,
                "progress": False,
                "epochs": 1,
            }
        )
    )
    loaded = inference.load_model(out / train.LAST)
    samples, rate = tabs.synth_score(TAB, work / "short.wav")
    reference = tabs.tab_beats(TAB)
    duration = float(reference.time_s.max()) + 0.5
    query = cl.query_from_audio("short", samples, rate, loaded.config.features, duration)
    rec = cl.generate(loaded, query)
    desc = Description.find(ARM_JOINTS)
    traj = cl.motion_to_trajectory(
        rec.joints, query.time_s, loaded.config.features.joints, desc, TrajectoryOptions(), duration
    )
    decoded = Beats.from_rows(
        [(t, d, s, v) for t, d, s, v in zip(reference.time_s, reference.drum, reference.stick, reference.velocity)]
    )
    text, note = tabs.playable_tab(decoded, "short (decoded)", duration, work / "decoded.tab")
    assert text is not None, note
    results = run_jobs(
        [SimJob("network", "trajectory", trajectory=traj), SimJob("decoded", "tab", tab_text=text)],
        work,
        workers=2,
        progress=False,
    )
    assert results["network"].ok, results["network"].message  # an untrained network: any hits, but a whole trial
    assert results["network"].joint_position.shape[1] == 14
    score = decoders.score_beats(reference, results["decoded"].hits)
    assert score.onset_f1_20ms == 1.0, score  # a tab written from the beats plays them
    assert np.isfinite(decoders.score_beats(reference, results["network"].hits).onset_f1_50ms)


def test_evaluate_closes_the_loop(bag_dir: Path, work: Path) -> None:
    """The whole evaluation with the real tools on the synthetic dataset (a meaningless network, real plumbing):
    the held-out tab written back from its score, short.tab recorded by the planner for its video, every method
    from audio and video through the simulator pool, scored, reported."""
    out = work / "eval_model"
    train.train(
        build_config(
            {
                **TINY,
                "bags": [str(bag_dir)],
                "cache_dir": str(work / "cache"),
                "out_dir": str(out),
                "threads": 1,
                "progress": False,
                "epochs": 1,
                "tactile": True,
                "test_tabs": ["Fill C"],
                "val_tabs": ["Rock B"],
            }
        )
    )
    opts = evaluate.EvalOptions(
        checkpoint=out / train.LAST,
        data=[bag_dir],
        out=work / "eval",
        tabs=[TAB],
        cache_dir=work / "cache",
        jobs=2,
        progress=False,
        max_heldout_tabs=1,
        family_tabs=1,
    )
    m = evaluate.evaluate(opts)
    c = m["closed_loop"]
    assert "skipped" not in c
    assert c["oracle_planner"]["unseen_tabs"]["onset_f1_20ms"] == 1.0  # the planner plays short.tab
    assert {t["input"] for t in c["trials"]} == {"audio", "video", "recorded"}  # recorded: the conversion replay
    assert c["conversion_replay"]["heldout"]["beats"] > 0
    assert all(t["ok"] or t["message"] for t in c["trials"])
    ran = [t for t in c["trials"] if t["ok"]]
    assert ran and {t["method"] for t in ran} >= {"network", "retrieval"}
    assert c["audio"]["onset_f1_50ms"] is not None and (work / "eval" / "report.md").is_file()
    assert c["oracle_planner"]["held_out_family"]["beats"] > 0  # a long-family tab, drawn and played


def test_a_tiny_event_network_and_stroke_library_drum_desired_audio(planner_trial: SimResult, work: Path) -> None:
    """Learned motion end to end: an audio event network trained on the planner's one recording, given the tab's
    desired audio (synth_score, not the recording), decodes beats that the stroke library of that recording plays
    in the simulator; nothing of the planner runs at inference."""
    from drum_learning import train_events
    from drum_learning.data.trials import COMMAND_PERIOD_S, load_trial
    from drum_learning.motion.stroke_library import StrokeLibrary
    from drum_learning.nets.event_net import load_event_model

    out = work / "events_audio.pt"
    net = train_events.EventNetConfig(
        modality="audio", channels=(8, 16), features=16, hidden=16, window=32, stride=4, epochs=12, lr=5e-3
    )
    train_events.train_events(
        train_events.EventTrainOptions([Path(planner_trial.bag)], out, net, work / "cache", threads=1, progress=False)
    )
    model = load_event_model(out)
    trial = load_trial(planner_trial.bag, work / "cache", model.features)
    library = StrokeLibrary.fit([trial], COMMAND_PERIOD_S)
    t = (trial.frame_stamp_ns - trial.trial_start_ns) / 1e9
    stick_of = {d.code: d.stick for d in Description.find(ARM_JOINTS).kit.drums}
    params, _ = decoders.calibrate(
        lambda x, p: decoders.beats_from_tactile(x, t, model.drums, stick_of, p),
        [(model.tactile_of_trial(trial), Beats.from_trial(trial))],
        (0.3, 0.5, 0.7),
    )
    samples, rate = tabs.synth_score(TAB, work / "desired.wav")
    reference = tabs.tab_beats(TAB)
    duration = float(reference.time_s.max()) + 0.5
    tactile, time_s = cl.tactile_for_audio(model, samples, rate, duration, cl.noise_floor_rms([trial]))
    decoded, traj = cl.library_motion(
        tactile, time_s, model.drums, library, params, Description.find(ARM_JOINTS).limits, duration
    )
    result = run_jobs([SimJob("learned", "trajectory", trajectory=traj)], work, workers=1, progress=False)["learned"]
    assert result.ok, result.message
    score = decoders.score_beats(reference, result.hits)
    assert score.onset_f1_50ms >= 0.8 and score.right_drum_accuracy == 1.0, (score, decoded)
