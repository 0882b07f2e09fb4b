"""evaluate and report on a tiny synthetic dataset and checkpoint: metrics.json with its keys, report.md, figures.

The closed loop runs through stand-in tools, so that the whole orchestration, scoring and plotting is exercised
without the nodes: the stand-in simulator strikes a tab's beats, and a raw trajectory where forward kinematics puts a
stick tip through a drum (so a motion that misses the drums strikes nothing); test_closed_loop_e2e runs the real one.
"""

import json
import re
from pathlib import Path

import numpy as np
import pytest

from conftest import TINY
from drum_learning import evaluate, train, train_events
from drum_learning.config import build_config
from drum_learning.data.random_tabs import generator, stroke_limits
from drum_learning.data.trials import Trial, load_trial
from drum_learning.evaluation import closed_loop as cl
from drum_learning.evaluation import decoders, tabs
from drum_learning.evaluation.retrieval import RetrievalBank, retrieval_joints, sliding_means, unit_rows
from drum_learning.evaluation.sim_pool import SimJob, SimResult
from drum_learning.evaluation.tabs import Beats
from drum_learning.io.bagreader import ARM_JOINTS
from drum_learning.motion.kinematics import Description


def tiny_model(bags: Path, out: Path, **kw) -> Path:
    cfg = build_config(
        {
            **TINY,
            "bags": [str(bags)],
            "cache_dir": str(out.parent / "cache"),
            "out_dir": str(out),
            "threads": 1,
            "progress": False,
            "lr": 3e-3,
            "val_tabs": ["Rock B"],
            "test_tabs": ["Fill C"],
            **kw,
        }
    )
    train.train(cfg)
    return out / train.LAST


@pytest.fixture(scope="module")
def checkpoints(bag_dir: Path, tmp_path_factory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("eval_models")
    models = {
        "lstm": tiny_model(bag_dir, root / "lstm", epochs=4, tactile=True),
        "bilstm": tiny_model(bag_dir, root / "bilstm", epochs=2, tactile=True, bidirectional=True),
    }
    for modality in ("image", "audio"):  # event networks on the LSTM's split
        net = train_events.EventNetConfig(
            modality=modality, channels=(4,), features=6, hidden=6, window=8, stride=4, epochs=1
        )
        models[f"events_{modality}"] = root / f"events_{modality}.pt"
        train_events.train_events(
            train_events.EventTrainOptions(
                [bag_dir],
                models[f"events_{modality}"],
                net,
                root / "cache",
                split_of=models["lstm"],
                image_size=16,
                threads=1,
                progress=False,
            )
        )
    return models


def parse_tab(text: str) -> Beats:
    """Beats of a tab as tab_from_beats writes it (the stand-in for drum_tab beats)."""
    head = dict(re.findall(r"^(\w+):\s*(\S+)", text, re.M))
    cell = 60.0 / (float(head["tempo"]) * int(head["grid"]))
    lead = float(head.get("lead_in", 1.0))
    stick = {"SD": "right", "RC": "right", "T2": "right", "HH": "left", "CC": "left", "T1": "left"}
    level = {"g": 0.3, "x": 0.7, "o": 0.7, "X": 1.0, "O": 1.0}
    rows = []
    for code, cells in re.findall(r"^(\w\w)\|(.*)\|\s*$", text, re.M):
        for k, c in enumerate(cells.replace("|", "")):
            if c != "-":
                rows.append((lead + k * cell, code, stick[code], level[c]))
    return Beats.from_rows(rows)


class FakeTools(evaluate.Tools):
    """drum_tab, synth_score and the simulator, stood in for: the 'simulator' strikes the tab it is given, or, for
    a raw trajectory, where its stick tips reach a drum's surface (forward kinematics of the positions sent)."""

    def __init__(self, audio_of: dict[str, Trial], recording: Path = None):
        super().__init__(progress=False)
        self.audio_of = audio_of
        self.recording = recording  # the bag a planner trial of an unseen tab "records"
        self.jobs_seen: list[SimJob] = []
        self.references: dict[str, Beats] = {}
        self.filmed: list[tuple] = []
        self.family_seeds: list[int] = []

    def missing(self):
        return []

    def tab_beats(self, tab: Path) -> Beats:
        beats = parse_tab(tab.read_text())
        self.references[tab.stem] = beats
        return beats

    def synth_score(self, tab: Path, wav: Path):
        trial = self.audio_of[tab.stem]
        return trial.audio_samples, trial.sample_rate

    def playable_tab(self, beats, title, duration_s, path):
        return (
            (tabs.tab_from_beats(tabs.prune_beats(beats, 0.1), title, duration_s), "ok")
            if len(beats)
            else (None, "none")
        )

    def run(self, jobs, out_dir):
        self.jobs_seen += list(jobs)
        out = {}
        for j in jobs:
            if j.kind == "tab":
                hits = parse_tab(j.tab_text)
                out[j.name] = SimResult(
                    j.name, True, hits=hits, bag=str(self.recording) if j.name.endswith("__planner") else ""
                )
            else:
                traj = j.trajectory
                hits = decoders.beats_from_kinematics(
                    traj.positions,
                    traj.time_from_start_s,
                    traj.joint_names,
                    Description.find(ARM_JOINTS),
                    decoders.DecoderParams(0.0),
                )
                out[j.name] = SimResult(
                    j.name,
                    True,
                    hits=hits,
                    joint_time_s=j.trajectory.time_from_start_s,
                    joint_position=j.trajectory.positions,
                    bag=str(self.recording) if j.keep_bag else "",
                )
        return out

    def family_tab(self, seed):
        self.family_seeds.append(seed)
        return tabs.tab_from_beats(
            Beats.from_rows([(0.4, "SD", "right", 0.7), (0.5, "HH", "left", 0.7)]), "family", 1.0
        )

    def bag_to_video(self, bag, mp4, desired_wav):
        self.filmed.append((Path(bag), Path(mp4), Path(desired_wav)))
        Path(mp4).write_bytes(b"an mp4")
        return ""


def test_evaluation_writes_metrics_report_and_figures(checkpoints, bag_dir: Path, tmp_path: Path, good_bags) -> None:
    loaded = evaluate.inference.load_model(checkpoints["lstm"])
    fill_c = load_trial(good_bags["Fill C"], None, loaded.config.features)
    unseen = tmp_path / "never_seen.tab"  # a tab the network never saw: planner-recorded for its video
    unseen.write_text(
        tabs.tab_from_beats(Beats.from_rows([(0.3, "SD", "right", 0.7), (0.6, "HH", "left", 1.0)]), "Never seen", 1.0)
    )
    rock_b = load_trial(good_bags["Rock B"], None, loaded.config.features)
    tools = FakeTools(
        {"heldout_Fill_C": fill_c, "validation_Rock_B": rock_b, "never_seen": fill_c, "family_00": rock_b},
        recording=good_bags["Rock A"],
    )
    opts = evaluate.EvalOptions(
        checkpoint=checkpoints["lstm"],
        data=[bag_dir],
        out=tmp_path / "eval",
        bilstm_checkpoint=checkpoints["bilstm"],
        cache_dir=tmp_path / "cache",
        jobs=1,
        progress=False,
        threads=1,
        tabs=[unseen],
        video=True,
        family_tabs=1,
        events=[checkpoints["events_image"], checkpoints["events_audio"]],
    )
    result = evaluate.evaluate(opts, tools)
    out = tmp_path / "eval"
    # one closed-loop trial filmed: the first network motion from audio, its bag kept, its desired audio beside it
    kept = [j for j in tools.jobs_seen if j.keep_bag and not j.name.endswith("__planner")]
    assert [j.name for j in kept] == ["heldout_Fill_C__audio__lstm__network"]
    assert tools.filmed == [
        (
            good_bags["Rock A"],
            out / "closed_loop_heldout_Fill_C__audio__lstm__network.mp4",
            out / "closed_loop" / "audio" / "heldout_Fill_C.wav",
        )
    ]
    m = json.loads((out / "metrics.json").read_text())
    # the keys the issue names
    assert m["closed_loop"]["audio"]["onset_f1_50ms"] is not None
    assert m["closed_loop"]["audio"]["onset_f1_20ms"] is not None
    assert m["closed_loop"]["video"]["onset_f1_50ms"] is not None
    assert len(m["reconstruction"]) == 15  # tactile model: 15 input subsets
    assert set(m["reconstruction"]["audio"]) == {"image", "audio", "joints", "tactile"}
    e = m["reconstruction"]["audio"]["joints"]
    assert e["vs_mean"] == pytest.approx(e["mse"] / e["mean_baseline"])
    assert e["vs_nn"] == pytest.approx(e["mse"] / e["nn_baseline"])
    assert m["retrieval"]["audio->image"]["R@1"] <= m["retrieval"]["audio->image"]["R@5"] <= 1.0
    assert set(m["by_model"]) == {"lstm", "bilstm"}
    # from audio, the learned methods of both networks and the planner ones of the last; from video, the first
    # network's own motion beside the image event network; on held-out, validation, unseen and family tabs; each
    # role's method is the one of its methods best on the validation tab
    methods = m["closed_loop"]["audio"]["methods"]
    assert {f"{n}/{k}" for n in ("lstm", "bilstm") for k in ("network", "retrieval", "stroke_library")} | {
        "bilstm/planner_tactile",
        "bilstm/planner_kinematics",
    } <= set(methods)
    assert not {"lstm/planner_tactile", "lstm/planner_kinematics"} & set(methods)
    assert {k for k in m["closed_loop"]["video"]["methods"] if k.startswith("lstm/")} == {
        "lstm/network",
        "lstm/retrieval",
    }
    assert all({"heldout", "validation", "unseen_tabs", "held_out_family"} <= set(v) for v in methods.values())
    # the event networks: audio ones play from the desired audio, image ones from the (64x64 here 16x16) video
    assert {"events_audio/stroke_library", "events_audio/planner_tactile"} <= set(methods)
    assert {"events_image/stroke_library", "events_image/planner_tactile"} <= set(m["closed_loop"]["video"]["methods"])
    assert m["models"]["events_image"]["image_size"] == 16 and m["models"]["events_image"]["kind"] == "event_net"
    assert "events_image/planner_tactile (decoded beats)" in m["decoding"]
    assert "events_image" in m["closed_loop"]["calibration"]["events"]
    assert len(tools.family_seeds) == 1
    for input_name in ("audio", "video"):
        section = m["closed_loop"][input_name]
        for role, names in evaluate.ROLES.items():
            row = section[role]
            candidates = [k for k in section["methods"] if k.split("/")[1] in names]
            assert row["method"] in candidates and row["chosen_by"] == "validation"
            best = max(section["methods"][k]["validation"]["onset_f1_50ms"] for k in candidates)
            assert row["validation"]["onset_f1_50ms"] == best
            assert row["heldout"] == section["methods"][row["method"]]["heldout"]
        assert section["onset_f1_50ms"] == section["learned_motion"]["heldout"]["onset_f1_50ms"]
    # the held-out recording's own command, through the conversion, strikes where it struck
    assert m["closed_loop"]["conversion_replay"]["heldout"]["beats"] > 0
    assert any(j.kind == "trajectory" for j in tools.jobs_seen)
    for j in tools.jobs_seen:
        if j.kind == "trajectory":
            assert cl.limits_ok(j.trajectory, Description.find(ARM_JOINTS)) == []
    # the oracle is the held-out recording's own hits against its score, and the planner's trial of the unseen tab
    assert m["closed_loop"]["oracle_planner"]["heldout"]["onset_f1_50ms"] == 1.0
    assert m["closed_loop"]["oracle_planner"]["unseen_tabs"]["onset_f1_50ms"] == 1.0
    assert "unseen_tabs" in m["closed_loop"]["video"]["methods"]["lstm/network"]  # its recording gave the video
    assert {c["kind"] for c in m["closed_loop"]["cases"]} == {"heldout", "validation", "unseen", "family"}
    assert m["closed_loop"]["oracle_planner"]["held_out_family"]["onset_f1_50ms"] == 1.0
    report = (out / "report.md").read_text()
    assert "## Headline" in report and "## Reconstruction" in report and "LSTM vs BiLSTM" in report
    video = m["closed_loop"]["trial_video"]
    assert video["file"] == "closed_loop_heldout_Fill_C__audio__lstm__network.mp4" and "## Videos" in report
    assert f"]({video['file']})" in report
    # the timing figure shows the errors of matched hits: there is one when any method matched a beat
    matched = any(v.get("timing_errors_ms") for v in methods.values())
    assert (out / "fig_timing_errors.png").is_file() == matched
    for fig in (
        "fig_reconstructions.png",
        "fig_joint_trajectories.png",
        "fig_lstm_vs_bilstm.png",
        "fig_reconstruction_matrix.png",
        "fig_retrieval.png",
        "fig_closed_loop_roll.png",
        "fig_tip_heights.png",
    ):
        assert (out / fig).read_bytes()[:4] == b"\x89PNG", fig
        assert f"({fig})" in report
    assert not list(out.rglob("*.partial"))
    text = evaluate.headline(result)
    assert "audio -> learned_motion" in text and "audio -> perception_planner" in text and "reconstruction" in text


def test_without_the_nodes_the_closed_loop_is_skipped_and_the_rest_written(
    checkpoints, bag_dir: Path, tmp_path: Path
) -> None:
    class NoNodes(evaluate.Tools):
        def missing(self):
            return ["drum_sim_ode/drum_sim"]

    opts = evaluate.EvalOptions(
        checkpoint=checkpoints["lstm"], data=[bag_dir], out=tmp_path / "e", cache_dir=tmp_path / "cache", progress=False
    )
    evaluate.evaluate(opts, NoNodes(progress=False))
    m = json.loads((tmp_path / "e" / "metrics.json").read_text())
    assert "drum_sim" in m["closed_loop"]["skipped"] and m["closed_loop"]["audio"]["onset_f1_50ms"] is None
    assert "not run" in (tmp_path / "e" / "report.md").read_text()


def test_cli_errors_name_the_problem(tmp_path: Path, capsys, checkpoints) -> None:
    with pytest.raises(SystemExit) as exit_:
        evaluate.main(["--help"])
    assert exit_.value.code == 0 and "--checkpoint" in capsys.readouterr().out
    assert (
        evaluate.main(
            [
                "--checkpoint",
                str(tmp_path / "none.pt"),
                "--data",
                str(tmp_path),
                "--out",
                str(tmp_path / "o"),
                "--no-progress",
            ]
        )
        == 1
    )
    assert "none.pt" in capsys.readouterr().err
    (tmp_path / "empty").mkdir()
    assert (
        evaluate.main(
            [
                "--checkpoint",
                str(checkpoints["lstm"]),
                "--data",
                str(tmp_path / "empty"),
                "--out",
                str(tmp_path / "o"),
                "--no-progress",
                "--cache-dir",
                str(tmp_path / "c"),
            ]
        )
        == 1
    )
    assert "no usable trial" in capsys.readouterr().err


def test_tab_from_beats_round_trip() -> None:
    beats = Beats.from_rows(
        [(0.5, "HH", "left", 1.0), (0.7512, "SD", "right", 0.3), (1.0, "HH", "left", 0.7), (1.0, "SD", "right", 0.7)]
    )
    text = tabs.tab_from_beats(beats, "Round trip", duration_s=2.0)
    assert "tempo: 400" in text and "grid: 30" in text and "lead_in: 0.5000" in text
    back = parse_tab(text)
    np.testing.assert_allclose(back.time_s, [0.5, 0.75, 1.0, 1.0], atol=0.0025 + 1e-9)
    assert back.drum.tolist() == ["HH", "SD", "HH", "SD"] and back.velocity.tolist() == [1.0, 0.3, 0.7, 0.7]
    rows = [line for line in text.splitlines() if "|" in line]
    assert len({len(r) for r in rows}) == 1  # every row has the same number of cells


def test_prune_keeps_the_louder_of_close_beats_per_stick() -> None:
    beats = Beats.from_rows(
        [(1.0, "HH", "left", 0.3), (1.05, "T1", "left", 1.0), (1.05, "SD", "right", 0.7), (1.5, "HH", "left", 0.7)]
    )
    kept = tabs.prune_beats(beats, 0.1)
    assert kept.time_s.tolist() == [1.05, 1.05, 1.5] and kept.drum.tolist() == ["T1", "SD", "HH"]


def _sd_limits():
    """stroke_limits.yaml's SD figures and the margin random_tab keeps above them (s)."""
    limits = stroke_limits()
    sd = limits.single_stroke["SD"]
    return limits, sd["ghost"], sd["normal"], sd["accent"], limits.drum_change[("SD", "T2")], limits.first_beat["SD"]


def test_stroke_limits_keep_the_likelier_beats_and_soften_too_fast_repeats() -> None:
    limits, ghost, normal, accent, change, first = _sd_limits()
    margin = generator().MARGIN  # what Limits keeps above every published interval
    t1 = first + 0.5
    t2 = t1 + (ghost + normal) / 2 + margin  # too close for a normal stroke, enough for a ghost
    assert ghost + margin <= t2 - t1 < normal + margin
    t3 = t2 + change / 2  # a drum change far too fast
    t4 = t2 + accent + margin + 0.05  # an accent after the ghost, with room
    beats = Beats.from_rows(
        [
            (first - 0.1, "SD", "right", 0.7, 0.95),  # sooner than the stick can leave the ready pose
            (t1, "SD", "right", 0.3, 0.9),  # kept
            (t2, "SD", "right", 0.7, 0.8),  # played as a ghost
            (t3, "T2", "right", 0.7, 0.7),  # too fast a drum change: goes
            (t3, "HH", "left", 1.0, 0.1),  # the other stick: kept, however unsure
            (t4, "SD", "right", 1.0, 0.85),
        ]
    )  # kept
    kept = tabs.within_stroke_limits(beats, limits)
    assert kept.time_s.tolist() == [t1, t2, t3, t4]
    assert kept.drum.tolist() == ["SD", "SD", "HH", "SD"] and kept.velocity.tolist() == [0.3, 0.3, 1.0, 1.0]
    assert kept.confidence.tolist() == [0.9, 0.8, 0.1, 0.85]
    # a kept normal stroke is not softened for a less likely neighbour: that one goes
    pair = Beats.from_rows([(1.0, "SD", "right", 0.7, 0.9), (1.0 + t2 - t1, "SD", "right", 0.3, 0.8)])
    assert tabs.within_stroke_limits(pair, limits).time_s.tolist() == [1.0]


def test_repeats_too_fast_for_their_loudness_are_softened_not_dropped() -> None:
    # SD repeats too close for a normal stroke but not for a ghost both become ghosts; closer still, they stay
    limits, ghost, normal, accent, change, first = _sd_limits()
    both_ghosts = (ghost + normal) / 2 + generator().MARGIN
    too_close = ghost / 2
    t = [1.0, 1.0 + both_ghosts, 2.0, 2.0 + too_close, 2.0 + too_close + change + 0.1]
    beats = Beats.from_rows(
        [
            (t[0], "SD", "right", 0.7),
            (t[1], "SD", "right", 1.0),
            (t[2], "SD", "right", 1.0),
            (t[3], "SD", "right", 0.7),
            (t[4], "T2", "right", 1.0),
            (t[1], "HH", "left", 1.0),
        ]
    )
    soft = tabs.softened_to_stroke_limits(beats, limits)
    assert soft.time_s.tolist() == beats.time_s.tolist()
    assert soft.velocity.tolist() == [0.3, 0.3, 1.0, 1.0, 0.7, 1.0]  # by time; HH is the other stick


def test_the_beat_the_planner_refuses_or_its_less_likely_predecessor_goes() -> None:
    beats = Beats.from_rows(
        [
            (1.0, "SD", "right", 0.7, 0.9),
            (1.0, "HH", "left", 0.7, 0.2),
            (1.8, "T2", "right", 0.7, 0.4),
            (2.6, "SD", "right", 0.7, 0.8),
        ]
    )
    refused = "x.tab:8:609: beat 4, SD at 2.599 s, right stick: the tip would touch T2 at 2.2 s on the way"
    left = tabs.without_refused_beat(beats, refused)
    assert left.time_s.tolist() == [1.0, 1.0, 2.6] and left.drum.tolist() == ["SD", "HH", "SD"]  # T2 was less sure
    left = tabs.without_refused_beat(left, "x.tab:8:1: beat 1, HH at 1.000 s, left stick: needs 15 rad/s^2")
    assert left.drum.tolist() == ["SD", "SD"]
    assert len(tabs.without_refused_beat(left, "x.tab: cannot read the file")) == 0


def test_decoders_on_clean_signals() -> None:
    t = np.arange(100) * 0.02
    tactile = np.zeros((100, 12), np.float32)
    tactile[25, 0], tactile[24, 0], tactile[26, 0] = 1.0, 0.5, 0.5  # SD at t[25] = 0.5 s, symmetric
    tactile[60, 1] = 0.9  # HH at 1.2 s
    tactile[25, 6], tactile[60, 7] = 0.28, 0.12  # speeds m/s: a normal stroke, a ghost
    drums = ("SD", "HH", "CC", "RC", "T1", "T2")
    stick = {"SD": "right", "HH": "left", "CC": "left", "RC": "right", "T1": "left", "T2": "right"}
    b = decoders.beats_from_tactile(tactile, t, drums, stick, decoders.DecoderParams(0.4, offset_s=0.001))
    np.testing.assert_allclose(b.time_s, [0.501, 1.201])
    assert b.drum.tolist() == ["SD", "HH"] and b.stick.tolist() == ["right", "left"]
    np.testing.assert_allclose(b.velocity, [0.7, 0.3], atol=1e-6)
    assert len(decoders.beats_from_tactile(tactile, t, drums, stick, decoders.DecoderParams(0.95))) == 1


def test_kinematic_decoder_finds_strikes_of_a_real_stroke() -> None:
    desc = Description.find(ARM_JOINTS)
    t = np.arange(150) * 0.02
    sd = desc.kit.codes.index("SD")
    right = [i for i, name in enumerate(ARM_JOINTS) if name.startswith("right_")]

    def over_snare(q: np.ndarray) -> np.ndarray:
        """The right tip in the snare's frame (the snare is the right stick's)."""
        return desc.kit.in_drum_frames(desc.robot.stick_tips(q[None], ARM_JOINTS))[0, sd]

    def jacobian(q: np.ndarray) -> np.ndarray:
        columns = []
        for i in right:
            step = np.zeros_like(q)
            step[i] = 1e-6
            columns.append((over_snare(q + step) - over_snare(q - step)) / 2e-6)
        return np.stack(columns, axis=1)

    # The right arm from the ready pose to 8 cm over the snare's centre (Gauss-Newton), then a stroke straight
    # down twice (slowly enough), by the amount that takes the tip 5 mm into the snare (found by bisection).
    q = np.array(desc.limits.ready, dtype=float)
    for _ in range(50):
        q[right] += np.linalg.lstsq(jacobian(q), np.array([0.0, 0.0, 0.08]) - over_snare(q), rcond=None)[0]
    assert np.allclose(over_snare(q), [0.0, 0.0, 0.08], atol=1e-6)
    down = np.zeros_like(q)
    down[right] = np.linalg.lstsq(jacobian(q), np.array([0.0, 0.0, -1.0]), rcond=None)[0]
    dips = np.exp(-0.5 * ((t - 1.0) / 0.12) ** 2) + np.exp(-0.5 * ((t - 2.0) / 0.12) ** 2)

    def stroke(amount: float) -> np.ndarray:
        return np.tile(q, (t.size, 1)) + amount * dips[:, None] * down[None]

    def lowest(amount: float) -> float:
        return float(desc.kit.tip_heights(desc.robot.stick_tips(stroke(amount), ARM_JOINTS))[:, sd].min())

    lo, hi = 0.0, 0.5
    for _ in range(40):
        lo, hi = ((lo + hi) / 2, hi) if lowest((lo + hi) / 2) > -0.005 else (lo, (lo + hi) / 2)
    qq = stroke(hi)
    assert abs(lowest(hi) + 0.005) < 1e-3
    beats = decoders.beats_from_kinematics(qq, t, ARM_JOINTS, desc, decoders.DecoderParams(0.03))
    hits = [(round(float(x), 2), d) for x, d, s in zip(beats.time_s, beats.drum, beats.stick) if s == "right"]
    assert [x for x, _ in hits] == pytest.approx([1.0, 2.0], abs=0.011), beats
    assert [d for _, d in hits] == ["SD", "SD"]
    assert len(beats) == len(hits)  # the left arm did not move


def test_sliding_means_and_retrieval_by_hand() -> None:
    x = np.array([[0.0], [2.0], [4.0], [6.0]])
    np.testing.assert_allclose(sliding_means(x, 2), [[1.0], [3.0], [5.0]])
    rng = np.random.default_rng(0)
    latent = rng.standard_normal((40, 6))  # a training trial's LSTM output, frame by frame
    joints = rng.standard_normal((40, 14))
    w = 8
    bank = RetrievalBank(unit_rows(sliding_means(latent, w)), np.zeros(33, int), np.arange(33), [joints], w)
    # the query is that very trial: every window finds itself, and the overlap-add gives back its joints
    np.testing.assert_allclose(retrieval_joints(bank, latent), joints, atol=1e-12)
    # a query that is the trial's second half finds the matching windows
    np.testing.assert_allclose(retrieval_joints(bank, latent[16:]), joints[16:], atol=1e-12)
    with pytest.raises(tabs.ClosedLoopError, match="fewer than a retrieval window"):
        retrieval_joints(bank, latent[:5])


def test_tactile_decoder_keeps_one_drum_per_stick_at_a_time() -> None:
    t = np.arange(50) * 0.02
    tactile = np.zeros((50, 12), np.float32)
    tactile[20, 1], tactile[21, 2] = 0.9, 0.6  # HH and CC (both left) 20 ms apart: a confusion, HH wins
    tactile[21, 0] = 0.7  # SD (right) at the same time: kept
    drums = ("SD", "HH", "CC", "RC", "T1", "T2")
    stick = {"SD": "right", "HH": "left", "CC": "left", "RC": "right", "T1": "left", "T2": "right"}
    b = decoders.beats_from_tactile(tactile, t, drums, stick, decoders.DecoderParams(0.3))
    assert sorted(b.drum.tolist()) == ["HH", "SD"]
