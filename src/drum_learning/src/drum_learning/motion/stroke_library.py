"""A contact-aligned stroke model learned from recordings: per-stick events (drum, time, loudness) into joint angles.

    library = StrokeLibrary.fit(training_trials)            # their commands and hits, nothing else
    time_s, joints = library.generate(events, duration_s)   # (N,), (N, J) every library.period_s
    library.save(path); StrokeLibrary.load(path)

What it learns, per stick, from each training trial's commanded joint angles (`Trial.command_position`) and the
hits its stick struck (`Trial.hit_*`; loudness = impact speed / full-strike speed):
- every stroke between two consecutive hits of a stick: the stick's joint angles from one hit to the next, with
  the pair of drums, the interval and both loudnesses as its key;
- every lead-in (trial start to the stick's first hit) and every tail (its last hit to the trial end);
- the stick of each drum (the one that struck it) and, per pair of drums, the shortest interval it ever saw;
- the stick's pose at rest (where its commands start).

Generating a stick's motion for desired events: events closer than the library's shortest interval for their
pair of drums are thinned (the less confident goes), each interval between consecutive events is played by the
recorded stroke nearest in (log interval, loudness before, loudness after) among those of the same pair of drums
(else of any pair ending on the same drum), uniformly time-warped to the desired interval, and its ends moved
smoothly onto the poses its neighbours meet there (so that consecutive strokes join where the hit is). Nothing of
the planner is called: the motion is made of what the recordings show, at their rate.
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..data.trials import FULL_STRIKE_SPEED, STICKS
from .trajectory import smoothstep

LOG_INTERVAL_SCALE = 0.05  # nearest stroke: a 5% longer interval weighs as much as ...
LOUDNESS_SCALE = 0.3  # ... 0.3 of loudness (a mark apart) of either hit
THINNING_MARGIN = 0.9  # events closer than this share of the shortest recorded interval are thinned
LIBRARY_FORMAT = 1


class StrokeLibraryError(ValueError):
    """No recording to learn from, or a library file that cannot be used: the message says which."""


@dataclass
class Event:
    """One desired hit of a stick."""

    time_s: float
    drum: str
    loudness: float = 0.7  # 0..1
    confidence: float = 1.0  # what decides between two events too close to play both


@dataclass
class Strokes:
    """Recorded pieces of one kind (strokes, lead-ins or tails) of one stick, each resampled at the library rate."""

    key_from: list[str] = field(default_factory=list)  # drum of the hit it starts at ("" for a lead-in)
    key_to: list[str] = field(default_factory=list)  # drum of the hit it ends at ("" for a tail)
    interval_s: list[float] = field(default_factory=list)
    loudness_from: list[float] = field(default_factory=list)
    loudness_to: list[float] = field(default_factory=list)
    samples: list[np.ndarray] = field(default_factory=list)  # (round(interval / period) + 1, J_stick)

    def add(
        self, drum_from: str, drum_to: str, interval: float, loud_from: float, loud_to: float, q: np.ndarray
    ) -> None:
        self.key_from.append(drum_from)
        self.key_to.append(drum_to)
        self.interval_s.append(float(interval))
        self.loudness_from.append(float(loud_from))
        self.loudness_to.append(float(loud_to))
        self.samples.append(np.asarray(q, np.float64))

    def __len__(self) -> int:
        return len(self.samples)

    def nearest(self, drum_from: str, drum_to: str, interval: float, loud_from: float, loud_to: float) -> int:
        """Index of the recorded piece nearest to the desired one: same drums if any, else the same drum it ends
        at (or starts at, for a tail), else any; then by interval and loudness."""
        n = len(self)
        if not n:
            raise StrokeLibraryError("no recorded stroke to choose from")
        frm, to = np.array(self.key_from), np.array(self.key_to)
        for mask in (
            (frm == drum_from) & (to == drum_to),
            to == drum_to if drum_to else frm == drum_from,
            np.ones(n, bool),
        ):
            if mask.any():
                break
        idx = np.flatnonzero(mask)
        cost = (
            np.abs(np.log(np.array(self.interval_s)[idx] / max(interval, 1e-3))) / LOG_INTERVAL_SCALE
            + np.abs(np.array(self.loudness_from)[idx] - loud_from) / LOUDNESS_SCALE
            + np.abs(np.array(self.loudness_to)[idx] - loud_to) / LOUDNESS_SCALE
        )
        return int(idx[np.argmin(cost)])

    def to_arrays(self, prefix: str) -> dict[str, np.ndarray]:
        lengths = np.array([len(s) for s in self.samples], np.int64)
        width = self.samples[0].shape[1] if self.samples else 0
        return {
            f"{prefix}_from": np.array(self.key_from, dtype=str),
            f"{prefix}_to": np.array(self.key_to, dtype=str),
            f"{prefix}_interval": np.array(self.interval_s),
            f"{prefix}_loud_from": np.array(self.loudness_from),
            f"{prefix}_loud_to": np.array(self.loudness_to),
            f"{prefix}_lengths": lengths,
            f"{prefix}_samples": np.concatenate(self.samples) if self.samples else np.zeros((0, width)),
        }

    @classmethod
    def from_arrays(cls, z: dict[str, np.ndarray], prefix: str) -> Strokes:
        bounds = np.concatenate([[0], np.cumsum(z[f"{prefix}_lengths"])])
        samples = z[f"{prefix}_samples"]
        return cls(
            z[f"{prefix}_from"].tolist(),
            z[f"{prefix}_to"].tolist(),
            z[f"{prefix}_interval"].tolist(),
            z[f"{prefix}_loud_from"].tolist(),
            z[f"{prefix}_loud_to"].tolist(),
            [samples[a:b] for a, b in zip(bounds[:-1], bounds[1:])],
        )


@dataclass
class StickModel:
    joints: list[int]  # columns of this stick's joints in the library's joint order
    rest: np.ndarray  # (J_stick,)
    strokes: Strokes = field(default_factory=Strokes)
    lead_ins: Strokes = field(default_factory=Strokes)
    tails: Strokes = field(default_factory=Strokes)
    shortest_s: dict[str, float] = field(default_factory=dict)  # "A>B" -> the shortest interval recorded


def warp(q: np.ndarray, length: int) -> np.ndarray:
    """q (P, J) uniformly time-warped to `length` samples, ends kept."""
    if length == len(q):
        return q.copy()
    u_from = np.linspace(0.0, 1.0, len(q))
    u_to = np.linspace(0.0, 1.0, max(length, 2))
    return np.stack([np.interp(u_to, u_from, q[:, j]) for j in range(q.shape[1])], axis=1)


def thin(events: Sequence[Event], shortest_s: dict[str, float]) -> list[Event]:
    """Events of one stick in time order, the less confident of any two closer than THINNING_MARGIN of the
    shortest interval recorded between their drums (or between any two drums, if that pair was never recorded)
    left out."""
    floor = min(shortest_s.values()) if shortest_s else 0.0
    kept = sorted(events, key=lambda e: e.time_s)
    while True:
        too_close = [
            k
            for k in range(len(kept) - 1)
            if kept[k + 1].time_s - kept[k].time_s
            < THINNING_MARGIN * shortest_s.get(f"{kept[k].drum}>{kept[k + 1].drum}", floor)
        ]
        if not too_close:
            return kept
        k = too_close[0]
        kept.pop(k if kept[k].confidence < kept[k + 1].confidence else k + 1)


@dataclass
class StrokeLibrary:
    joint_names: tuple[str, ...]
    period_s: float
    stick_of: dict[str, str]  # drum -> the stick that struck it in the recordings
    sticks: dict[str, StickModel]

    # ------------------------------------------------------------ learning

    @classmethod
    def fit(cls, trials: Sequence, period_s: float = 0.005, progress: bool = False) -> StrokeLibrary:
        """From trials (data.trials.Trial) with commands: every stroke, lead-in and tail of each stick."""
        from tqdm import tqdm

        usable = [t for t in trials if t.command_position.size]
        if not usable:
            raise StrokeLibraryError(f"none of {len(trials)} trial(s) has a recorded trajectory command")
        names = tuple(usable[0].joints)
        sticks = {s: StickModel([i for i, n in enumerate(names) if n.startswith(s + "_")], np.zeros(0)) for s in STICKS}
        rests: dict[str, list[np.ndarray]] = {s: [] for s in STICKS}
        votes: dict[str, dict[str, int]] = {}
        for trial in tqdm(usable, desc="stroke library", unit="trial", disable=not progress, dynamic_ncols=True):
            if tuple(trial.joints) != names:
                raise StrokeLibraryError(f"{trial.bag}: joints {trial.joints}, the library has {names}")
            q = trial.command_position
            n = len(q)
            hit_t = (trial.hit_stamp_ns - trial.trial_start_ns) / 1e9
            for side_index, side in enumerate(STICKS):
                model = sticks[side]
                qs = q[:, model.joints]
                rests[side].append(qs[0])
                own = np.flatnonzero(trial.hit_stick == side_index)
                own = own[np.argsort(hit_t[own])]
                drums = [trial.drums[trial.hit_drum[i]] for i in own]
                for d in drums:
                    votes.setdefault(d, {}).setdefault(side, 0)
                    votes[d][side] += 1
                loud = np.minimum(trial.hit_speed[own] / FULL_STRIKE_SPEED, 1.0)
                k = np.clip(np.round(hit_t[own] / period_s).astype(int), 0, n - 1)
                if not own.size:
                    continue
                model.lead_ins.add("", drums[0], hit_t[own[0]], 0.0, loud[0], qs[: k[0] + 1])
                model.tails.add(drums[-1], "", (n - 1 - k[-1]) * period_s, loud[-1], 0.0, qs[k[-1] :])
                for a in range(len(own) - 1):
                    interval = (k[a + 1] - k[a]) * period_s
                    if interval <= 0:
                        continue
                    model.strokes.add(drums[a], drums[a + 1], interval, loud[a], loud[a + 1], qs[k[a] : k[a + 1] + 1])
                    pair = f"{drums[a]}>{drums[a + 1]}"
                    model.shortest_s[pair] = min(model.shortest_s.get(pair, np.inf), interval)
        for side in STICKS:
            sticks[side].rest = np.mean(rests[side], axis=0)
        stick_of = {d: max(v, key=v.get) for d, v in votes.items()}
        return cls(names, period_s, stick_of, sticks)

    # ------------------------------------------------------------ generating

    def generate(self, events: Sequence[Event], duration_s: float) -> tuple[np.ndarray, np.ndarray]:
        """Joint angles (N, J) every period_s from 0 to duration_s that strike the events (each on the stick the
        library learned for its drum; events on a drum it never saw are left out)."""
        n = int(round(duration_s / self.period_s)) + 1
        q = np.zeros((n, len(self.joint_names)))
        for side, model in self.sticks.items():
            own = [e for e in events if self.stick_of.get(e.drum) == side and 0.0 < e.time_s < duration_s]
            q[:, model.joints] = self._stick_motion(model, thin(own, model.shortest_s), n)
        return np.arange(n) * self.period_s, q

    def _stick_motion(self, model: StickModel, events: Sequence[Event], n: int) -> np.ndarray:
        if not events:
            return np.repeat(model.rest[None], n, axis=0)
        k = [min(n - 1, max(1, int(round(e.time_s / self.period_s)))) for e in events]
        pieces: list[tuple[int, np.ndarray]] = []  # (first sample, joint angles) in time order
        first = model.lead_ins.nearest("", events[0].drum, events[0].time_s, 0.0, events[0].loudness)
        lead = model.lead_ins.samples[first]
        if len(lead) <= k[0] + 1:  # a later first hit: at rest until the recorded lead-in begins
            lead = np.concatenate([np.repeat(lead[:1], k[0] + 1 - len(lead), axis=0), lead])
        pieces.append((0, warp(lead, k[0] + 1)))
        for a in range(len(events) - 1):
            pieces.append((k[a], self._stroke(model, events[a], events[a + 1], k[a + 1] - k[a] + 1)))
        last = model.tails.nearest(events[-1].drum, "", (n - 1 - k[-1]) * self.period_s, events[-1].loudness, 0.0)
        tail = model.tails.samples[last]
        if len(tail) < n - k[-1]:  # a longer rest after the last hit: held at the recorded tail's end
            tail = np.concatenate([tail, np.repeat(tail[-1:], n - k[-1] - len(tail), axis=0)])
        pieces.append((k[-1], warp(tail, n - k[-1])))
        return join(pieces, n)

    def _stroke(self, model: StickModel, e: Event, f: Event, length: int) -> np.ndarray:
        """The stick's joint angles from event e to event f (`length` samples, both hits included): the nearest
        recorded stroke between the same drums, time-warped; where the recordings hold no such stroke, or none
        nearly as long, the stick's recorded way back to rest after e and its recorded lead-in to f, at their own
        pace with a rest between, when there is time for both."""
        interval = (length - 1) * self.period_s
        same = [
            i
            for i in range(len(model.strokes))
            if model.strokes.key_from[i] == e.drum and model.strokes.key_to[i] == f.drum
        ]
        if not same or interval > 1.1 * max(model.strokes.interval_s[i] for i in same):
            via = self._via_rest(model, e, f, length)
            if via is not None:
                return via
        i = model.strokes.nearest(e.drum, f.drum, interval, e.loudness, f.loudness)
        return warp(model.strokes.samples[i], length)

    def _via_rest(self, model: StickModel, e: Event, f: Event, length: int) -> np.ndarray | None:
        tails = [i for i in range(len(model.tails)) if model.tails.key_from[i] == e.drum]
        leads = [i for i in range(len(model.lead_ins)) if model.lead_ins.key_to[i] == f.drum]
        if not tails or not leads:
            return None
        interval = (length - 1) * self.period_s
        back = moving_part(model.tails.samples[model.tails.nearest(e.drum, "", interval, e.loudness, 0.0)], True)
        there = moving_part(
            model.lead_ins.samples[model.lead_ins.nearest("", f.drum, interval, 0.0, f.loudness)], False
        )
        rest = length - len(back) - len(there)
        if rest < 0:
            return None
        hold = 0.5 * (back[-1] + there[0])
        return np.concatenate([back, np.repeat(hold[None], rest, axis=0), there])

    # ------------------------------------------------------------ files

    def save(self, path: Path) -> None:
        """One .npz, written as path.partial and renamed."""
        arrays: dict[str, np.ndarray] = {}
        meta = {
            "format": LIBRARY_FORMAT,
            "joint_names": list(self.joint_names),
            "period_s": self.period_s,
            "stick_of": self.stick_of,
            "sticks": {},
        }
        for side, m in self.sticks.items():
            meta["sticks"][side] = {"joints": m.joints, "rest": m.rest.tolist(), "shortest_s": m.shortest_s}
            for kind in ("strokes", "lead_ins", "tails"):
                arrays.update(getattr(m, kind).to_arrays(f"{side}_{kind}"))
        path = Path(path)
        partial = path.with_name(path.name + ".partial")
        path.parent.mkdir(parents=True, exist_ok=True)
        with open(partial, "wb") as f:
            np.savez(f, meta_json=np.array(json.dumps(meta)), **arrays)
        os.replace(partial, path)

    @classmethod
    def load(cls, path: Path) -> StrokeLibrary:
        try:
            with np.load(path, allow_pickle=False) as z:
                meta = json.loads(str(z["meta_json"]))
                if meta.get("format") != LIBRARY_FORMAT:
                    raise StrokeLibraryError(f"{path}: library format {meta.get('format')}, not {LIBRARY_FORMAT}")
                arrays = {k: z[k] for k in z.files}
        except (OSError, ValueError, KeyError) as err:
            raise StrokeLibraryError(f"{path}: not a stroke library ({err})") from None
        sticks = {}
        for side, m in meta["sticks"].items():
            sticks[side] = StickModel(
                list(m["joints"]),
                np.array(m["rest"]),
                *(Strokes.from_arrays(arrays, f"{side}_{kind}") for kind in ("strokes", "lead_ins", "tails")),
                shortest_s={k: float(v) for k, v in m["shortest_s"].items()},
            )
        return cls(tuple(meta["joint_names"]), float(meta["period_s"]), dict(meta["stick_of"]), sticks)


def moving_part(q: np.ndarray, ends_at_rest: bool, tolerance_rad: float = 1e-4) -> np.ndarray:
    """A tail up to where it comes to rest (ends_at_rest), or a lead-in from where it leaves rest."""
    if ends_at_rest:
        moving = np.flatnonzero(np.abs(q - q[-1]).max(axis=1) > tolerance_rad)
        return q[: moving[-1] + 2] if moving.size else q[:1]
    moving = np.flatnonzero(np.abs(q - q[0]).max(axis=1) > tolerance_rad)
    return q[max(0, moving[0] - 1) :] if moving.size else q[-1:]


def join(pieces: Sequence[tuple[int, np.ndarray]], n: int) -> np.ndarray:
    """Consecutive pieces that share their end samples (piece i ends where piece i+1 starts) as one (n, J) motion:
    at each joint the pose is the mean of the two pieces' ends there, and each piece is moved onto the poses at
    its two ends by a smoothstep-weighted correction (nothing is moved where the pieces already agree)."""
    meet = [pieces[0][1][0]] + [0.5 * (a[1][-1] + b[1][0]) for a, b in zip(pieces, pieces[1:])] + [pieces[-1][1][-1]]
    out = np.zeros((n, pieces[0][1].shape[1]))
    for i, (start, q) in enumerate(pieces):
        w = smoothstep(np.linspace(0.0, 1.0, len(q)))[:, None]
        moved = q + (1 - w) * (meet[i] - q[0]) + w * (meet[i + 1] - q[-1])
        out[start : start + len(q)] = moved
    return out
