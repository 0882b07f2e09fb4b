"""Evaluates a trained network on the held-out trials of a dataset, closes the loop through the simulator, and
writes metrics.json, report.md and its figures.

    scripts/evaluate.sh --checkpoint results/train/run1/checkpoint_best.pt --data results/dataset --out results/eval
        [--bilstm-checkpoint F] [--tabs 'tabs/*.tab'] [-j 2] [--methods network,retrieval,...] [--no-closed-loop]
        [--video]

1. Reconstruction: the MSE of every output modality from every non-empty subset of input modalities on the
   held-out tabs' trials, over the training mean and over nearest-neighbour retrieval by the same inputs.
2. Cross-modal retrieval: held-out segments queried by one modality among all, seen through another (R@1, R@5).
3. The closed loop (needs the nodes): for each held-out tab and each tab of --tabs, its desired audio
   (synth_score --noise 0) and its video (the held-out recording, or a planner recording of a --tabs tab) ->
   motion by each method (evaluation.closed_loop.METHODS) -> the simulator -> hits, scored against the tab's beats
   (drum_tab beats): onset F1 at 50 and 20 ms, right-drum accuracy, timing error. The planner playing the tab
   itself is the reference ("oracle"). With --video one closed-loop trial (the first network motion from audio)
   keeps its bag and is filmed: OUT/closed_loop_<trial>.mp4 (bag_to_video --side-by-side its desired audio).
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import functools
import glob
import json
import logging
import os
import sys
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch

from .data.trials import COMMAND_PERIOD_S, Trial, load_trial, load_trials
from .evaluation import closed_loop as cl
from .evaluation import decoders, metrics, retrieval, sim_pool, tabs
from .evaluation.closed_loop import Query
from .evaluation.decoders import DecoderParams
from .evaluation.sim_pool import SimJob, SimResult
from .evaluation.tabs import Beats, ClosedLoopError
from .io.bagreader import ARM_JOINTS, NS, BagError
from .io.checkpoint import CheckpointError
from .motion.kinematics import Description, DescriptionError
from .motion.stroke_library import StrokeLibrary, StrokeLibraryError
from .motion.trajectory import TrajectoryOptions
from .nets import inference
from .nets.event_net import EventModel, EventNetError, load_event_model

log = logging.getLogger("drum_learning.evaluate")

CALIBRATION_TRIALS = 16
TACTILE_THRESHOLDS = (0.15, 0.25, 0.35, 0.45, 0.55, 0.65)
HEIGHT_THRESHOLDS_M = (0.0, 0.01, 0.02, 0.03, 0.05, 0.08, 0.12)
INPUT_MODALITIES = {"audio": "audio", "video": "image"}
FAMILY_SCHEME = "long"  # data.random_tabs.SCHEMES: the held-out family, a kind the default datasets never draw
KINDS = {"heldout": "heldout", "unseen": "unseen_tabs", "validation": "validation", "family": "held_out_family"}


class EvaluationError(Exception):
    pass


@dataclass
class EvalOptions:
    checkpoint: Path
    data: Sequence[Path]
    out: Path
    bilstm_checkpoint: Path | None = None
    tabs: Sequence[Path] = ()
    cache_dir: Path = Path("results/cache/trials")
    methods: Sequence[str] = cl.METHODS
    closed_loop: bool = True
    max_heldout_tabs: int = 0  # 0: every held-out tab
    jobs: int = 1  # simulator workers
    segment_frames: int = 0  # 0: the training window
    seed: int = 0
    threads: int = 0
    progress: bool = True
    smoothing_s: float = 0.02
    video: bool = False  # one closed-loop trial as OUT/closed_loop_<trial>.mp4 (bag_to_video)
    validation_tabs: int = 12  # validation trials played in the closed loop to choose each role's method
    events: Sequence[Path] = ()  # event network checkpoints (nets.event_net), each read by its own modality
    family_tabs: int = 4  # tabs of the held-out family (FAMILY_SCHEME) drawn and played
    decoding_trials: int = 0  # held-out trials of the offline decoding section (0: all)


# ---------------------------------------------------------------- the simulator and tools, replaceable in tests


class Tools:
    """What the closed loop runs outside Python: drum_tab, synth_score and the simulator workers."""

    def __init__(self, jobs: int = 1, seed: int = 0, progress: bool = True):
        self.jobs, self.seed, self.progress = jobs, seed, progress

    def missing(self) -> list[str]:
        return tabs.missing_nodes()

    def tab_beats(self, tab: Path) -> Beats:
        return tabs.tab_beats(tab)

    def synth_score(self, tab: Path, wav: Path) -> tuple[np.ndarray, int]:
        return tabs.synth_score(tab, wav)

    def playable_tab(self, beats: Beats, title: str, duration_s: float, path: Path) -> tuple[str | None, str]:
        return tabs.playable_tab(beats, title, duration_s, path)

    def run(self, jobs: Sequence[SimJob], out_dir: Path) -> dict[str, SimResult]:
        return sim_pool.run_jobs(jobs, out_dir, self.jobs, self.seed, progress=self.progress)

    def family_tab(self, seed: int) -> str:
        """A tab of the held-out family (random_tab's FAMILY_SCHEME), deterministic from the seed."""
        from .data.random_tabs import random_tab

        return random_tab(FAMILY_SCHEME, seed)

    def bag_to_video(self, bag: Path, mp4: Path, desired_wav: Path) -> str:
        """The trial's video, the desired audio on the left channel and the played one on the right."""
        return tabs.run_tool(
            "drum_audio", "bag_to_video", [str(bag), str(mp4), "--side-by-side", str(desired_wav)], timeout_s=300
        )


# ---------------------------------------------------------------- small helpers


def write_atomic(path: Path, content: str | bytes) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_name(path.name + ".partial")
    partial.write_bytes(content.encode() if isinstance(content, str) else content)
    os.replace(partial, path)


def safe_name(title: str) -> str:
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in title).strip("_")[:60] or "tab"


def manifest_sources(data_dirs: Sequence[Path]) -> dict[str, str]:
    """bag file name -> the manifest's source (a tab file for tab trials)."""
    out: dict[str, str] = {}
    for d in data_dirs:
        m = Path(d) / "manifest.csv"
        if m.is_file():
            with open(m) as f:
                for row in csv.DictReader(f):
                    out[Path(row.get("bag", "")).name] = row.get("source", "")
    return out


def jsonable(x: Any) -> Any:
    if dataclasses.is_dataclass(x):
        return jsonable(dataclasses.asdict(x))
    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    if isinstance(x, (np.floating, float)):
        return None if not np.isfinite(x) else float(x)
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.ndarray):
        return jsonable(x.tolist())
    if isinstance(x, Path):
        return str(x)
    return x


# ---------------------------------------------------------------- the data


@dataclass
class Held:
    """A model and the trials it is evaluated on."""

    label: str  # lstm | bilstm
    loaded: inference.LoadedModel
    train: list[Trial]
    test: list[Trial]
    val: list[Trial] = field(default_factory=list)


def load_models_and_trials(opts: EvalOptions) -> tuple[list[Held], list[Trial]]:
    models = [("lstm" if not _is_bidirectional(opts.checkpoint) else "bilstm", opts.checkpoint)]
    if opts.bilstm_checkpoint is not None:
        models.append(("bilstm" if _is_bidirectional(opts.bilstm_checkpoint) else "lstm (2)", opts.bilstm_checkpoint))
    held: list[Held] = []
    all_trials: list[Trial] = []
    for label, path in models:
        loaded = inference.load_model(path)
        loaded_trials = load_trials(opts.data, opts.cache_dir, loaded.config.features, progress=opts.progress)
        if not loaded_trials.trials:
            raise EvaluationError(
                f"no usable trial in {[str(d) for d in opts.data]} ({len(loaded_trials.skipped)} bag(s) skipped)"
            )
        train = loaded.split.select(loaded_trials.trials, "train")
        test = loaded.split.select(loaded_trials.trials, "test")
        if not test:
            raise EvaluationError(
                f"{path}: none of its held-out tabs {loaded.split.test} has a trial in {[str(d) for d in opts.data]}"
            )
        if not train:
            raise EvaluationError(f"{path}: none of its training tabs has a trial in {[str(d) for d in opts.data]}")
        held.append(Held(label, loaded, train, test, loaded.split.select(loaded_trials.trials, "val")))
        if not all_trials:
            all_trials = loaded_trials.trials
    return held, all_trials


@dataclass
class HeldEvents:
    """An event network and the trials (read with its own features) it is evaluated on."""

    label: str  # events_image | events_audio
    model: EventModel
    train: list[Trial]
    test: list[Trial]
    val: list[Trial] = field(default_factory=list)

    @property
    def input(self) -> str:
        return "video" if self.model.modality == "image" else "audio"


def load_event_models(opts: EvalOptions, primary: Held) -> list[HeldEvents]:
    """The --events networks; each must hold out every tab the first network holds out (its held-out trials are
    the closed loop's)."""
    out: list[HeldEvents] = []
    for path in opts.events:
        try:
            model = load_event_model(path)
        except EventNetError as err:
            raise EvaluationError(str(err)) from None
        leaked = sorted(set(primary.loaded.split.test) & set(model.split.train))
        if leaked:
            raise EvaluationError(
                f"{path}: trained on {len(leaked)} tab(s) that {opts.checkpoint} holds out "
                f"(e.g. {leaked[0]!r}); train it with --split-of {opts.checkpoint}"
            )
        trials = load_trials(opts.data, opts.cache_dir, model.features, progress=opts.progress).trials
        label = f"events_{model.modality}"
        out.append(
            HeldEvents(
                label,
                model,
                model.split.select(trials, "train"),
                primary.loaded.split.select(trials, "test"),
                model.split.select(trials, "val"),
            )
        )
    return out


def _is_bidirectional(path: Path) -> bool:
    from .io.checkpoint import load_checkpoint

    _, tree = load_checkpoint(path)
    return bool(tree["config"]["model"].get("bidirectional", False))


# ---------------------------------------------------------------- offline metrics


def reconstruction_setting(
    h: Held, segment_frames: int, baselines: dict[Any, metrics.NearestBaseline] | None
) -> tuple[list[dict[str, np.ndarray]], list[dict[str, np.ndarray]], int, metrics.NearestBaseline]:
    """(training and held-out signals normalised by the network's normaliser, the segment length, the
    nearest-neighbour baseline), the baseline kept in `baselines` for the next network with the same trials,
    normaliser, modalities and segments."""
    tactile = "tactile" in h.loaded.modalities
    train_sig = metrics.targets(h.train, h.loaded.normalizer, tactile)
    test_sig = metrics.targets(h.test, h.loaded.normalizer, tactile)
    length = segment_frames or h.loaded.config.window
    length = min(length, min(t.n_frames for t in h.test), min(t.n_frames for t in h.train))
    baselines = {} if baselines is None else baselines
    key = (
        repr(h.loaded.normalizer),
        tuple(h.loaded.modalities),
        length,
        tuple(t.title for t in h.train),
        tuple(t.title for t in h.test),
    )
    if key not in baselines:
        baselines[key] = metrics.NearestBaseline.build(train_sig, test_sig, h.loaded.modalities, length)
    return train_sig, test_sig, length, baselines[key]


def offline_metrics(
    h: Held, segment_frames: int, progress: bool, baselines: dict[Any, metrics.NearestBaseline] | None = None
) -> dict[str, Any]:
    """Reconstruction and retrieval on the held-out trials; `baselines` keeps the nearest-neighbour baseline for
    the next network with the same trials, normaliser, modalities and segments."""
    train_sig, test_sig, length, baseline = reconstruction_setting(h, segment_frames, baselines)
    table = metrics.reconstruction_table(h.loaded, train_sig, test_sig, length, progress, baseline)
    cross = metrics.cross_modal(table)
    return {
        "segment_frames": length,
        "reconstruction": table,
        "cross_modal_worse_than_mean": [f"{s} -> {m}" for s, m in cross if table[s][m].vs_mean >= 1.0],
        "nearest_neighbour_wins": [f"{s} -> {m}" for s, m in cross if table[s][m].vs_nn > 1.0],
        "retrieval": metrics.retrieval_table(h.loaded, test_sig, length),
    }


# ---------------------------------------------------------------- the closed loop


@dataclass
class Case:
    """One tab of the closed loop."""

    name: str  # unique, file-safe
    title: str
    kind: str  # heldout | unseen
    tab: Path
    duration_s: float
    reference: Beats = field(default_factory=Beats.empty)
    audio: tuple[np.ndarray, int] | None = None
    video_trial: Trial | None = None
    oracle: metrics.OnsetScore | None = None


@dataclass
class Calibration:
    lag_s: dict[str, float] = field(default_factory=dict)  # "model/modality" -> s
    tactile: dict[str, DecoderParams] = field(default_factory=dict)
    kinematics: dict[str, DecoderParams] = field(default_factory=dict)
    fit_f1: dict[str, float] = field(default_factory=dict)  # decoder F1 on the calibration trials


def calibrate(h: Held, desc: Description, modalities: Sequence[str], methods: Sequence[str]) -> Calibration:
    """Lags and decoder parameters from training trials (no simulator)."""
    cal = Calibration()
    trials = h.train[:CALIBRATION_TRIALS]
    stick_of = {d.code: d.stick for d in desc.kit.drums}
    drums = h.loaded.config.features.drums
    for m in modalities:
        key = f"{h.label}/{m}"
        cal.lag_s[key] = cl.network_lag(h.loaded, trials, m)
        recs = [(inference.encode_trial(h.loaded, t, (m,)), t) for t in trials]
        refs = [Beats.from_trial(t) for t in trials]
        times = [(t.frame_stamp_ns - t.trial_start_ns) / NS for t in trials]
        if {"planner_tactile", "stroke_library"} & set(methods) and "tactile" in h.loaded.modalities:
            cases = [((r.tactile, tt), ref) for (r, _), tt, ref in zip(recs, times, refs)]
            cal.tactile[key], cal.fit_f1[f"{key}/tactile"] = decoders.calibrate(
                lambda x, p: decoders.beats_from_tactile(x[0], x[1], drums, stick_of, p), cases, TACTILE_THRESHOLDS
            )
        if "planner_kinematics" in methods:
            names = h.loaded.config.features.joints
            cases = [
                (decoders.strike_profile(r.joints, tt, names, desc), ref) for (r, _), tt, ref in zip(recs, times, refs)
            ]
            cal.kinematics[key], cal.fit_f1[f"{key}/kinematics"] = decoders.calibrate(
                decoders.strikes, cases, HEIGHT_THRESHOLDS_M
            )
    return cal


def build_cases(held: Held, opts: EvalOptions, tools: Tools, work: Path, sources: dict[str, str]) -> list[Case]:
    """The closed loop's tabs: held-out trials (kind heldout), validation trials (kind validation: they choose
    the method of each role), the --tabs files (kind unseen), and tabs of the held-out family (kind family)."""
    cases = recorded_cases(held.test, "heldout", opts.max_heldout_tabs, work, sources)
    cases += recorded_cases(held.val, "validation", opts.validation_tabs, work, sources)
    for tab in opts.tabs:
        cases.append(Case(f"unseen_{safe_name(Path(tab).stem)}", Path(tab).stem, "unseen", Path(tab), 0.0))
    drawn = [t.bag for t in held.train if f"_{FAMILY_SCHEME}_" in Path(t.bag).name]
    if opts.family_tabs and drawn:
        raise EvaluationError(
            f"the training trials hold {len(drawn)} of the held-out family {FAMILY_SCHEME!r} "
            f"(e.g. {drawn[0]}): it is not held out; --family-tabs 0, or a dataset without it"
        )
    for k in range(opts.family_tabs):
        name = f"family_{k:02d}"
        tab = work / "tabs" / f"{name}.tab"
        write_atomic(tab, tools.family_tab(1_000_003 * (opts.seed + 1) + k))
        cases.append(Case(name, f"{FAMILY_SCHEME} family {k}", "family", tab, 0.0))
    for c in cases:
        c.reference = tools.tab_beats(c.tab)
        c.audio = tools.synth_score(c.tab, work / "audio" / f"{c.name}.wav")
        if not c.duration_s:
            samples, rate = c.audio
            c.duration_s = max(
                float(c.reference.time_s.max()) + 0.5 if len(c.reference) else 0.0, len(samples) / rate - 1.0
            )
    return cases


def recorded_cases(
    trials: Sequence[Trial], kind: str, max_tabs: int, work: Path, sources: dict[str, str]
) -> list[Case]:
    cases: list[Case] = []
    seen = set()
    for trial in trials:
        if trial.title in seen:
            continue
        seen.add(trial.title)
        if max_tabs and len(seen) > max_tabs:
            break
        name = f"{kind}_{safe_name(trial.title)}"
        duration = (trial.trial_end_ns - trial.trial_start_ns) / NS
        source = sources.get(Path(trial.bag).name, "")
        if source and Path(source).is_file():
            tab = Path(source)
        else:  # a generated tab: written back from the trial's score
            tab = work / "tabs" / f"{name}.tab"
            write_atomic(tab, tabs.tab_from_beats(Beats.from_trial(trial), trial.title, duration))
        oracle = decoders.score_beats(Beats.from_trial(trial), Beats.hits_of_trial(trial))
        cases.append(Case(name, trial.title, kind, tab, duration, video_trial=trial, oracle=oracle))
    return cases


UNRECORDED = ("unseen", "family")  # the kinds of case with no recording of their own


def record_unseen_videos(cases: list[Case], held: Held, opts: EvalOptions, tools: Tools, work: Path) -> None:
    """The planner plays each --tabs and family tab once: its video for the video->motion loop, and the oracle
    score."""
    jobs = [
        SimJob(f"{c.name}__planner", "tab", tab_text=c.tab.read_text(), keep_bag=True)
        for c in cases
        if c.kind in UNRECORDED
    ]
    if not jobs:
        return
    results = tools.run(jobs, work / "sim")
    for c in cases:
        r = results.get(f"{c.name}__planner")
        if r is None or c.kind not in UNRECORDED:
            continue
        if not r.ok:
            log.warning("%s: the planner's own trial failed (%s); no video for it", c.title, r.message)
            continue
        c.oracle = decoders.score_beats(c.reference, r.hits)
        try:
            c.video_trial = load_trial(r.bag, opts.cache_dir, held.loaded.config.features)
        except BagError as err:
            log.warning("%s: its planner recording is unusable as video (%s)", c.title, err)


@dataclass
class Planned:
    """One closed-loop trial to run: which case, input, model and method, and what was sent."""

    job: SimJob
    case: str
    input: str  # audio | video
    model: str
    method: str
    generated_joints: np.ndarray | None = None  # what the method generated, per frame
    frame_time_s: np.ndarray | None = None
    decoded: Beats | None = None
    note: str = ""


def plan_motions(
    cases: Sequence[Case],
    models: Sequence[Held],
    opts: EvalOptions,
    desc: Description,
    cals: dict[str, Calibration],
    banks: dict[str, retrieval.RetrievalBank],
    tools: Tools,
    work: Path,
    noise_rms: float = 0.0,
    libraries: dict[str, StrokeLibrary] | None = None,
    events: Sequence[HeldEvents] = (),
    event_decoders: dict[str, DecoderParams] | None = None,
) -> tuple[list[Planned], list[dict[str, str]]]:
    stick_of = {d.code: d.stick for d in desc.kit.drums}
    library = (libraries or {}).get(models[0].label)  # fitted on the first network's training trials
    tasks: list[tuple[str, dict[str, Any], Callable[[], Any]]] = []  # (trial name, its row, what plans it)
    for c in cases:
        for ev in events:
            got = event_inputs(c, ev, opts, noise_rms)
            if got is None:
                continue
            tactile, time_s = got
            for method in (m for m in opts.methods if m in TACTILE_METHODS):
                name = f"{c.name}__{ev.input}__{ev.label}__{method}"
                tasks.append(
                    (
                        name,
                        dict(case=c.name, input=ev.input, model=ev.label, method=method, frame_time_s=time_s),
                        functools.partial(
                            _from_tactile,
                            method,
                            name,
                            c,
                            tactile,
                            time_s,
                            ev.model.drums,
                            event_decoders[ev.label],
                            library,
                            desc,
                            stick_of,
                            tools,
                            work,
                            ev.label,
                        ),
                    )
                )
        for input_name, modality in INPUT_MODALITIES.items():
            for h in models:
                if input_name == "video" and h is not models[0]:
                    continue  # video through the first model only (keeps the simulator budget)
                if modality == "image" and c.video_trial is None:
                    continue
                q = (
                    cl.query_from_audio(
                        c.name, c.audio[0], c.audio[1], h.loaded.config.features, c.duration_s, noise_rms, opts.seed
                    )
                    if modality == "audio"
                    else cl.query_from_trial(c.name, c.video_trial, "image")
                )
                rec = cl.generate(h.loaded, q)
                key = f"{h.label}/{modality}"
                for method in methods_of(h, models, input_name, opts.methods, events):
                    name = f"{c.name}__{input_name}__{h.label}__{method}"
                    tasks.append(
                        (
                            name,
                            dict(case=c.name, input=input_name, model=h.label, method=method, frame_time_s=q.time_s),
                            functools.partial(
                                _plan_one,
                                method,
                                name,
                                c,
                                q,
                                rec,
                                h,
                                key,
                                cals[h.label],
                                banks,
                                desc,
                                stick_of,
                                opts,
                                tools,
                                work,
                                (libraries or {}).get(h.label),
                            ),
                        )
                    )

    def plan(task: tuple[str, dict[str, Any], Callable[[], Any]]) -> Any:
        try:
            return task[2]()
        except (ClosedLoopError, ValueError, StrokeLibraryError) as err:
            return err

    # A planner method waits on drum_tab check (a process): the tasks run on a thread per simulator worker.
    with ThreadPoolExecutor(max_workers=max(1, opts.jobs)) as pool:
        outcomes = list(pool.map(plan, tasks))
    planned: list[Planned] = []
    failed: list[dict[str, str]] = []
    for (name, base, _), outcome in zip(tasks, outcomes):
        if isinstance(outcome, Exception):
            failed.append(
                dict(name=name, **{k: v for k, v in base.items() if k != "frame_time_s"}, reason=str(outcome))
            )
        elif outcome is not None:
            job, joints, decoded, note = outcome
            planned.append(Planned(job, generated_joints=joints, decoded=decoded, note=note, **base))
    return planned, failed


def methods_of(
    h: Held, models: Sequence[Held], input_name: str, methods: Sequence[str], events: Sequence[HeldEvents]
) -> list[str]:
    """The closed-loop methods an autoencoder runs for an input (each trial costs a simulator run): the learned
    methods for every network, the perception + planner ones for the last (the BiLSTM of the demo); from video, when
    an image event network is there to perceive it, only the autoencoder's own motion (network, retrieval)."""
    if input_name == "video" and any(ev.input == "video" for ev in events):
        return [m for m in methods if m in ("network", "retrieval")]
    if h is not models[-1]:
        return [m for m in methods if m in cl.LEARNED_METHODS]
    return list(methods)


def _plan_one(
    method: str,
    name: str,
    c: Case,
    q: Query,
    rec: inference.Reconstruction,
    h: Held,
    key: str,
    cal: Calibration,
    banks: dict[str, retrieval.RetrievalBank],
    desc: Description,
    stick_of: dict[str, str],
    opts: EvalOptions,
    tools: Tools,
    work: Path,
    library: StrokeLibrary | None = None,
):
    names = h.loaded.config.features.joints
    if method in TACTILE_METHODS:
        if rec.tactile is None or key not in cal.tactile:
            return None
        return _from_tactile(
            method,
            name,
            c,
            rec.tactile,
            q.time_s,
            h.loaded.config.features.drums,
            cal.tactile[key],
            library,
            desc,
            stick_of,
            tools,
            work,
            key,
            rec.joints,
        )
    if method == "network":
        options = TrajectoryOptions(shift_s=cal.lag_s.get(key, 0.0), smoothing_s=opts.smoothing_s)
        traj = cl.motion_to_trajectory(rec.joints, q.time_s, names, desc, options, c.duration_s)
        return SimJob(name, "trajectory", trajectory=traj), rec.joints, None, f"shift {options.shift_s * 1e3:.0f} ms"
    if method == "retrieval":
        bank = banks.get(key)
        if bank is None:
            return None
        joints = retrieval.retrieval_joints(bank, rec.latent)
        traj = cl.motion_to_trajectory(
            joints, q.time_s, names, desc, TrajectoryOptions(smoothing_s=opts.smoothing_s), c.duration_s
        )
        return SimJob(name, "trajectory", trajectory=traj), joints, None, ""
    if method == "planner_kinematics":
        decoded = decoders.beats_from_kinematics(rec.joints, q.time_s, names, desc, cal.kinematics[key])
        return _planner_job(name, c, decoded, method, key, tools, work, rec.joints)
    raise ValueError(f"unknown method {method!r} (known: {', '.join(cl.METHODS)})")


TACTILE_METHODS = ("stroke_library", "planner_tactile")  # the methods that play decoded tactile output


def _from_tactile(
    method: str,
    name: str,
    c: Case,
    tactile: np.ndarray,
    time_s: np.ndarray,
    drums: Sequence[str],
    params: DecoderParams,
    library: StrokeLibrary | None,
    desc: Description,
    stick_of: dict[str, str],
    tools: Tools,
    work: Path,
    source: str,
    joints: np.ndarray | None = None,
):
    """A tactile output (N, 2D) decoded to beats and played by the stroke library or by the planner."""
    if method == "stroke_library":
        if library is None:
            return None
        decoded, traj = cl.library_motion(tactile, time_s, drums, library, params, desc.limits, c.duration_s)
        return SimJob(name, "trajectory", trajectory=traj), None, decoded, f"{len(decoded)} decoded beat(s)"
    decoded = decoders.beats_from_tactile(tactile, time_s, drums, stick_of, params)
    return _planner_job(name, c, decoded, method, source, tools, work, joints)


def _planner_job(
    name: str, c: Case, decoded: Beats, method: str, source: str, tools: Tools, work: Path, joints: np.ndarray | None
):
    text, note = tools.playable_tab(
        decoded, f"{c.title} ({method} of {source})", c.duration_s, work / "tabs" / f"{name}.tab"
    )
    if text is None:
        raise ClosedLoopError(note)
    return SimJob(name, "tab", tab_text=text), joints, decoded, note


def event_inputs(c: Case, ev: HeldEvents, opts: EvalOptions, noise_rms: float) -> tuple[np.ndarray, np.ndarray] | None:
    """(tactile (N, 2D), frame times) of an event network for a case: its desired audio, or its video read at
    the network's own image size; None when the case has no video."""
    if ev.model.modality == "audio":
        return cl.tactile_for_audio(ev.model, c.audio[0], c.audio[1], c.duration_s, noise_rms, opts.seed)
    if c.video_trial is None:
        return None
    trial = load_trial(c.video_trial.bag, opts.cache_dir, ev.model.features)
    return ev.model.tactile_of_trial(trial), (trial.frame_stamp_ns - trial.trial_start_ns) / NS


ROLES = {"learned_motion": cl.LEARNED_METHODS, "perception_planner": cl.PERCEPTION_PLANNER}


def role_row(methods: dict[str, Any], names: Sequence[str]) -> dict[str, Any]:
    """A role's row: of the methods ("model/method") whose method is one of `names`, the one with the highest
    onset F1@50ms on the validation trials (ties: the earlier in `names`, then by model); without validation
    trials, the first that ran in that order. Its held-out and unseen figures are reported, never chosen on."""
    candidates = [m for m in methods if m.split("/")[-1] in names]
    if not candidates:
        return {"method": None}
    order = {n: i for i, n in enumerate(names)}
    validated = [m for m in candidates if methods[m].get("validation", {}).get("beats")]
    if validated:
        chosen = max(validated, key=lambda m: (methods[m]["validation"]["onset_f1_50ms"], -order[m.split("/")[-1]]))
        how = "validation"
    else:
        chosen = min(candidates, key=lambda m: (order[m.split("/")[-1]], m))
        how = "first of the role (no validation trial)"
    return {"method": chosen, "chosen_by": how, **{k: v for k, v in methods[chosen].items() if k != "timing_errors_ms"}}


def score_closed_loop(
    cases: Sequence[Case], planned: Sequence[Planned], results: dict[str, SimResult], failed: Sequence[dict[str, str]]
) -> dict[str, Any]:
    by_case = {c.name: c for c in cases}
    per_trial: list[dict[str, Any]] = []
    groups: dict[tuple[str, str, str], list[metrics.OnsetScore]] = {}
    for p in planned:
        r = results.get(p.job.name)
        c = by_case[p.case]
        if r is not None and r.ok:
            s = decoders.score_beats(c.reference, r.hits)
        else:  # a trial that did not run scores as one that struck nothing
            s = decoders.score_beats(c.reference, Beats.empty())
        groups.setdefault((p.input, f"{p.model}/{p.method}" if p.model else p.method, c.kind), []).append(s)
        per_trial.append(
            dict(
                name=p.job.name,
                case=c.name,
                title=c.title,
                kind=c.kind,
                input=p.input,
                model=p.model,
                method=p.method,
                ok=bool(r is not None and r.ok),
                message="" if r is None else r.message,
                note=p.note,
                wall_s=0.0 if r is None else r.wall_s,
                **s.to_dict(),
            )
        )
    for f in failed:
        c = by_case[f["case"]]
        s = decoders.score_beats(c.reference, Beats.empty())
        groups.setdefault((f["input"], f"{f['model']}/{f['method']}", c.kind), []).append(s)
        per_trial.append(
            dict(
                name=f["name"],
                case=c.name,
                title=c.title,
                kind=c.kind,
                input=f["input"],
                model=f["model"],
                method=f["method"],
                ok=False,
                message=f["reason"],
                note="",
                wall_s=0.0,
                **s.to_dict(),
            )
        )
    out: dict[str, Any] = {}
    for input_name in list(INPUT_MODALITIES) + ["recorded"]:
        methods: dict[str, Any] = {}
        for (inp, method, kind), scores in sorted(groups.items()):
            if inp != input_name:
                continue
            entry = methods.setdefault(method, {})
            entry[KINDS[kind]] = metrics.pool_onsets(scores).to_dict()
            entry.setdefault("timing_errors_ms", [])
            if kind == "heldout":
                entry["timing_errors_ms"] = metrics.pool_onsets(scores).timing_errors_ms
        if input_name == "recorded":
            if "conversion_replay" in methods:
                out["conversion_replay"] = methods["conversion_replay"]
            continue
        section: dict[str, Any] = {"methods": methods}
        for role, names in ROLES.items():
            section[role] = role_row(methods, names)
        top = section["learned_motion"].get("heldout") or section["learned_motion"].get("unseen_tabs") or {}
        section.update(
            {
                k: top.get(k)
                for k in (
                    "onset_f1_50ms",
                    "onset_f1_20ms",
                    "right_drum_accuracy",
                    "mean_timing_error_ms",
                    "beats",
                    "hits",
                )
            }
        )
        out[input_name] = section
    oracle = [c.oracle for c in cases if c.oracle is not None]
    out["oracle_planner"] = (
        {
            "heldout": metrics.pool_onsets([c.oracle for c in cases if c.oracle and c.kind == "heldout"]).to_dict(),
            "unseen_tabs": metrics.pool_onsets([c.oracle for c in cases if c.oracle and c.kind == "unseen"]).to_dict(),
            "held_out_family": metrics.pool_onsets(
                [c.oracle for c in cases if c.oracle and c.kind == "family"]
            ).to_dict(),
        }
        if oracle
        else {}
    )
    out["trials"] = per_trial
    out["cases"] = [
        dict(
            name=c.name,
            title=c.title,
            kind=c.kind,
            tab=str(c.tab),
            beats=len(c.reference),
            duration_s=c.duration_s,
            video=c.video_trial is not None,
        )
        for c in cases
    ]
    return out


@dataclass
class Prepared:
    """What both the offline decoding and the closed loop use: calibrations, retrieval banks, the noise floor."""

    desc: Description
    cals: dict[str, Calibration]
    banks: dict[str, retrieval.RetrievalBank]
    proxy: DecoderParams  # the kinematic decoder as a stand-in simulator (calibrated on recorded joints)
    proxy_fit_f1: float
    noise_rms: float
    libraries: dict[str, StrokeLibrary] = field(default_factory=dict)  # model label -> from its training trials
    events: list[HeldEvents] = field(default_factory=list)
    event_decoders: dict[str, DecoderParams] = field(default_factory=dict)  # event network label -> its decoder
    event_fit_f1: dict[str, float] = field(default_factory=dict)  # on its calibration trials


def modalities_of(h: Held, held: Sequence[Held]) -> list[str]:
    return ["audio", "image"] if h is held[0] else ["audio"]


EVENT_THRESHOLDS = (0.15, 0.35, 0.55, 0.75, 0.9, 0.97)  # an event network's outputs are probabilities


def calibrate_events(ev: HeldEvents, desc: Description) -> tuple[DecoderParams, float]:
    """The event network's decoder, from its validation trials (its training ones where it has none): a network
    that fits its training trials closely is more confident on them than on anything new."""
    stick_of = {d.code: d.stick for d in desc.kit.drums}
    cases = [
        ((ev.model.tactile_of_trial(t), (t.frame_stamp_ns - t.trial_start_ns) / NS), Beats.from_trial(t))
        for t in (ev.val or ev.train)[: 2 * CALIBRATION_TRIALS]
    ]
    return decoders.calibrate(
        lambda x, p: decoders.beats_from_tactile(x[0], x[1], ev.model.drums, stick_of, p), cases, EVENT_THRESHOLDS
    )


def prepare(held: list[Held], opts: EvalOptions, events: Sequence[HeldEvents] = ()) -> Prepared:
    desc = Description.find(ARM_JOINTS)
    primary = held[0]
    cals, banks = {}, {}
    for h in held:
        cals[h.label] = calibrate(h, desc, modalities_of(h, held), opts.methods)
        if "retrieval" in opts.methods:
            for m in modalities_of(h, held):
                banks[f"{h.label}/{m}"] = retrieval.RetrievalBank.build(h.loaded, h.train, m, h.loaded.config.window)
    trials = primary.train[:CALIBRATION_TRIALS]
    names = primary.loaded.config.features.joints
    cases = [
        (
            decoders.strike_profile(t.joint_position, (t.frame_stamp_ns - t.trial_start_ns) / NS, names, desc),
            Beats.from_trial(t),
        )
        for t in trials
    ]
    proxy, proxy_f1 = decoders.calibrate(decoders.strikes, cases, PROXY_THRESHOLDS_M)
    libraries = {}
    if "stroke_library" in opts.methods:
        try:
            for h in held:
                libraries[h.label] = StrokeLibrary.fit(h.train, COMMAND_PERIOD_S)
            libraries[primary.label].save(opts.out / "stroke_library.npz")
        except StrokeLibraryError as err:
            log.warning("no stroke library: %s", err)
            libraries = {}
    prep = Prepared(desc, cals, banks, proxy, proxy_f1, cl.noise_floor_rms(trials), libraries, list(events))
    for ev in events:
        prep.event_decoders[ev.label], prep.event_fit_f1[ev.label] = calibrate_events(ev, desc)
    return prep


PROXY_THRESHOLDS_M = (0.0, 0.005, 0.01, 0.02, 0.03)


def offline_decoding(held: list[Held], prep: Prepared, opts: EvalOptions) -> dict[str, Any]:
    """Without the simulator, on the held-out recordings: the beats each decoder reads off the network's outputs
    (from the recorded audio or video alone), and what a kinematic stand-in for the simulator (stick tips through
    the drums, calibrated on recorded training motion) strikes with each trajectory method; all against the trials'
    scores. The recorded motion itself through the stand-in says how faithful it is."""
    out: dict[str, Any] = {}
    desc, names = prep.desc, held[0].loaded.config.features.joints
    stick_of = {d.code: d.stick for d in desc.kit.drums}
    scores: dict[str, list[metrics.OnsetScore]] = {}

    def add(key: str, reference: Beats, played: Beats) -> None:
        scores.setdefault(key, []).append(decoders.score_beats(reference, played))

    n = opts.decoding_trials or None
    for trial in held[0].test[:n]:
        t = (trial.frame_stamp_ns - trial.trial_start_ns) / NS
        add(
            "recorded motion (stand-in check)",
            Beats.from_trial(trial),
            decoders.beats_from_kinematics(trial.joint_position, t, names, desc, prep.proxy),
        )
    for h in held:
        cal = prep.cals[h.label]
        drums = h.loaded.config.features.drums
        for m in modalities_of(h, held):
            key = f"{h.label}/{m}"
            for trial in h.test[:n]:
                ref = Beats.from_trial(trial)
                t = (trial.frame_stamp_ns - trial.trial_start_ns) / NS
                rec = inference.encode_trial(h.loaded, trial, (m,))
                if key in cal.tactile:
                    add(
                        f"{key}/planner_tactile (decoded beats)",
                        ref,
                        decoders.beats_from_tactile(rec.tactile, t, drums, stick_of, cal.tactile[key]),
                    )
                if key in cal.kinematics:
                    add(
                        f"{key}/planner_kinematics (decoded beats)",
                        ref,
                        decoders.beats_from_kinematics(rec.joints, t, names, desc, cal.kinematics[key]),
                    )
                duration = (trial.trial_end_ns - trial.trial_start_ns) / NS
                motions = {}
                if "network" in opts.methods:
                    motions["network"] = (
                        rec.joints,
                        TrajectoryOptions(shift_s=cal.lag_s.get(key, 0.0), smoothing_s=opts.smoothing_s),
                    )
                if "retrieval" in opts.methods and key in prep.banks:
                    motions["retrieval"] = (
                        retrieval.retrieval_joints(prep.banks[key], rec.latent),
                        TrajectoryOptions(smoothing_s=opts.smoothing_s),
                    )
                for method, (joints, topts) in motions.items():
                    traj = cl.motion_to_trajectory(joints, t - t[0], names, desc, topts, duration)
                    struck = decoders.beats_from_kinematics(
                        traj.positions, traj.time_from_start_s + t[0], names, desc, prep.proxy
                    )
                    add(f"{key}/{method} (kinematic stand-in)", ref, struck)
    for ev in prep.events:
        for trial in ev.test[:n]:
            t = (trial.frame_stamp_ns - trial.trial_start_ns) / NS
            add(
                f"{ev.label}/planner_tactile (decoded beats)",
                Beats.from_trial(trial),
                decoders.beats_from_tactile(
                    ev.model.tactile_of_trial(trial), t, ev.model.drums, stick_of, prep.event_decoders[ev.label]
                ),
            )
    for key, s in scores.items():
        out[key] = metrics.pool_onsets(s).to_dict()
    out["stand_in"] = {"params": dataclasses.asdict(prep.proxy), "f1_on_recorded_training_motion": prep.proxy_fit_f1}
    return out


def learned_reconstruction(
    held: list[Held], prep: Prepared, segment_frames: int, baselines: dict[Any, metrics.NearestBaseline]
) -> dict[str, metrics.ReconstructionEntry]:
    """The paper's audio -> joints (and video -> joints) reconstruction, made by the learned motion instead of the
    autoencoder: each event network's beats, decoded from a held-out recording's own audio or video, played by the
    stroke library; its command at the frame times against the recorded joint angles, in the first network's
    normalised units and segments, beside the same training-mean and nearest-neighbour baselines."""
    h = held[0]
    library = prep.libraries.get(h.label)
    if library is None or not prep.events:
        return {}
    train_sig, test_sig, _, baseline = reconstruction_setting(h, segment_frames, baselines)
    order = [list(library.joint_names).index(j) for j in h.loaded.config.features.joints]
    out: dict[str, metrics.ReconstructionEntry] = {}
    for ev in prep.events:
        by_bag = {t.bag: t for t in ev.test}
        if any(t.bag not in by_bag for t in h.test):
            continue
        predictions = []
        try:
            for trial in (by_bag[t.bag] for t in h.test):
                t = (trial.frame_stamp_ns - trial.trial_start_ns) / NS
                _, lt, q = cl.library_command(
                    ev.model.tactile_of_trial(trial),
                    t,
                    ev.model.drums,
                    library,
                    prep.event_decoders[ev.label],
                    (trial.trial_end_ns - trial.trial_start_ns) / NS,
                )
                at_frames = np.stack([np.interp(t, lt, q[:, k]) for k in order], axis=1)
                predictions.append(h.loaded.normalizer.normalize("joints", at_frames).astype(np.float32))
        except StrokeLibraryError as err:
            log.warning("%s: no learned-motion reconstruction (%s)", ev.label, err)
            continue
        out[f"{ev.model.modality} -> joints ({ev.label}/stroke_library)"] = metrics.subset_errors(
            predictions, train_sig, test_sig, baseline, (ev.model.modality,), "joints"
        )
    return out


def run_closed_loop(
    held: list[Held], opts: EvalOptions, tools: Tools, sources: dict[str, str], prep: Prepared
) -> tuple[dict[str, Any], dict[str, Any]]:
    """(metrics, material for the figures)."""
    work = opts.out / "closed_loop"
    primary = held[0]
    cases = build_cases(primary, opts, tools, work, sources)
    log.info(
        "closed loop: %d tab(s) (%d held-out, %d unseen); methods %s",
        len(cases),
        sum(c.kind == "heldout" for c in cases),
        sum(c.kind == "unseen" for c in cases),
        ", ".join(opts.methods),
    )
    record_unseen_videos(cases, primary, opts, tools, work)
    log.info(
        "closed loop: the training recordings' noise floor (%.2g RMS) is added under the desired audio", prep.noise_rms
    )
    planned, failed = plan_motions(
        cases,
        held,
        opts,
        prep.desc,
        prep.cals,
        prep.banks,
        tools,
        work,
        prep.noise_rms,
        prep.libraries,
        prep.events,
        prep.event_decoders,
    )
    planned += conversion_replays(cases, prep.desc)
    log.info("closed loop: %d simulator trial(s) to run, %d method(s) gave no motion", len(planned), len(failed))
    filmed = pick_trial_to_film(planned) if opts.video else None
    if filmed is not None:
        filmed.job.keep_bag = True
    results = tools.run([p.job for p in planned], work / "sim") if planned else {}
    scores = score_closed_loop(cases, planned, results, failed)
    if filmed is not None:
        scores["trial_video"] = film_trial(filmed, results.get(filmed.job.name), opts, tools, work)
    material = {"cases": cases, "planned": planned, "results": results}
    return scores, material


def conversion_replays(cases: Sequence[Case], desc: Description) -> list[Planned]:
    """Each held-out recording's own command, sampled as a learned motion is (every data.trials.COMMAND_PERIOD_S)
    and put through the same conversion (evaluation.closed_loop.CONVERSION): what the conversion keeps of a motion
    that drums."""
    planned = []
    for c in cases:
        trial = c.video_trial
        if c.kind != "heldout" or trial is None or not trial.command_position.size:
            continue
        t = np.arange(len(trial.command_position)) * COMMAND_PERIOD_S
        traj = cl.learned_trajectory(t, trial.command_position, trial.joints, desc.limits, c.duration_s)
        planned.append(
            Planned(
                SimJob(f"{c.name}__recorded__conversion_replay", "trajectory", trajectory=traj),
                c.name,
                "recorded",
                "",
                "conversion_replay",
            )
        )
    return planned


def pick_trial_to_film(planned: Sequence[Planned]) -> Planned | None:
    """The closed-loop trial to film: the first network motion generated from audio (else the first trial)."""
    for p in planned:
        if p.input == "audio" and p.method == "network":
            return p
    return planned[0] if planned else None


def film_trial(p: Planned, r: SimResult | None, opts: EvalOptions, tools: Tools, work: Path) -> dict[str, Any]:
    """OUT/closed_loop_<trial>.mp4 from the trial's kept bag, its desired audio (the case's synth_score WAV, sim
    time 0 = TrialDone.start) on the left channel, the played audio on the right; an error is logged, not raised."""
    info: dict[str, Any] = {"trial": p.job.name, "desired_wav": str(work / "audio" / f"{p.case}.wav"), "file": None}
    if r is None or not r.ok or not r.bag:
        info["error"] = "the trial did not run" if r is None else (r.message or "no bag kept")
        log.warning("closed-loop video of %s: %s", p.job.name, info["error"])
        return info
    mp4 = opts.out / f"closed_loop_{p.job.name}.mp4"
    info["bag"] = r.bag
    try:
        tools.bag_to_video(Path(r.bag), mp4, Path(info["desired_wav"]))
        info["file"] = mp4.name
        log.info("closed-loop video: %s (left: the desired audio, right: the played audio)", mp4)
    except ClosedLoopError as err:
        info["error"] = str(err)
        log.warning("closed-loop video of %s failed: %s", p.job.name, err)
    return info


def calibration_summary(held: list[Held], prep: Prepared) -> dict[str, Any]:
    cals = prep.cals
    return {
        "noise_floor_rms": prep.noise_rms,
        "lag_ms": {k: v * 1e3 for h in held for k, v in cals[h.label].lag_s.items()},
        "tactile": {k: dataclasses.asdict(v) for h in held for k, v in cals[h.label].tactile.items()},
        "kinematics": {k: dataclasses.asdict(v) for h in held for k, v in cals[h.label].kinematics.items()},
        "decoder_f1_on_training_trials": {k: v for h in held for k, v in cals[h.label].fit_f1.items()},
        "events": {
            ev.label: {
                **dataclasses.asdict(prep.event_decoders[ev.label]),
                "decoder_f1": prep.event_fit_f1[ev.label],
                "fitted_on": "validation trials" if ev.val else "training trials",
            }
            for ev in prep.events
        },
    }


# ---------------------------------------------------------------- the job


def evaluate(opts: EvalOptions, tools: Tools | None = None) -> dict[str, Any]:
    """Runs the evaluation; writes metrics.json, report.md and figures into opts.out; returns the metrics."""
    from .evaluation import report

    started = time.monotonic()
    torch.manual_seed(opts.seed)
    np.random.seed(opts.seed)
    if opts.threads:
        torch.set_num_threads(opts.threads)
    tools = tools or Tools(opts.jobs, opts.seed, opts.progress)
    opts.out.mkdir(parents=True, exist_ok=True)
    held, _ = load_models_and_trials(opts)
    events = load_event_models(opts, held[0])
    result: dict[str, Any] = {
        "checkpoint": str(opts.checkpoint),
        "data": [str(d) for d in opts.data],
        "split": dataclasses.asdict(held[0].loaded.split),
        "trials": {"train": len(held[0].train), "test": len(held[0].test)},
        "models": {
            h.label: {
                "checkpoint": str(p),
                "epoch": h.loaded.epoch,
                "modalities": list(h.loaded.modalities),
                "bidirectional": h.loaded.config.model.bidirectional,
            }
            for h, p in zip(held, [opts.checkpoint, opts.bilstm_checkpoint])
        },
    }
    result["models"].update(
        {
            ev.label: {
                "checkpoint": str(p),
                "epoch": ev.model.epoch,
                "modalities": [ev.model.modality],
                "image_size": ev.model.features.image_size,
                "kind": "event_net",
            }
            for ev, p in zip(events, opts.events)
        }
    )
    timings: dict[str, float] = {}
    baselines: dict[Any, metrics.NearestBaseline] = {}
    for i, h in enumerate(held):
        t0 = time.monotonic()
        log.info(
            "%s: reconstruction and retrieval on %d held-out trial(s) of %d tab(s)",
            h.label,
            len(h.test),
            len({t.title for t in h.test}),
        )
        offline = offline_metrics(h, opts.segment_frames, opts.progress, baselines)
        if i == 0:
            result.update(offline)
        result.setdefault("by_model", {})[h.label] = offline
        timings[f"offline_{h.label}"] = time.monotonic() - t0
    material: dict[str, Any] = {}
    t0 = time.monotonic()
    log.info(
        "calibration on %d training trial(s) and decoding of the held-out ones (no simulator)",
        min(CALIBRATION_TRIALS, len(held[0].train)),
    )
    prep = prepare(held, opts, events)
    result["decoding"] = offline_decoding(held, prep, opts)
    result["learned_motion_reconstruction"] = learned_reconstruction(held, prep, opts.segment_frames, baselines)
    timings["decoding"] = time.monotonic() - t0
    t0 = time.monotonic()
    skipped = None
    if not opts.closed_loop:
        skipped = "--no-closed-loop"
    else:
        missing = tools.missing()
        if missing:
            skipped = "the nodes are not built: " + ", ".join(missing)
            log.warning("closed loop skipped: %s", skipped)
    if skipped is not None:
        result["closed_loop"] = {
            "skipped": skipped,
            "audio": {"onset_f1_50ms": None, "onset_f1_20ms": None},
            "video": {"onset_f1_50ms": None, "onset_f1_20ms": None},
        }
    else:
        result["closed_loop"], material = run_closed_loop(held, opts, tools, manifest_sources(opts.data), prep)
    result["closed_loop"]["calibration"] = calibration_summary(held, prep)
    timings["closed_loop"] = time.monotonic() - t0
    t0 = time.monotonic()
    figures = report.write_report(opts.out, jsonable(result), held, material)
    timings["report"] = time.monotonic() - t0
    timings["total"] = time.monotonic() - started
    result["figures"] = figures
    result["timings_s"] = timings
    final = jsonable(result)
    write_atomic(opts.out / "metrics.json", json.dumps(final, indent=1))
    report.write_markdown(opts.out, final, figures)
    return final


def headline(result: dict[str, Any]) -> str:
    from .evaluation.report import headline_table

    return headline_table(result)


def parse_args(argv: Sequence[str] | None) -> EvalOptions:
    p = argparse.ArgumentParser(
        prog="python -m drum_learning.evaluate",
        description=__doc__.split("\n\n")[0],
        epilog="\n\n".join(__doc__.split("\n\n")[1:]),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--checkpoint", type=Path, required=True, help="the trained network (checkpoint_best.pt)")
    p.add_argument("--data", type=Path, nargs="+", required=True, help="dataset folder(s) or bags")
    p.add_argument("--out", type=Path, required=True, help="output folder: metrics.json, report.md, figures")
    p.add_argument("--bilstm-checkpoint", type=Path, help="a second network (the BiLSTM) to compare with")
    p.add_argument(
        "--events",
        type=Path,
        nargs="+",
        default=[],
        help="event network checkpoints (train_events), trained with --split-of CHECKPOINT",
    )
    p.add_argument("--tabs", help="glob of tabs the network never saw, closed loop only, e.g. 'tabs/*.tab'")
    p.add_argument(
        "--cache-dir", type=Path, default=Path("results/cache/trials"), help="trial cache (default %(default)s)"
    )
    p.add_argument("--methods", default=",".join(cl.METHODS), help="closed-loop methods (default %(default)s)")
    p.add_argument("--no-closed-loop", action="store_true", help="only the offline metrics")
    p.add_argument(
        "--family-tabs",
        type=int,
        default=4,
        help=f"tabs of the held-out family ({FAMILY_SCHEME!r}, never in a default dataset) (default 4)",
    )
    p.add_argument(
        "--decoding-trials",
        type=int,
        default=0,
        help="held-out trials of the offline decoding section (default 0: all)",
    )
    p.add_argument(
        "--max-heldout-tabs", type=int, default=0, help="closed loop on at most this many held-out tabs (0: all)"
    )
    p.add_argument("-j", "--jobs", type=int, default=1, help="simulator workers (default 1)")
    p.add_argument("--segment-frames", type=int, default=0, help="frames per segment (default: the training window)")
    p.add_argument("--smoothing", type=float, default=0.02, help="Gaussian smoothing of generated joints, s")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--threads", type=int, default=0, help="torch CPU threads (0: torch's default)")
    p.add_argument("--no-progress", action="store_true")
    p.add_argument(
        "--video",
        action="store_true",
        help="film one closed-loop trial: OUT/closed_loop_<trial>.mp4, desired audio left, played right",
    )
    a = p.parse_args(argv)
    tabs = sorted(Path(x) for x in glob.glob(a.tabs)) if a.tabs else []
    if a.tabs and not tabs:
        p.error(f"--tabs '{a.tabs}' matches no file")
    methods = [m.strip() for m in a.methods.split(",") if m.strip()]
    unknown = [m for m in methods if m not in cl.METHODS]
    if unknown:
        p.error(f"unknown method(s) {unknown}; known: {', '.join(cl.METHODS)}")
    return EvalOptions(
        a.checkpoint,
        a.data,
        a.out,
        a.bilstm_checkpoint,
        tabs,
        a.cache_dir,
        methods,
        not a.no_closed_loop,
        a.max_heldout_tabs,
        a.jobs,
        a.segment_frames,
        a.seed,
        a.threads,
        not a.no_progress,
        a.smoothing,
        a.video,
        events=a.events,
        family_tabs=a.family_tabs,
        decoding_trials=a.decoding_trials,
    )


def setup_logging() -> None:
    handler = logging.StreamHandler()
    handler.setFormatter(logging.Formatter("[evaluate] %(message)s"))
    pkg = logging.getLogger("drum_learning")
    pkg.handlers[:] = [handler]
    pkg.setLevel(logging.INFO)
    pkg.propagate = False


def main(argv: Sequence[str] | None = None) -> int:
    setup_logging()
    opts = parse_args(argv)
    try:
        result = evaluate(opts)
    except (EvaluationError, CheckpointError, BagError, ClosedLoopError, DescriptionError, EventNetError) as err:
        print(f"evaluate: error: {err}", file=sys.stderr)
        return 1
    print(headline(result))
    print(f"\nwritten: {opts.out / 'metrics.json'}, {opts.out / 'report.md'} and {len(result['figures'])} figure(s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
