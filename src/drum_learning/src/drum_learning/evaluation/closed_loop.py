"""The closed loop: desired audio (or video) -> the network -> a motion -> the simulator -> hits -> a score.

For a tab, its desired audio is `rosrun drum_audio synth_score TAB OUT.wav --noise 0` (sim time 0 = the trial
start) and its reference beats `rosrun drum_motion drum_tab beats TAB` (times from the trial start). A motion
comes from one of the methods below; the simulator plays it (DrumWorker.play_trajectory for joint angles,
DrumWorker.play for a tab) and its hits, taken relative to TrialDone.start, are scored by metrics.score_onsets.

Methods (`METHODS`):
- network:    the joint angles the network generates, smoothed, shifted earlier by its lag (estimated on
              training trials) and kept inside the joint limits (trajectory.make_trajectory);
- retrieval:  the recorded joint angles of the training windows nearest in the learned space (mean LSTM output
              of the same input modality), overlap-added;
- planner_tactile:    "the planner as a decoder": beats read off the network's tactile output (contact per drum,
              impact speed), written as a tab that the KDL planner plays;
- planner_kinematics: the same with beats read off the stick-tip heights that the generated joints imply (FK);
- stroke_library: the beats read off the network's tactile output (as planner_tactile) played by the stroke library
              learned from the training recordings (motion.stroke_library), not by the planner.
The decoders' thresholds and time offsets are calibrated on training trials (no simulator needed).

By role (evaluate reports them side by side, never as a "best of"): LEARNED_METHODS make the motion with models
learned from the recorded bags only (nothing of drum_motion runs; their motion reaches the simulator through
CONVERSION or, for the paper's network, the same steps with its lag and smoothing); PERCEPTION_PLANNER methods
give the network's decoded beats to drum_motion's planner.
"""
from __future__ import annotations

import math
import multiprocessing as mp
import os
import queue
import re
import shutil
import subprocess
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Dict, Iterable, List, Mapping, NamedTuple, Optional, Sequence, Tuple

import numpy as np

from . import data, inference, metrics
from .bagreader import ARM_JOINTS, NS, TOPIC_HITS, TOPIC_JOINT_STATES, TOPIC_TRIAL_DONE, BagError, read_bag
from .config import FeatureConfig
from .data import FULL_STRIKE_SPEED
from .kinematics import Description, JointLimits
from .random_tabs import stroke_limits
from .rosworker import find_executable
from .trajectory import Trajectory, TrajectoryOptions, make_trajectory

METHODS = ("network", "retrieval", "stroke_library", "planner_tactile", "planner_kinematics")
LEARNED_METHODS = ("network", "retrieval", "stroke_library")
PERCEPTION_PLANNER = ("planner_tactile", "planner_kinematics")
# The fixed conversion of a learned motion (joint angles every 5 ms from the trial start) into the simulator's
# JointTrajectory: no smoothing, no resampling, no blend (the limiter starts at rest at the ready pose anyway),
# 10 mrad inside the position limits, the velocity and acceleration limits enforced by the braking limiter of
# trajectory.limit_rates. A recorded command passes unchanged (conversion_replay measures it in the simulator).
CONVERSION = TrajectoryOptions(smoothing_s=0.0, rate_hz=200.0, blend_s=0.0, limit_factor=1.0)
TAB_TEMPO, TAB_GRID = 400, 30                      # 5 ms cells: the finest the tab format allows in round numbers
TRAJECTORY_TRIAL_TOPICS = (TOPIC_JOINT_STATES, TOPIC_HITS, TOPIC_TRIAL_DONE)   # no /drum/score without a planner
NODES = (("drum_sim_ode", "drum_sim"), ("drum_sim_ode", "trial_recorder"), ("drum_motion", "drum_planner"),
         ("drum_motion", "drum_tab"), ("drum_audio", "drum_synth"), ("drum_audio", "synth_score"))


class Mark(NamedTuple):
    velocity: float   # drum_motion's velocityOf(mark)
    letter: str       # in a tab
    name: str         # in stroke_limits.yaml


MARKS = (Mark(0.3, "g", "ghost"), Mark(0.7, "x", "normal"), Mark(1.0, "X", "accent"))


def nearest_mark(velocity: float) -> Mark:
    return min(MARKS, key=lambda m: abs(m.velocity - velocity))


class ClosedLoopError(RuntimeError):
    """A tool that failed, a tab without beats, a trial that did not finish: the message says which."""


# ---------------------------------------------------------------- the nodes and tools

def missing_nodes(nodes: Sequence[Tuple[str, str]] = NODES) -> List[str]:
    """'package/executable' of every node or tool the closed loop needs that cannot be run (empty: all there)."""
    return [f"{package}/{exe}" for package, exe in nodes if find_executable(package, exe) is None]


def run_tool(package: str, executable: str, args: Sequence[str], timeout_s: float = 120.0) -> str:
    """Runs a workspace tool by its path (rosrun's catkin_find would take as long as the tool): its stdout, or
    ClosedLoopError with its stderr."""
    path = find_executable(package, executable)
    if path is None:
        raise ClosedLoopError(f"{package}/{executable} is not built (scripts/setup.sh builds the workspace)")
    argv = [str(path), *args]
    try:
        done = subprocess.run(argv, capture_output=True, text=True, timeout=timeout_s)
    except (OSError, subprocess.TimeoutExpired) as err:
        raise ClosedLoopError(f"{' '.join(argv)}: {err}") from None
    if done.returncode != 0:
        raise ClosedLoopError(f"{' '.join(argv)} exited with {done.returncode}: {done.stderr.strip()[-2000:]}")
    return done.stdout


# ---------------------------------------------------------------- beats and tabs

@dataclass
class Beats:
    """Beats of a trial, times in s from its start."""
    time_s: np.ndarray
    drum: np.ndarray          # str
    stick: np.ndarray         # str
    velocity: np.ndarray      # 0..1
    confidence: Optional[np.ndarray] = None   # how sure a decoder is of each beat (None: as sure of all)

    def __len__(self) -> int:
        return int(self.time_s.size)

    def priority(self) -> np.ndarray:
        """What decides between two beats that cannot both be played: the decoder's confidence, else loudness."""
        return self.confidence if self.confidence is not None else self.velocity

    def subset(self, keep: np.ndarray) -> "Beats":
        return Beats(self.time_s[keep], self.drum[keep], self.stick[keep], self.velocity[keep],
                     None if self.confidence is None else self.confidence[keep])

    @classmethod
    def empty(cls) -> "Beats":
        return cls(np.zeros(0), np.zeros(0, dtype=str), np.zeros(0, dtype=str), np.zeros(0))

    @classmethod
    def from_rows(cls, rows: Iterable[Tuple[float, ...]]) -> "Beats":
        """Rows (time, drum, stick, velocity) or (time, drum, stick, velocity, confidence)."""
        rows = sorted(rows, key=lambda r: r[0])
        if not rows:
            return cls.empty()
        columns = list(zip(*rows))
        confidence = np.array(columns[4], np.float64) if len(columns) > 4 else None
        return cls(np.array(columns[0], np.float64), np.array(columns[1], dtype=str), np.array(columns[2], dtype=str),
                   np.array(columns[3], np.float64), confidence)

    @classmethod
    def from_csv(cls, text: str, source: str = "beats") -> "Beats":
        """`time,drum,stick,velocity` lines (a header line is skipped)."""
        rows = []
        for n, line in enumerate(text.splitlines(), 1):
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            parts = [p.strip() for p in line.split(",")]
            try:
                rows.append((float(parts[0]), parts[1], parts[2], float(parts[3])))
            except (ValueError, IndexError):
                if rows or n > 1:
                    raise ClosedLoopError(f"{source}:{n}: not time,drum,stick,velocity: {line!r}") from None
        return cls.from_rows(rows)

    @classmethod
    def from_trial(cls, trial: data.Trial) -> "Beats":
        """The beats a recorded trial's planner was asked to play (its Score)."""
        return cls((trial.beat_stamp_ns - trial.trial_start_ns) / NS,
                   np.array([trial.drums[i] for i in trial.beat_drum], dtype=str),
                   np.array([data.STICKS[i] for i in trial.beat_stick], dtype=str),
                   trial.beat_velocity.astype(np.float64))

    @classmethod
    def hits_of_trial(cls, trial: data.Trial) -> "Beats":
        """What a recorded trial struck (speeds as loudness)."""
        return cls((trial.hit_stamp_ns - trial.trial_start_ns) / NS,
                   np.array([trial.drums[i] for i in trial.hit_drum], dtype=str),
                   np.array([data.STICKS[i] for i in trial.hit_stick], dtype=str),
                   np.minimum(trial.hit_speed / FULL_STRIKE_SPEED, 1.0))


def tab_beats(tab: Path) -> Beats:
    """The beats of a tab file, from drum_motion's own parser (`drum_tab beats`)."""
    return Beats.from_csv(run_tool("drum_motion", "drum_tab", ["beats", str(tab)]), str(tab))


def tab_from_beats(beats: Beats, title: str, duration_s: float = 0.0) -> str:
    """A tab whose cells are 5 ms (tempo 400, grid 30): the first cell at the first beat (lead_in), every beat in
    its nearest cell, rests up to duration_s. Two beats of one drum in one cell become one (the louder)."""
    tempo, grid = TAB_TEMPO, TAB_GRID
    cell_s = 60.0 / (tempo * grid)
    if not len(beats):
        raise ClosedLoopError(f"{title}: no beat to write as a tab")
    lead_in = max(0.0, round(float(beats.time_s.min()), 4))
    cells = np.round((beats.time_s - lead_in) / cell_s).astype(int)
    n = max(int(cells.max()) + 1, int(math.ceil((duration_s - lead_in) / cell_s)) if duration_s > 0 else 0)
    n = int(math.ceil(n / grid) * grid)
    rows: Dict[str, List[str]] = {}
    loud: Dict[Tuple[str, int], float] = {}
    for c, d, v in zip(cells, beats.drum, beats.velocity):
        row = rows.setdefault(str(d), ["-"] * n)
        if v >= loud.get((str(d), c), -1.0):
            row[c] = nearest_mark(float(v)).letter
            loud[(str(d), c)] = float(v)
    lines = [f"# written by drum_learning.closed_loop from {len(beats)} beats, {cell_s * 1e3:g} ms cells",
             f"title: {title}", f"tempo: {tempo:g}", f"grid: {grid}", f"lead_in: {lead_in:.4f}", ""]
    for d in sorted(rows):
        cells_text = "".join(rows[d])
        bars = [cells_text[i:i + 4 * grid] for i in range(0, n, 4 * grid)]
        lines.append(f"{d}|" + "|".join(bars) + "|")
    return "\n".join(lines) + "\n"


def prune_beats(beats: Beats, min_interval_s: float) -> Beats:
    """Keeps, per stick, beats at least min_interval_s apart (the louder of two closer ones), so that the planner
    can play them."""
    keep = np.zeros(len(beats), dtype=bool)
    for stick in set(beats.stick.tolist()):
        idx = [int(i) for i in np.flatnonzero(beats.stick == stick)]
        chosen: List[int] = []
        for i in sorted(idx, key=lambda i: -beats.priority()[i]):
            if all(abs(beats.time_s[i] - beats.time_s[j]) >= min_interval_s for j in chosen):
                chosen.append(i)
        keep[chosen] = True
    return beats.subset(keep)


def softened_to_stroke_limits(beats: Beats, limits: Any) -> Beats:
    """The same beats, each repeat on a drum played no louder than its interval to the stick's beat before and
    after allows (drum_motion's stroke limits: a louder stroke lifts the stick higher and takes longer)."""
    velocity = np.array([nearest_mark(float(v)).velocity for v in beats.velocity], np.float64)
    for stick in set(beats.stick.tolist()):
        own = sorted(np.flatnonzero(beats.stick == stick), key=lambda i: beats.time_s[i])
        for i, j in zip(own, own[1:]):
            if beats.drum[i] != beats.drum[j]:
                continue
            interval = float(beats.time_s[j] - beats.time_s[i])
            fits = [m.velocity for m in MARKS if limits.mark_ok(str(beats.drum[i]), m.name, interval)]
            if fits:
                velocity[i], velocity[j] = min(velocity[i], max(fits)), min(velocity[j], max(fits))
    return replace(beats, velocity=velocity)


def within_stroke_limits(beats: Beats, limits: Any) -> Beats:
    """The beats that keep, per stick, within drum_motion's stroke limits (random_tab's Limits, read from
    config/stroke_limits.yaml): a first beat no sooner than the stick can leave the ready pose, a drum change no
    faster than that pair allows, repeated strokes no faster than their loudness allows. Beats are taken in
    order of priority; one too close to a kept neighbour only for its loudness is played softer."""
    marks = [nearest_mark(float(v)) for v in beats.velocity]
    keep = np.zeros(len(beats), dtype=bool)
    kept: Dict[str, List[int]] = {}
    for i in sorted(range(len(beats)), key=lambda i: -beats.priority()[i]):
        own = kept.setdefault(str(beats.stick[i]), [])
        before = [j for j in own if beats.time_s[j] <= beats.time_s[i]]
        after = [j for j in own if beats.time_s[j] > beats.time_s[i]]
        neighbours = ([max(before, key=lambda j: beats.time_s[j])] if before else []) + \
                     ([min(after, key=lambda j: beats.time_s[j])] if after else [])
        if not before and not limits.first_ok(str(beats.drum[i]), float(beats.time_s[i])):
            continue
        for mark in [m for m in MARKS if m.velocity <= marks[i].velocity][::-1]:   # its own loudness, then softer
            if all(_pair_ok(beats, i, mark.name, j, marks[j].name, limits) for j in neighbours):
                marks[i], keep[i] = mark, True
                own.append(i)
                break
    return replace(beats.subset(keep), velocity=np.array([marks[i].velocity for i in np.flatnonzero(keep)]))


def _pair_ok(beats: Beats, i: int, mark_i: str, j: int, mark_j: str, limits: Any) -> bool:
    """Whether one stick can play beats i and j (at those marks) one after the other."""
    interval = abs(float(beats.time_s[i] - beats.time_s[j]))
    a, b = str(beats.drum[i]), str(beats.drum[j])
    if a != b:
        return limits.change_ok(a, b, interval)
    return limits.mark_ok(a, mark_i, interval) and limits.mark_ok(a, mark_j, interval)


REFUSED_BEAT = re.compile(r"beat \d+, (\w+) at (-?[0-9.]+) s, (\w+) stick")   # drum_tab check's message


def playable_tab(beats: Beats, title: str, duration_s: float, path: Path,
                 max_refusals: int = 8) -> Tuple[Optional[str], str]:
    """A tab of the beats that drum_motion's planner accepts (`drum_tab check`): the beats as decoded (at least
    100 ms apart per stick); else the same beats, repeats softer where the stroke limits need it; else those
    within the stroke limits; else, each time the planner names the beat it cannot reach, without it or its
    stick's beat before, whichever is less likely (up to max_refusals times). Returns (tab text or None, what was
    done)."""
    if not len(beats):
        return None, "no beat decoded"
    chosen, note = prune_beats(beats, 0.1), "beats at least 100 ms apart per stick"
    path.parent.mkdir(parents=True, exist_ok=True)
    limits = stroke_limits()
    for attempt in range(-1, max_refusals + 1):
        text = tab_from_beats(chosen, title, duration_s)
        path.write_text(text)
        try:
            run_tool("drum_motion", "drum_tab", ["check", str(path)])
            return text, note
        except ClosedLoopError as err:
            message = str(err)
        if attempt == -1:
            chosen = softened_to_stroke_limits(chosen, limits)
            note = "beats at least 100 ms apart per stick, repeats softer where the stroke limits need it"
        elif attempt == 0:
            chosen = within_stroke_limits(chosen, limits)
            note = f"{len(chosen)} of {len(beats)} beats within the stroke limits"
        else:
            chosen = without_refused_beat(chosen, message)
            note = f"{len(chosen)} of {len(beats)} beats: within the stroke limits, {attempt} more the planner refused"
        if not len(chosen):
            break
    return None, f"the planner refused every thinning: {message}"


def without_refused_beat(beats: Beats, message: str) -> Beats:
    """The beats without the one drum_tab check's message names (found by stick and time: tab cells are 5 ms) or,
    if less likely, the same stick's beat before it; no beats when the message names none."""
    m = REFUSED_BEAT.search(message)
    own = np.flatnonzero(beats.stick == m.group(3)) if m else np.zeros(0, int)
    if not own.size:
        return beats.subset(np.zeros(len(beats), dtype=bool))
    i = int(own[np.argmin(np.abs(beats.time_s[own] - float(m.group(2))))])
    earlier = own[beats.time_s[own] < beats.time_s[i]]
    if earlier.size:
        j = int(earlier[np.argmax(beats.time_s[earlier])])
        if beats.priority()[j] < beats.priority()[i]:
            i = j
    keep = np.ones(len(beats), dtype=bool)
    keep[i] = False
    return beats.subset(keep)


def read_wav(path: Path) -> Tuple[np.ndarray, int]:
    import soundfile as sf
    try:
        samples, rate = sf.read(str(path), dtype="float32", always_2d=True)
    except RuntimeError as err:
        raise ClosedLoopError(f"{path}: not a readable WAV file ({err})") from None
    return samples.mean(axis=1), int(rate)


def synth_score(tab: Path, wav: Path) -> Tuple[np.ndarray, int]:
    """The tab's ideal audio without noise, rendered by drum_audio from its score (sample 0 = the trial start)."""
    wav.parent.mkdir(parents=True, exist_ok=True)
    run_tool("drum_audio", "synth_score", [str(tab), str(wav), "--noise", "0"])
    return read_wav(wav)


# ---------------------------------------------------------------- decoders: beats from what the network generates

@dataclass
class DecoderParams:
    threshold: float        # tactile: contact level of a hit; kinematics: tip height (m) a strike gets below
    offset_s: float = 0.0   # added to every decoded time (the decoder's lag, negated)


def _peaks(x: np.ndarray, threshold: float, min_gap: int) -> List[int]:
    """Indices of local maxima of x at or above threshold, at least min_gap apart (the higher wins)."""
    cand = [k for k in range(x.size) if x[k] >= threshold and (k == 0 or x[k] >= x[k - 1])
            and (k == x.size - 1 or x[k] > x[k + 1])]
    kept: List[int] = []
    for k in sorted(cand, key=lambda k: -x[k]):
        if all(abs(k - j) >= min_gap for j in kept):
            kept.append(k)
    return sorted(kept)


def _centroid_time(x: np.ndarray, t: np.ndarray, k: int) -> float:
    lo, hi = max(0, k - 1), min(x.size, k + 2)
    w = np.maximum(x[lo:hi], 0.0)
    return float((w * t[lo:hi]).sum() / w.sum()) if w.sum() > 0 else float(t[k])


def beats_from_tactile(tactile: np.ndarray, t: np.ndarray, drums: Sequence[str], stick_of: Mapping[str, str],
                       params: DecoderParams, min_gap_s: float = 0.08) -> Beats:
    """Beats from the network's tactile output (N, 2D): a hit per local maximum of a drum's contact level above
    the threshold, at the contact-weighted time of its frame and neighbours, as loud as its impact speed. A stick
    strikes one drum at a time: of peaks of one stick closer than min_gap_s, only the highest is kept. A drum
    that stick_of gives no stick (one the stroke library never saw struck) is not decoded."""
    d = len(drums)
    dt = float(np.median(np.diff(t)))
    gap = max(1, int(round(min_gap_s / dt)))
    candidates = []     # (level, time, drum, stick, velocity)
    for i, drum in enumerate(drums):
        if drum not in stick_of:
            continue
        contact, speed = tactile[:, i], tactile[:, d + i]
        for k in _peaks(contact, params.threshold, gap):
            candidates.append((float(contact[k]), _centroid_time(contact, t, k) + params.offset_s, drum,
                               stick_of[drum], float(np.clip(speed[k] / FULL_STRIKE_SPEED, 0.0, 1.0))))
    kept: List[Tuple[float, str, str, float, float]] = []
    for level, time_s, drum, stick, velocity in sorted(candidates, key=lambda c: -c[0]):
        if all(s != stick or abs(time_s - k) >= min_gap_s for k, _, s, _, _ in kept):
            kept.append((time_s, drum, stick, velocity, level))
    return Beats.from_rows(kept)


@dataclass
class StrikeProfile:
    """Per stick, over a fine time grid: the tip's height over the nearest of its drums that it is over."""
    time_s: np.ndarray                  # (F,)
    height: Dict[str, np.ndarray]       # stick -> (F,) m, inf where over none of its drums
    drum: Dict[str, List[str]]          # stick -> (F,) code of that drum


def strike_profile(joints: np.ndarray, t: np.ndarray, joint_names: Sequence[str], desc: Description,
                   upsample: int = 5, radius_margin_m: float = 0.03) -> StrikeProfile:
    """Forward kinematics of joint angles (N, J) at times t, upsampled by a cubic spline (so that a tip's lowest
    point falls between frames where it does): the expensive half of beats_from_kinematics, done once per motion."""
    from scipy.interpolate import CubicSpline
    fine = np.linspace(t[0], t[-1], (len(t) - 1) * upsample + 1)
    q = CubicSpline(t, joints, axis=0)(fine) if len(t) > 3 else \
        np.stack([np.interp(fine, t, joints[:, j]) for j in range(joints.shape[1])], axis=1)
    tips = desc.robot.stick_tips(q, joint_names)
    height, radial = desc.kit.tip_heights(tips), desc.kit.tip_radial(tips)
    heights, drums = {}, {}
    for side in ("left", "right"):
        idx = [i for i, dr in enumerate(desc.kit.drums) if dr.stick == side]
        over = np.stack([radial[:, i] <= desc.kit.drums[i].radius + radius_margin_m for i in idx], axis=1)
        h = np.where(over, height[:, idx], np.inf)
        nearest = np.argmin(h, axis=1)
        heights[side] = h[np.arange(h.shape[0]), nearest]
        drums[side] = [desc.kit.drums[idx[k]].code for k in nearest]
    return StrikeProfile(fine, heights, drums)


def strikes(profile: StrikeProfile, params: DecoderParams, rearm_m: float = 0.02) -> Beats:
    """A strike where a stick tip's height over one of its drums has a local minimum below the threshold, after
    rising rearm_m since its last strike; loudness from the tip's descent speed over the 20 ms before."""
    fine = profile.time_s
    dt = fine[1] - fine[0]
    back_n = max(1, int(round(0.02 / dt)))
    rows = []
    for side, hmin in profile.height.items():
        finite = np.isfinite(hmin)
        below = np.flatnonzero(finite[1:-1] & (hmin[1:-1] <= params.threshold) & (hmin[1:-1] <= hmin[:-2])
                               & (hmin[1:-1] < hmin[2:])) + 1
        last = None
        for k in below:
            if last is not None:   # armed again once the tip rose rearm_m above the last strike, or left the drums
                seg = hmin[last:k + 1]
                if np.isfinite(seg).all() and float(seg.max()) - hmin[last] < rearm_m:
                    continue
            back = max(0, k - back_n)
            speed = (hmin[back] - hmin[k]) / ((k - back) * dt) if np.isfinite(hmin[back]) else 0.0
            rows.append((float(fine[k]) + params.offset_s, profile.drum[side][k], side,
                         float(np.clip(speed / FULL_STRIKE_SPEED, 0.3, 1.0))))
            last = k
    return Beats.from_rows(rows)


def beats_from_kinematics(joints: np.ndarray, t: np.ndarray, joint_names: Sequence[str], desc: Description,
                          params: DecoderParams, upsample: int = 5, rearm_m: float = 0.02,
                          radius_margin_m: float = 0.03) -> Beats:
    """Beats implied by joint angles (N, J) at times t: strikes() of their strike_profile()."""
    return strikes(strike_profile(joints, t, joint_names, desc, upsample, radius_margin_m), params, rearm_m)


def score_beats(reference: Beats, played: Beats) -> metrics.OnsetScore:
    return metrics.score_onsets(reference.time_s, reference.drum, reference.stick, played.time_s, played.drum,
                                played.stick)


def calibrate(decode, cases: Sequence[Tuple[Any, Beats]], thresholds: Sequence[float]) -> Tuple[DecoderParams, float]:
    """The threshold (then the time offset: the median timing error, negated) that gives the best pooled F1 at
    50 ms over (decoder input, reference beats) cases; returns the params and that F1."""
    best, best_f1 = DecoderParams(thresholds[0]), -1.0
    for thr in thresholds:
        p = DecoderParams(thr)
        f1 = metrics.pool_onsets([score_beats(ref, decode(x, p)) for x, ref in cases]).onset_f1_50ms
        if f1 > best_f1 + 1e-9:
            best, best_f1 = p, f1
    errors = [e for x, ref in cases for e in score_beats(ref, decode(x, best)).timing_errors_ms]
    if errors:
        best = replace(best, offset_s=-float(np.median(errors)) / 1e3)
        best_f1 = metrics.pool_onsets([score_beats(ref, decode(x, best)) for x, ref in cases]).onset_f1_50ms
    return best, best_f1


# ---------------------------------------------------------------- motions from the network

@dataclass
class Query:
    """What the network is given for one trial: one modality, in physical units, at frame times from its start."""
    name: str                   # the tab
    modality: str               # audio | image
    signal: np.ndarray          # (N, M, C) log-mel dB, or (N, S, S, 3) uint8
    time_s: np.ndarray          # (N,)
    duration_s: float           # the trial to play: at least the tab's length


def noise_floor_rms(trials: Sequence[data.Trial], quantile: float = 0.1) -> float:
    """The background noise of recorded trials: the median over trials of the RMS of their quietest frames
    (drum_synth mixes white noise under the drums; synth_score --noise 0 renders none)."""
    levels = []
    for t in trials:
        rms = [float(np.sqrt(np.mean(t.audio_of_frame(k) ** 2))) for k in range(t.n_frames)
               if t.audio_of_frame(k).size]
        if rms:
            levels.append(float(np.quantile(rms, quantile)))
    return float(np.median(levels)) if levels else 0.0


def with_noise_floor(samples: np.ndarray, rms: float, seed: int = 0) -> np.ndarray:
    """White noise of the training recordings' level under noise-free desired audio, so that the network hears
    what it was trained on between the hits (its log-mel input would be far below anything seen otherwise)."""
    if rms <= 0:
        return samples
    noise = np.random.default_rng(seed).standard_normal(samples.size).astype(np.float32) * np.float32(rms)
    return np.clip(samples + noise, -1.0, 1.0).astype(np.float32)


def query_from_audio(name: str, samples: np.ndarray, rate: int, features: FeatureConfig,
                     duration_s: float, noise_rms: float = 0.0, seed: int = 0) -> Query:
    """Frames of desired audio from sample 0 (the trial start), as `features` cut them (a network's), with the
    training noise floor added."""
    frames = inference.audio_frames(with_noise_floor(samples, noise_rms, seed), rate, features)
    t = (frames.frame_stamp_ns - frames.frame_stamp_ns[0]) / NS
    keep = t <= duration_s + 1e-9
    return Query(name, "audio", frames.logmel[keep], t[keep], duration_s)


def tactile_for_audio(model: Any, samples: np.ndarray, rate: int, duration_s: float, noise_rms: float = 0.0,
                      seed: int = 0) -> Tuple[np.ndarray, np.ndarray]:
    """(tactile (N, 2D), frame times) for desired audio, from an audio event network (nets.event_net.EventModel)
    or from an autoencoder trained with the tactile modality (inference.LoadedModel)."""
    from .nets.event_net import EventModel
    if isinstance(model, EventModel):
        if model.modality != "audio":
            raise ValueError(f"an event network of {model.modality}, not of audio")
        q = query_from_audio("audio", samples, rate, model.features, duration_s, noise_rms, seed)
        return model.tactile(q.signal), q.time_s
    if "tactile" not in model.modalities:
        raise ValueError("this network was trained without the tactile modality: no contacts to decode")
    q = query_from_audio("audio", samples, rate, model.config.features, duration_s, noise_rms, seed)
    return generate(model, q).tactile, q.time_s


def query_from_trial(name: str, trial: data.Trial, modality: str) -> Query:
    t = (trial.frame_stamp_ns - trial.trial_start_ns) / NS
    signal = trial.image if modality == "image" else trial.audio_logmel
    return Query(name, modality, signal, t, (trial.trial_end_ns - trial.trial_start_ns) / NS)


def generate(loaded: inference.LoadedModel, q: Query) -> inference.Reconstruction:
    kw = {"image": q.signal} if q.modality == "image" else {"audio_logmel": q.signal}
    return inference.encode(loaded, **kw)


def network_lag(loaded: inference.LoadedModel, trials: Sequence[data.Trial], modality: str) -> float:
    """Median over trials of how late the joints generated from one modality come (s, metrics.best_lag)."""
    lags = []
    for trial in trials:
        rec = inference.encode_trial(loaded, trial, inputs=(modality,))
        dt = float(np.median(np.diff(trial.frame_stamp_ns))) / NS
        lags.append(metrics.best_lag(trial.joint_position, rec.joints, dt))
    return float(np.median(lags)) if lags else 0.0


def sliding_means(x: np.ndarray, window: int) -> np.ndarray:
    """(N - window + 1, L) mean of every `window` consecutive rows of x (N, L)."""
    c = np.concatenate([np.zeros((1, x.shape[1])), np.cumsum(x, axis=0, dtype=np.float64)])
    return (c[window:] - c[:-window]) / window


def unit_rows(x: np.ndarray) -> np.ndarray:
    return x / np.maximum(np.linalg.norm(x, axis=1, keepdims=True), 1e-12)


@dataclass
class RetrievalBank:
    """Every training window (at every frame offset): the mean of the LSTM output over it, the whole trial run from
    one modality, and where its recorded joint angles are."""
    keys: np.ndarray            # (W, L) unit vectors
    trial: np.ndarray           # (W,) index into joints
    start: np.ndarray           # (W,) first frame
    joints: List[np.ndarray]    # per training trial (N, J) rad
    window: int

    @classmethod
    def build(cls, loaded: inference.LoadedModel, trials: Sequence[data.Trial], modality: str, window: int,
              stride: int = 1) -> "RetrievalBank":
        keys, ti, st = [], [], []
        for i, t in enumerate(trials):
            if t.n_frames < window:
                continue
            latent = inference.encode_trial(loaded, t, (modality,)).latent
            k = sliding_means(latent, window)[::stride]
            keys.append(k)
            ti += [i] * len(k)
            st += list(range(0, t.n_frames - window + 1, stride))
        if not keys:
            raise ClosedLoopError(f"no training trial of {window} frames or more for retrieval")
        return cls(unit_rows(np.concatenate(keys)), np.array(ti), np.array(st), [t.joint_position for t in trials],
                   window)

    def window_joints(self, b: int) -> np.ndarray:
        i, k = int(self.trial[b]), int(self.start[b])
        return self.joints[i][k:k + self.window]


def retrieval_joints(bank: RetrievalBank, latent: np.ndarray) -> np.ndarray:
    """(N, J) joint angles for a query whose LSTM output (the whole query, one modality) is latent (N, L): for its
    windows every window/2 frames, the recorded joints of the training window nearest by cosine similarity of the
    window means, overlap-added with Hann weights."""
    n, w = latent.shape[0], bank.window
    if n < w:
        raise ClosedLoopError(f"{n} frames, fewer than a retrieval window of {w}")
    hop = max(1, w // 2)
    starts = list(range(0, n - w + 1, hop))
    if starts[-1] != n - w:
        starts.append(n - w)
    keys = unit_rows(sliding_means(latent, w)[starts])
    best = np.argmax(keys @ bank.keys.T, axis=1)
    weight = np.hanning(w + 2)[1:-1]
    total = np.zeros((n, bank.joints[0].shape[1]))
    norm_w = np.zeros(n)
    for s, b in zip(starts, best):
        total[s:s + w] += weight[:, None] * bank.window_joints(int(b))
        norm_w[s:s + w] += weight
    return total / norm_w[:, None]


# ---------------------------------------------------------------- the simulator, in worker processes

@dataclass
class SimJob:
    name: str                       # unique; also the bag's file name
    kind: str                       # trajectory | tab
    trajectory: Optional[Trajectory] = None
    tab_text: str = ""
    keep_bag: bool = False          # else the bag is deleted once read


@dataclass
class SimResult:
    name: str
    ok: bool
    message: str = ""
    hits: Beats = field(default_factory=Beats.empty)  # velocity = impact speed / full-strike speed
    joint_time_s: np.ndarray = field(default_factory=lambda: np.zeros(0))
    joint_position: np.ndarray = field(default_factory=lambda: np.zeros((0, len(ARM_JOINTS))))
    bag: str = ""
    wall_s: float = 0.0


def read_result(name: str, bag: Path, wall_s: float, joint_rate_hz: float = 50.0) -> SimResult:
    """Hits and executed joint angles of a recorded trial, relative to TrialDone.start."""
    s = read_bag(bag, required=TRAJECTORY_TRIAL_TOPICS)
    if s.trial_done is None:
        return SimResult(name, False, f"{bag}: no {TOPIC_TRIAL_DONE}", bag=str(bag), wall_s=wall_s)
    start, end = s.trial_done.start_ns, s.trial_done.end_ns
    h = s.hits
    keep = (h.hit_stamp_ns >= start) & (h.hit_stamp_ns <= end)
    hits = Beats((h.hit_stamp_ns[keep] - start) / NS, h.hit_drum[keep], h.hit_stick[keep],
                 np.minimum(h.hit_speed[keep] / FULL_STRIKE_SPEED, 1.0))
    js = s.joint_states
    cols = js.columns(ARM_JOINTS)
    t = (js.stamp_ns - start) / NS
    grid = np.arange(0.0, (end - start) / NS, 1.0 / joint_rate_hz)
    q = np.stack([np.interp(grid, t, js.position[:, c]) for c in cols], axis=1)
    return SimResult(name, bool(s.trial_done.ok), s.trial_done.message, hits, grid, q, str(bag), wall_s)


def _run_job(worker: Any, job: SimJob, bag_dir: Path) -> SimResult:
    from .trajectory import to_joint_trajectory_msg
    partial = bag_dir / f"{job.name}.bag.partial"
    partial.unlink(missing_ok=True)
    started = time.monotonic()
    if job.kind == "trajectory":
        worker.play_trajectory(to_joint_trajectory_msg(job.trajectory), partial)
    else:
        worker.play(job.tab_text, job.name, partial)
    wall = time.monotonic() - started
    bag = bag_dir / f"{job.name}.bag"
    os.replace(partial, bag)
    try:
        result = read_result(job.name, bag, wall)
    except BagError as err:
        result = SimResult(job.name, False, str(err), bag=str(bag), wall_s=wall)
    if not job.keep_bag:
        bag.unlink(missing_ok=True)
        result.bag = ""
    return result


WORKER_FACTORY = "drum_learning.rosworker:DrumWorker"


def _load_factory(spec: str) -> Any:
    import importlib
    module, _, name = spec.partition(":")
    return getattr(importlib.import_module(module), name)


def _sim_worker(wid: int, jobs: "mp.Queue", results: "mp.Queue", bag_dir: str, log_dir: str, seed: int,
                overrides: Dict[str, Any], factory: str = WORKER_FACTORY) -> None:
    from .rosworker import WorkerError
    worker = _load_factory(factory)(Path(log_dir) / f"worker{wid}", overrides, seed=seed)
    try:
        worker.start()
        results.put(("ready", wid, None))
        while True:
            job = jobs.get()
            if job is None:
                break
            results.put(("start", wid, job.name))
            try:
                results.put(("done", wid, _run_job(worker, job, Path(bag_dir))))
            except WorkerError as err:
                try:
                    worker.check_alive()
                    alive = True
                except WorkerError:
                    alive = False
                results.put(("done", wid, SimResult(job.name, False, f"{'refused' if alive else 'worker'}: {err}")))
                if not alive:
                    break     # a node died: this process (and its rospy) ends, the pool starts a fresh one
    except Exception as err:  # the worker never came up: say why, once
        results.put(("failed", wid, f"{type(err).__name__}: {err}"))
    finally:
        worker.stop()
        results.put(("exit", wid, None))


def run_jobs(jobs: Sequence[SimJob], out_dir: Path, workers: int = 1, seed: int = 0,
             overrides: Optional[Dict[str, Any]] = None, progress: bool = True, retries: int = 1,
             factory: str = WORKER_FACTORY) -> Dict[str, SimResult]:
    """Plays every job on `workers` DrumWorkers, each in its own process (rospy: one master per process).
    A job whose worker died is retried once on a fresh worker; a worker that cannot start fails the run.
    `factory` ("module:Class") makes the workers (a stand-in in the tests)."""
    from tqdm import tqdm

    bag_dir, log_dir = out_dir / "bags", out_dir / "logs"
    bag_dir.mkdir(parents=True, exist_ok=True)
    ctx = mp.get_context("spawn")
    job_q, res_q = ctx.Queue(), ctx.Queue()
    by_name = {j.name: j for j in jobs}
    if len(by_name) != len(jobs):
        raise ValueError("job names must be unique")
    for j in jobs:
        job_q.put(j)
    workers = max(1, min(workers, len(jobs)))
    procs: Dict[int, Any] = {}
    running: Dict[int, Optional[str]] = {}
    attempts = {j.name: 0 for j in jobs}
    results: Dict[str, SimResult] = {}

    def spawn(w: int) -> None:
        procs[w] = ctx.Process(target=_sim_worker, args=(w, job_q, res_q, str(bag_dir), str(log_dir), seed,
                                                          dict(overrides or {}), factory), daemon=True)
        procs[w].start()
        running[w] = None

    for w in range(workers):
        spawn(w)
    failures: List[str] = []
    with tqdm(total=len(jobs), desc="closed-loop trials", unit="trial", disable=not progress,
              dynamic_ncols=True) as bar:
        while len(results) < len(jobs):
            try:
                kind, w, payload = res_q.get(timeout=1.0)
            except queue.Empty:
                for w, p in list(procs.items()):
                    if not p.is_alive() and w in running:
                        lost = running.pop(w)
                        if lost is not None and lost not in results:
                            _requeue(lost, by_name, attempts, retries, job_q, results, bar, "worker died")
                        if len(results) < len(jobs) and not failures:
                            spawn(w)
                if failures and not any(p.is_alive() for p in procs.values()):
                    break
                continue
            if kind == "start":
                running[w] = payload
            elif kind == "done":
                running[w] = None
                if not payload.ok and payload.message.startswith("worker:") and attempts[payload.name] < retries:
                    _requeue(payload.name, by_name, attempts, retries, job_q, results, bar, payload.message)
                else:
                    results[payload.name] = payload
                    bar.update()
            elif kind == "failed":
                failures.append(f"worker {w}: {payload}")
            elif kind == "exit":
                procs[w].join()
                lost = running.pop(w, None)
                if lost is not None and lost not in results:
                    _requeue(lost, by_name, attempts, retries, job_q, results, bar, "worker exited")
                if failures:
                    if not any(p.is_alive() for p in procs.values()):
                        break
                elif len(results) < len(jobs):
                    spawn(w)
    for _ in procs:
        job_q.put(None)
    for p in procs.values():
        p.join(timeout=30)
        if p.is_alive():
            p.terminate()
    if failures and len(results) < len(jobs):
        raise ClosedLoopError("the simulator workers could not start: " + "; ".join(failures) +
                              f" (logs in {log_dir})")
    return results


def _requeue(name: str, by_name: Mapping[str, SimJob], attempts: Dict[str, int], retries: int, job_q: Any,
             results: Dict[str, SimResult], bar: Any, why: str) -> None:
    if attempts[name] < retries:
        attempts[name] += 1
        job_q.put(by_name[name])
    else:
        results[name] = SimResult(name, False, why)
        bar.update()


def limits_ok(traj: Trajectory, desc: Description) -> List[str]:
    from .trajectory import check_trajectory
    return check_trajectory(traj, desc.limits)


def events_of(beats: Beats) -> List[Any]:
    """Decoded beats as the stroke library's events (the decoder's confidence decides between two too close)."""
    from .motion.stroke_library import Event
    return [Event(float(t), str(d), float(v), float(c))
            for t, d, v, c in zip(beats.time_s, beats.drum, beats.velocity, beats.priority())]


def learned_trajectory(time_s: np.ndarray, joints: np.ndarray, joint_names: Sequence[str], limits: JointLimits,
                       duration_s: float) -> Trajectory:
    """A learned motion through CONVERSION, resampled at its rate when it comes at another."""
    return _lasting(joints, time_s, joint_names, limits, CONVERSION, duration_s)


def library_motion(tactile: np.ndarray, time_s: np.ndarray, drums: Sequence[str], library: Any,
                   params: DecoderParams, limits: JointLimits, duration_s: float) -> Tuple[Beats, Trajectory]:
    """Learned motion from a tactile output (N, 2D) at frame times: its decoded beats, played by the stroke library
    (motion.stroke_library) and put through CONVERSION; nothing of the planner runs."""
    decoded = beats_from_tactile(tactile, time_s, drums, library.stick_of, params)
    t, q = library.generate(events_of(decoded), duration_s)
    return decoded, learned_trajectory(t, q, library.joint_names, limits, duration_s)


def motion_to_trajectory(joints: np.ndarray, t: np.ndarray, joint_names: Sequence[str], desc: Description,
                         options: TrajectoryOptions, duration_s: float) -> Trajectory:
    """Generated joint angles into a trajectory that lasts the trial (the last pose is held to duration_s)."""
    return _lasting(joints, t, joint_names, desc.limits, options, duration_s)


def _lasting(joints: np.ndarray, t: np.ndarray, joint_names: Sequence[str], limits: JointLimits,
             options: TrajectoryOptions, duration_s: float) -> Trajectory:
    if t[-1] < duration_s - 1e-9:     # the last pose is held to the end of the trial
        extra = np.arange(t[-1] + (t[1] - t[0]), duration_s + 1e-9, t[1] - t[0])
        t = np.concatenate([t, extra])
        joints = np.concatenate([joints, np.repeat(joints[-1:], extra.size, axis=0)])
    return make_trajectory(t, joints, limits, options, joint_names)
