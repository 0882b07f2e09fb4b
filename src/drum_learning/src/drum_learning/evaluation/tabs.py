"""Beats and tabs: a trial's beats (`Beats`), tabs written from beats and kept within drum_motion's stroke limits
until its planner accepts them, and the workspace tools the closed loop runs (drum_tab, synth_score)."""

from __future__ import annotations

import math
import re
import subprocess
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from ..data.random_tabs import stroke_limits
from ..data.trials import FULL_STRIKE_SPEED, STICKS, Trial
from ..io.bagreader import NS
from ..ros.rosworker import find_executable

TAB_TEMPO, TAB_GRID = 400, 30  # 5 ms cells: the finest the tab format allows in round numbers
NODES = (
    (
        "drum_recording",
        "trial_pipeline",
    ),  # which loads the simulator's, the recorder's, the planner's, the synth's nodelets
    ("drum_sim_ode", "drum_sim"),
    ("drum_recording", "trial_recorder"),
    ("drum_motion", "drum_planner"),
    ("drum_motion", "drum_tab"),
    ("drum_audio", "drum_synth"),
    ("drum_audio", "synth_score"),
)


class Mark(NamedTuple):
    velocity: float  # drum_motion's velocityOf(mark)
    letter: str  # in a tab
    name: str  # in stroke_limits.yaml


MARKS = (Mark(0.3, "g", "ghost"), Mark(0.7, "x", "normal"), Mark(1.0, "X", "accent"))


def nearest_mark(velocity: float) -> Mark:
    return min(MARKS, key=lambda m: abs(m.velocity - velocity))


class ClosedLoopError(RuntimeError):
    """A tool that failed, a tab without beats, a trial that did not finish: the message says which."""


# ---------------------------------------------------------------- the nodes and tools


def missing_nodes(nodes: Sequence[tuple[str, str]] = NODES) -> list[str]:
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
    drum: np.ndarray  # str
    stick: np.ndarray  # str
    velocity: np.ndarray  # 0..1
    confidence: np.ndarray | None = None  # how sure a decoder is of each beat (None: as sure of all)

    def __len__(self) -> int:
        return int(self.time_s.size)

    def priority(self) -> np.ndarray:
        """What decides between two beats that cannot both be played: the decoder's confidence, else loudness."""
        return self.confidence if self.confidence is not None else self.velocity

    def subset(self, keep: np.ndarray) -> Beats:
        return Beats(
            self.time_s[keep],
            self.drum[keep],
            self.stick[keep],
            self.velocity[keep],
            None if self.confidence is None else self.confidence[keep],
        )

    @classmethod
    def empty(cls) -> Beats:
        return cls(np.zeros(0), np.zeros(0, dtype=str), np.zeros(0, dtype=str), np.zeros(0))

    @classmethod
    def from_rows(cls, rows: Iterable[tuple[float, ...]]) -> Beats:
        """Rows (time, drum, stick, velocity) or (time, drum, stick, velocity, confidence)."""
        rows = sorted(rows, key=lambda r: r[0])
        if not rows:
            return cls.empty()
        columns = list(zip(*rows))
        confidence = np.array(columns[4], np.float64) if len(columns) > 4 else None
        return cls(
            np.array(columns[0], np.float64),
            np.array(columns[1], dtype=str),
            np.array(columns[2], dtype=str),
            np.array(columns[3], np.float64),
            confidence,
        )

    @classmethod
    def from_csv(cls, text: str, source: str = "beats") -> Beats:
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
    def from_trial(cls, trial: Trial) -> Beats:
        """The beats a recorded trial's planner was asked to play (its Score)."""
        return cls(
            (trial.beat_stamp_ns - trial.trial_start_ns) / NS,
            np.array([trial.drums[i] for i in trial.beat_drum], dtype=str),
            np.array([STICKS[i] for i in trial.beat_stick], dtype=str),
            trial.beat_velocity.astype(np.float64),
        )

    @classmethod
    def hits_of_trial(cls, trial: Trial) -> Beats:
        """What a recorded trial struck (speeds as loudness)."""
        return cls(
            (trial.hit_stamp_ns - trial.trial_start_ns) / NS,
            np.array([trial.drums[i] for i in trial.hit_drum], dtype=str),
            np.array([STICKS[i] for i in trial.hit_stick], dtype=str),
            np.minimum(trial.hit_speed / FULL_STRIKE_SPEED, 1.0),
        )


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
    rows: dict[str, list[str]] = {}
    loud: dict[tuple[str, int], float] = {}
    for c, d, v in zip(cells, beats.drum, beats.velocity):
        row = rows.setdefault(str(d), ["-"] * n)
        if v >= loud.get((str(d), c), -1.0):
            row[c] = nearest_mark(float(v)).letter
            loud[(str(d), c)] = float(v)
    lines = [
        f"# written by drum_learning.evaluation.tabs from {len(beats)} beats, {cell_s * 1e3:g} ms cells",
        f"title: {title}",
        f"tempo: {tempo:g}",
        f"grid: {grid}",
        f"lead_in: {lead_in:.4f}",
        "",
    ]
    for d in sorted(rows):
        cells_text = "".join(rows[d])
        bars = [cells_text[i : i + 4 * grid] for i in range(0, n, 4 * grid)]
        lines.append(f"{d}|" + "|".join(bars) + "|")
    return "\n".join(lines) + "\n"


def prune_beats(beats: Beats, min_interval_s: float) -> Beats:
    """Keeps, per stick, beats at least min_interval_s apart (the louder of two closer ones), so that the planner
    can play them."""
    keep = np.zeros(len(beats), dtype=bool)
    for stick in set(beats.stick.tolist()):
        idx = [int(i) for i in np.flatnonzero(beats.stick == stick)]
        chosen: list[int] = []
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
    kept: dict[str, list[int]] = {}
    for i in sorted(range(len(beats)), key=lambda i: -beats.priority()[i]):
        own = kept.setdefault(str(beats.stick[i]), [])
        before = [j for j in own if beats.time_s[j] <= beats.time_s[i]]
        after = [j for j in own if beats.time_s[j] > beats.time_s[i]]
        neighbours = ([max(before, key=lambda j: beats.time_s[j])] if before else []) + (
            [min(after, key=lambda j: beats.time_s[j])] if after else []
        )
        if not before and not limits.first_ok(str(beats.drum[i]), float(beats.time_s[i])):
            continue
        for mark in [m for m in MARKS if m.velocity <= marks[i].velocity][::-1]:  # its own loudness, then softer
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


REFUSED_BEAT = re.compile(r"beat \d+, (\w+) at (-?[0-9.]+) s, (\w+) stick")  # drum_tab check's message


def playable_tab(
    beats: Beats, title: str, duration_s: float, path: Path, max_refusals: int = 8
) -> tuple[str | None, str]:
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


def read_wav(path: Path) -> tuple[np.ndarray, int]:
    import soundfile as sf

    try:
        samples, rate = sf.read(str(path), dtype="float32", always_2d=True)
    except RuntimeError as err:
        raise ClosedLoopError(f"{path}: not a readable WAV file ({err})") from None
    return samples.mean(axis=1), int(rate)


def synth_score(tab: Path, wav: Path) -> tuple[np.ndarray, int]:
    """The tab's ideal audio without noise, rendered by drum_audio from its score (sample 0 = the trial start)."""
    wav.parent.mkdir(parents=True, exist_ok=True)
    run_tool("drum_audio", "synth_score", [str(tab), str(wav), "--noise", "0"])
    return read_wav(wav)
