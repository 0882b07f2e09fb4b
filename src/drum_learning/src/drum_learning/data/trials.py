"""Trials as per-frame arrays sampled at the camera frame rate, cached as .npz, split by tab, windowed for torch.

Frame k of a trial is the camera image stamped t_k. It owns the span [b_k, b_k+1) of sim time whose bounds lie
half-way between consecutive frame stamps (so the nearest frame owns each instant), clipped to the trial
[start, end] (the Score's stamp to TrialDone.end). Audio sample n belongs to frame k when b_k <= n / rate < b_k+1,
a hit when b_k <= stamp < b_k+1: the spans tile the trial, so the audio spans add up to the trial's stream.
Joint angles are linearly interpolated at t_k.

Cached arrays of a trial (`Trial`; N frames, S image size, M mels, C columns per frame, J joints, D drums,
H hits, B beats, L samples; times in ns of sim time, sample indices counted from sim time 0):
    image (N,S,S,3) uint8 RGB | frame_stamp_ns (N,) | frame_bound_ns (N+1,)
    audio_logmel (N,M,C) float32 dB | audio_samples (L,) float32 | audio_sample_bound (N+1,) int64
    joint_position (N,J) float64 rad | contact_count (N,D) int32 | impact_speed (N,D) float32 max m/s
    command_position (K,J) float64 rad: the joint trajectory the simulator was sent (/drum_sim/joint_trajectory,
        linearly interpolated between its points) every COMMAND_PERIOD_S from the trial start; (0,J) if none
    hit_stamp_ns, hit_frame, hit_drum (index into drums), hit_stick (0 left, 1 right), hit_speed (H,),
        hit_position (H,3)
    beat_stamp_ns, beat_drum, beat_stick, beat_velocity (B,) | drums (D,) str | joints (J,) str
    meta_json: title, bag, key, sample_rate, trial start/end, feature config, cache format
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import json
import logging
import os
import sys
from collections.abc import Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..config import FeatureConfig, to_dict
from ..io import bagreader
from ..io.bagreader import NS, BagError, TrialStreams
from . import features as feat

log = logging.getLogger(__name__)

CACHE_FORMAT = 2
COMMAND_PERIOD_S = 0.005  # the planner's own sample period: its points are at most this far apart
STICKS = ("left", "right")
FULL_STRIKE_SPEED = 0.4  # m/s, drum_motion::kFullStrikeSpeed (an accent): a hit's loudness is its speed over this


# ---------------------------------------------------------------- the trial


@dataclass
class Trial:
    key: str
    bag: str
    title: str
    sample_rate: int
    trial_start_ns: int
    trial_end_ns: int
    drums: tuple[str, ...]
    joints: tuple[str, ...]
    features: FeatureConfig
    image: np.ndarray
    frame_stamp_ns: np.ndarray
    frame_bound_ns: np.ndarray
    audio_logmel: np.ndarray
    audio_samples: np.ndarray
    audio_sample_bound: np.ndarray
    joint_position: np.ndarray
    command_position: np.ndarray
    contact_count: np.ndarray
    impact_speed: np.ndarray
    hit_stamp_ns: np.ndarray
    hit_frame: np.ndarray
    hit_drum: np.ndarray
    hit_stick: np.ndarray
    hit_speed: np.ndarray
    hit_position: np.ndarray
    beat_stamp_ns: np.ndarray
    beat_drum: np.ndarray
    beat_stick: np.ndarray
    beat_velocity: np.ndarray

    ARRAYS = (
        "image",
        "frame_stamp_ns",
        "frame_bound_ns",
        "audio_logmel",
        "audio_samples",
        "audio_sample_bound",
        "joint_position",
        "command_position",
        "contact_count",
        "impact_speed",
        "hit_stamp_ns",
        "hit_frame",
        "hit_drum",
        "hit_stick",
        "hit_speed",
        "hit_position",
        "beat_stamp_ns",
        "beat_drum",
        "beat_stick",
        "beat_velocity",
    )

    @property
    def n_frames(self) -> int:
        return int(self.frame_stamp_ns.size)

    def audio_of_frame(self, k: int) -> np.ndarray:
        lo, hi = self.audio_sample_bound[k : k + 2] - self.audio_sample_bound[0]
        return self.audio_samples[lo:hi]

    def tactile(self) -> np.ndarray:
        """(N, 2D) float32: a contact event per drum (0/1), then its impact speed (m/s, 0 without contact)."""
        return np.concatenate([np.minimum(self.contact_count, 1), self.impact_speed], axis=1).astype(np.float32)

    def save(self, path: Path) -> None:
        """Writes path.partial, then renames it: a cache entry is whole or absent."""
        meta = {
            "format": CACHE_FORMAT,
            "key": self.key,
            "bag": self.bag,
            "title": self.title,
            "sample_rate": self.sample_rate,
            "trial_start_ns": self.trial_start_ns,
            "trial_end_ns": self.trial_end_ns,
            "features": to_dict(self.features),
        }
        arrays = {name: getattr(self, name) for name in self.ARRAYS}
        partial = path.with_name(path.name + ".partial")
        path.parent.mkdir(parents=True, exist_ok=True)
        with open(partial, "wb") as f:
            np.savez(
                f,
                meta_json=np.array(json.dumps(meta)),
                drums=np.array(self.drums, dtype=str),
                joints=np.array(self.joints, dtype=str),
                **arrays,
            )
        os.replace(partial, path)

    @classmethod
    def load(cls, path: Path) -> Trial:
        from ..config import from_dict

        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(str(z["meta_json"]))
            if meta.get("format") != CACHE_FORMAT:
                raise ValueError(f"cache format {meta.get('format')} is not {CACHE_FORMAT}")
            arrays = {name: z[name] for name in cls.ARRAYS}
            drums, joints = tuple(z["drums"].tolist()), tuple(z["joints"].tolist())
        return cls(
            key=meta["key"],
            bag=meta["bag"],
            title=meta["title"],
            sample_rate=int(meta["sample_rate"]),
            trial_start_ns=int(meta["trial_start_ns"]),
            trial_end_ns=int(meta["trial_end_ns"]),
            drums=drums,
            joints=joints,
            features=from_dict(FeatureConfig, meta["features"]),
            **arrays,
        )


# ---------------------------------------------------------------- from streams to a trial


def frame_bounds(stamps: np.ndarray, lo: int, hi: int) -> np.ndarray:
    """(N+1,) bounds half-way between frame stamps, the outer ones half a period out, all clipped to [lo, hi]."""
    if stamps.size < 2:
        raise ValueError("a trial needs at least 2 frames")
    mid = stamps[:-1] + (stamps[1:] - stamps[:-1]) // 2
    first = stamps[0] - (stamps[1] - stamps[0]) // 2
    last = stamps[-1] + (stamps[-1] - stamps[-2]) // 2
    return np.clip(np.concatenate([[first], mid, [last]]), lo, hi).astype(np.int64)


def ns_to_sample(ns: np.ndarray, sample_rate: int) -> np.ndarray:
    """Index of the first sample at or after each time (exact integer arithmetic)."""
    return -((-np.asarray(ns, dtype=np.int64) * sample_rate) // NS)


def resize_frames(frames: np.ndarray, size: int) -> np.ndarray:
    """(N,H,W,3) uint8 to (N,size,size,3): area averaging when shrinking, bilinear when growing."""
    if frames.shape[1:3] == (size, size):
        return frames
    import torch
    import torch.nn.functional as F

    x = torch.from_numpy(np.ascontiguousarray(frames)).permute(0, 3, 1, 2).float()
    shrink = frames.shape[1] >= size and frames.shape[2] >= size
    y = (
        F.interpolate(x, size=(size, size), mode="area")
        if shrink
        else F.interpolate(x, size=(size, size), mode="bilinear", align_corners=False)
    )
    return y.round().clamp(0, 255).to(torch.uint8).permute(0, 2, 3, 1).contiguous().numpy()


def _codes(path: Path, values: np.ndarray, known: Sequence[str], what: str) -> np.ndarray:
    index = {c: i for i, c in enumerate(known)}
    unknown = sorted(set(values.tolist()) - set(index))
    if unknown:
        raise BagError(path, f"{what} {unknown} not among {list(known)}")
    return np.array([index[v] for v in values.tolist()], dtype=np.int16)


def make_trial(s: TrialStreams, fc: FeatureConfig, key: str = "") -> Trial:
    """Per-frame arrays of a checked trial (io.bagreader.read_trial_bag)."""
    start, end = s.trial_interval_ns()
    a, js, h = s.audio, s.joint_states, s.hits
    audio_start = -((-a.start_sample * NS) // a.sample_rate)  # first instant with a sample at or before it
    audio_end = (a.end_sample * NS) // a.sample_rate
    lo = max(start, int(h.start_ns[0]), audio_start)
    hi = min(end, int(h.end_ns[-1]), audio_end)
    in_trial = (s.images.stamp_ns >= start) & (s.images.stamp_ns <= end)
    stamps = s.images.stamp_ns[in_trial]
    if stamps.size < 2:
        raise BagError(s.path, f"{stamps.size} camera frame(s) in the trial; need at least 2")
    bounds = frame_bounds(stamps, lo, hi)
    if (np.diff(bounds) <= 0).any():
        raise BagError(s.path, "frames outside the span that audio and hits cover")
    sample_bound = ns_to_sample(bounds, a.sample_rate)
    audio = a.samples[sample_bound[0] - a.start_sample : sample_bound[-1] - a.start_sample]
    logmel = feat.log_mel_frames(
        a.samples,
        a.start_sample,
        a.sample_rate,
        sample_bound,
        fc.n_mels,
        fc.columns_per_frame,
        fc.n_fft,
        fc.f_min,
        fc.f_max,
    )
    # Interpolate in ns relative to the trial start: float64 keeps sub-ns precision over hours.
    cols = js.columns(fc.joints)
    t_js = (js.stamp_ns - start).astype(np.float64)
    t_frames = (stamps - start).astype(np.float64)
    joints = np.stack([np.interp(t_frames, t_js, js.position[:, c]) for c in cols], axis=1)

    keep = (h.hit_stamp_ns >= bounds[0]) & (h.hit_stamp_ns < bounds[-1])
    hit_stamp = h.hit_stamp_ns[keep]
    hit_frame = np.searchsorted(bounds, hit_stamp, side="right") - 1
    hit_drum = _codes(s.path, h.hit_drum[keep], fc.drums, "hits on drum(s)")
    contact = np.zeros((stamps.size, len(fc.drums)), np.int32)
    speed = np.zeros((stamps.size, len(fc.drums)), np.float32)
    np.add.at(contact, (hit_frame, hit_drum), 1)
    np.maximum.at(speed, (hit_frame, hit_drum), h.hit_speed[keep].astype(np.float32))

    sc = s.score
    return Trial(
        key=key,
        bag=str(s.path),
        title=sc.title or s.path.stem,
        sample_rate=a.sample_rate,
        trial_start_ns=start,
        trial_end_ns=end,
        drums=tuple(fc.drums),
        joints=tuple(fc.joints),
        features=fc,
        image=resize_frames(s.images.frames[in_trial], fc.image_size),
        frame_stamp_ns=stamps,
        frame_bound_ns=bounds,
        audio_logmel=logmel,
        audio_samples=audio.astype(np.float32),
        audio_sample_bound=sample_bound,
        joint_position=joints,
        command_position=command_positions(s, fc.joints, start, end),
        contact_count=contact,
        impact_speed=speed,
        hit_stamp_ns=hit_stamp,
        hit_frame=hit_frame.astype(np.int64),
        hit_drum=hit_drum,
        hit_stick=_codes(s.path, h.hit_stick[keep], STICKS, "hits by stick(s)").astype(np.int8),
        hit_speed=h.hit_speed[keep],
        hit_position=h.hit_position[keep],
        beat_stamp_ns=sc.beat_stamp_ns,
        beat_drum=_codes(s.path, sc.beat_drum, fc.drums, "beats on drum(s)"),
        beat_stick=_codes(s.path, sc.beat_stick, STICKS, "beats by stick(s)").astype(np.int8),
        beat_velocity=sc.beat_velocity,
    )


def command_positions(s: TrialStreams, joints: Sequence[str], start_ns: int, end_ns: int) -> np.ndarray:
    """The last trajectory command of the trial as joint angles every COMMAND_PERIOD_S from its start (a point's
    time is the header stamp, or the trial start when the stamp is 0 = 'now', plus its time_from_start); the first
    and last points are held outside the command."""
    commands = [c for c in s.trajectories if c.positions.size]
    if not commands:
        return np.zeros((0, len(joints)))
    c = commands[-1]
    missing = [j for j in joints if j not in c.joint_names]
    if missing:
        raise BagError(s.path, f"{bagreader.TOPIC_TRAJECTORY} lacks joint(s) {', '.join(missing)}")
    stamp = c.stamp_ns if c.stamp_ns > 0 else start_ns
    t = (stamp - start_ns + c.time_from_start_ns).astype(np.float64) / NS
    grid = np.arange(0.0, (end_ns - start_ns) / NS + 1e-9, COMMAND_PERIOD_S)
    cols = [list(c.joint_names).index(j) for j in joints]
    return np.stack([np.interp(grid, t, c.positions[:, k]) for k in cols], axis=1)


# ---------------------------------------------------------------- the cache


def bag_digest(path: Path) -> str:
    """Content key of a bag: BLAKE2b of its bytes (fast enough: ~1 GB/s), so renamed copies share an entry."""
    h = hashlib.blake2b(digest_size=16)
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def feature_digest(fc: FeatureConfig) -> str:
    text = json.dumps({"format": CACHE_FORMAT, "features": to_dict(fc)}, sort_keys=True)
    return hashlib.blake2b(text.encode(), digest_size=4).hexdigest()


def cache_path(cache_dir: Path, digest: str, fc: FeatureConfig) -> Path:
    return Path(cache_dir) / f"{digest}-{feature_digest(fc)}.npz"


def load_trial(bag: Path | str, cache_dir: Path | str | None = None, fc: FeatureConfig | None = None) -> Trial:
    """The bag's trial from the cache, or read from the bag (and cached); BagError when the bag is unusable.
    fc: the features (default FeatureConfig())."""
    fc = fc or FeatureConfig()
    bag = Path(bag)
    try:
        digest = bag_digest(bag)
    except OSError as err:
        raise BagError(bag, f"cannot read ({err.strerror})") from None
    path = cache_path(Path(cache_dir), digest, fc) if cache_dir is not None else None
    if path is not None and path.is_file():
        try:
            trial = Trial.load(path)
            trial.bag = str(bag)
            return trial
        except (OSError, ValueError, KeyError) as err:  # a damaged or outdated entry is rebuilt, never used
            log.warning("%s: rebuilding the cache entry (%s)", path, err)
    streams = bagreader.read_trial_bag(bag, fc.joints, fc.require_trial_done)
    trial = make_trial(streams, fc, key=f"{digest}-{feature_digest(fc)}")
    if path is not None:
        trial.save(path)
    return trial


def find_bags(paths: Iterable[Path | str]) -> list[Path]:
    """Bag files given directly, and every *.bag under given folders, sorted and without repeats."""
    found: list[Path] = []
    for p in map(Path, paths):
        found += sorted(p.rglob("*.bag")) if p.is_dir() else [p]
    return sorted(dict.fromkeys(found))


@dataclass
class LoadedTrials:
    trials: list[Trial]
    skipped: list[BagError] = field(default_factory=list)


def _load_one(args: tuple[Path, Path | None, FeatureConfig]) -> Trial | BagError:
    try:
        return load_trial(*args)
    except BagError as err:
        return err


def load_trials(
    bags: Iterable[Path | str],
    cache_dir: Path | str | None,
    fc: FeatureConfig | None = None,
    jobs: int = 1,
    progress: bool = True,
) -> LoadedTrials:
    """Every usable trial, in bag order; each unusable bag is logged by name with its problem, and skipped.
    fc: the features (default FeatureConfig())."""
    fc = fc or FeatureConfig()
    from tqdm import tqdm

    paths = find_bags(bags)
    work = [(p, Path(cache_dir) if cache_dir is not None else None, fc) for p in paths]
    if jobs > 1 and len(work) > 1:
        with ProcessPoolExecutor(jobs) as pool:
            results = list(tqdm(pool.map(_load_one, work), total=len(work), desc="bags", disable=not progress))
    else:
        results = [_load_one(w) for w in tqdm(work, desc="bags", disable=not progress)]
    out = LoadedTrials([r for r in results if isinstance(r, Trial)], [r for r in results if isinstance(r, BagError)])
    for err in out.skipped:
        log.warning("skipped %s", err)
    return out


# ---------------------------------------------------------------- splits


@dataclass
class Split:
    train: list[str]
    val: list[str]
    test: list[str]

    def of(self, title: str) -> str:
        for name in ("train", "val", "test"):
            if title in getattr(self, name):
                return name
        raise KeyError(title)

    def select(self, trials: Sequence[Trial], name: str) -> list[Trial]:
        titles = set(getattr(self, name))
        return [t for t in trials if t.title in titles]


def split_by_tab(
    titles: Iterable[str],
    val_fraction: float = 0.15,
    test_fraction: float = 0.15,
    seed: int = 0,
    val_tabs: Sequence[str] = (),
    test_tabs: Sequence[str] = (),
) -> Split:
    """Tabs (titles) to train/val/test, so that held-out trials are sequences the network never saw.

    Deterministic for a given set of titles and seed. A fraction > 0 gets at least one tab once there are three.
    """
    unique = sorted(set(titles))
    n = len(unique)

    def wanted(fraction: float) -> int:
        k = int(round(fraction * n))
        return max(k, 1) if fraction > 0 and n >= 3 else k

    test = [t for t in unique if t in set(test_tabs)]
    val = [t for t in unique if t in set(val_tabs) and t not in test]
    rest = [unique[i] for i in np.random.default_rng(seed).permutation(n) if unique[i] not in set(test) | set(val)]
    take_test = max(0, wanted(test_fraction) - len(test))
    test += rest[:take_test]
    rest = rest[take_test:]
    take_val = max(0, wanted(val_fraction) - len(val))
    val += rest[:take_val]
    train = rest[take_val:]
    if not train and n:
        raise ValueError(f"no tab left for training among {n} tab(s)")
    return Split(sorted(train), sorted(val), sorted(test))


# ---------------------------------------------------------------- normalisation


@dataclass
class Normalizer:
    """Maps each modality to roughly zero mean and unit scale, so that equally weighted MSEs are comparable."""

    image_mean: list[float]  # per RGB channel, of pixel / 255
    image_std: list[float]
    audio_mean: list[float]  # per mel band, dB
    audio_std: list[float]
    joints_mean: list[float]  # per joint, rad
    joints_std: list[float]
    tactile_scale: list[float]  # per tactile column (contacts: 1; speeds: the largest seen)

    MIN_STD = {"image": 1e-2, "audio": 1.0, "joints": 0.05}  # a still joint must not blow up its noise
    MIN_TACTILE_RMS = 0.05  # a drum never struck in training

    @classmethod
    def fit(cls, trials: Sequence[Trial], tactile_scale: str = "max") -> Normalizer:
        """Statistics of the given (training) trials, accumulated trial by trial: no copy of the data set.

        tactile_scale "max": contacts by 1, speeds by the largest speed seen; "rms": each tactile column by its
        root mean square over frames (floor MIN_TACTILE_RMS), so that sparse contacts weigh in an equally weighted
        loss as much as the standardised modalities (with "max" a trial's tactile MSE is ~1% of theirs)."""
        if not trials:
            raise ValueError("no trials to fit the normaliser on")
        if tactile_scale not in ("max", "rms"):
            raise ValueError(f"tactile_scale {tactile_scale!r} is not max or rms")
        image, audio, joints, tactile = _Moments(), _Moments(), _Moments(), _Moments()
        speed_max = 1.0
        for t in trials:
            image.add(t.image.reshape(-1, 3) / 255.0)
            audio.add(t.audio_logmel.transpose(0, 2, 1).reshape(-1, t.audio_logmel.shape[1]))
            joints.add(t.joint_position)
            speed_max = max(speed_max, float(t.impact_speed.max(initial=0.0)))
            if tactile_scale == "rms":
                tactile.add(t.tactile())
        d = len(trials[0].drums)
        scale = [1.0] * d + [speed_max] * d  # one speed scale
        if tactile_scale == "rms":
            scale = np.maximum(np.sqrt(tactile.squares / tactile.n), cls.MIN_TACTILE_RMS).tolist()
        return cls(
            image.mean().tolist(),
            image.std(cls.MIN_STD["image"]).tolist(),
            audio.mean().tolist(),
            audio.std(cls.MIN_STD["audio"]).tolist(),
            joints.mean().tolist(),
            joints.std(cls.MIN_STD["joints"]).tolist(),
            scale,
        )

    def to_dict(self) -> dict[str, list[float]]:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, d: dict[str, list[float]]) -> Normalizer:
        return cls(**{k: [float(x) for x in v] for k, v in d.items()})

    def _stats(self, modality: str) -> tuple[np.ndarray, np.ndarray]:
        if modality == "image":  # (..., 3, S, S)
            return np.array(self.image_mean)[:, None, None], np.array(self.image_std)[:, None, None]
        if modality == "audio":  # (..., 1, M, C)
            return np.array(self.audio_mean)[:, None], np.array(self.audio_std)[:, None]
        if modality == "joints":
            return np.array(self.joints_mean), np.array(self.joints_std)
        if modality == "tactile":
            return np.zeros(len(self.tactile_scale)), np.array(self.tactile_scale)
        raise KeyError(modality)

    def normalize(self, modality: str, x: np.ndarray) -> np.ndarray:
        mean, std = self._stats(modality)
        return ((x - mean) / std).astype(np.float32)

    def denormalize(self, modality: str, x: np.ndarray) -> np.ndarray:
        mean, std = self._stats(modality)
        return (x * std + mean).astype(np.float32)


def mean_image(trials: Sequence[Trial], normalizer: Normalizer) -> np.ndarray:
    """(3,S,S) float32: the per-pixel mean of the trials' frames, normalised."""
    total = sum(t.image.astype(np.float64).sum(axis=0) for t in trials)
    frames = sum(t.n_frames for t in trials)
    return normalizer.normalize("image", (total / (255.0 * frames)).transpose(2, 0, 1))


class _Moments:
    """Per-column mean and standard deviation over rows added in blocks (float64 sums)."""

    def __init__(self) -> None:
        self.n, self.total, self.squares = 0, 0.0, 0.0

    def add(self, rows: np.ndarray) -> None:
        rows = rows.astype(np.float64)
        self.n += rows.shape[0]
        self.total = self.total + rows.sum(axis=0)
        self.squares = self.squares + (rows**2).sum(axis=0)

    def mean(self) -> np.ndarray:
        return self.total / self.n

    def std(self, floor: float) -> np.ndarray:
        var = np.maximum(self.squares / self.n - self.mean() ** 2, 0.0)
        return np.maximum(np.sqrt(var), floor)


def model_inputs(
    trial: Trial, normalizer: Normalizer, frames: slice = slice(None), tactile: bool = False
) -> dict[str, np.ndarray]:
    """The network's normalised inputs of a trial's frames: image (T,3,S,S), audio (T,1,M,C), joints (T,J),
    tactile (T,2D) when asked for."""
    out = {
        "image": normalizer.normalize("image", trial.image[frames].transpose(0, 3, 1, 2) / 255.0),
        "audio": normalizer.normalize("audio", trial.audio_logmel[frames][:, None]),
        "joints": normalizer.normalize("joints", trial.joint_position[frames]),
    }
    if tactile:
        out["tactile"] = normalizer.normalize("tactile", trial.tactile()[frames])
    return out


def window_starts(n_frames: int, window: int, stride: int) -> list[int]:
    """Training windows of `window` frames over a trial: one every `stride` frames, and one more that ends at its
    last frame so that no frame is left out; none when the trial is shorter than a window."""
    if n_frames < window:
        return []
    starts = list(range(0, n_frames - window + 1, stride))
    if starts[-1] != n_frames - window:
        starts.append(n_frames - window)
    return starts


class TrialDataset:
    """Windows of `window` consecutive frames over trials (torch map-style dataset of dicts of tensors).

    Windows start every `stride` frames, and one more ends at each trial's last frame so that no frame is
    left out; a trial shorter than a window gives none.
    """

    def __init__(
        self, trials: Sequence[Trial], normalizer: Normalizer, window: int, stride: int, tactile: bool = False
    ):
        self.trials, self.normalizer, self.window, self.tactile = list(trials), normalizer, window, tactile
        self.windows: list[tuple[int, int]] = []
        for i, t in enumerate(self.trials):
            self.windows += [(i, s) for s in window_starts(t.n_frames, window, stride)]
        self.too_short = sum(t.n_frames < window for t in self.trials)

    def __len__(self) -> int:
        return len(self.windows)

    def __getitem__(self, index: int):
        import torch

        i, start = self.windows[index]
        x = model_inputs(self.trials[i], self.normalizer, slice(start, start + self.window), self.tactile)
        return {k: torch.from_numpy(v) for k, v in x.items()}


# ---------------------------------------------------------------- command line


def main(argv: Sequence[str] | None = None) -> int:
    from ..config import ConfigError, add_config_arguments, config_from_args

    parser = argparse.ArgumentParser(
        prog="python -m drum_learning.data",
        description="Reads trial bags into the per-frame cache and prints one line per bag; unusable bags are "
        "named with their problem (exit 1 when any is).",
    )
    parser.add_argument("bag_paths", nargs="*", metavar="BAG", help="bag files or folders (added to --bags)")
    add_config_arguments(parser, only=("bags", "cache_dir", "jobs", "progress", "features"))
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.WARNING, format="%(levelname)s: %(message)s")
    try:
        cfg = config_from_args(args)
    except ConfigError as err:
        print(f"data: error: {err}", file=sys.stderr)
        return 2
    cfg.bags = list(cfg.bags) + list(args.bag_paths)
    if not cfg.bags:
        parser.error("no bags given (BAG ... or --bags)")
    loaded = load_trials(cfg.bags, cfg.cache_dir, cfg.features, cfg.jobs, cfg.progress)
    for t in loaded.trials:
        print(f"ok    {t.bag}: {t.title!r}, {t.n_frames} frames, {t.hit_stamp_ns.size} hits, key {t.key}")
    for err in loaded.skipped:
        print(f"error {err}")
    print(
        f"{len(loaded.trials)} trial(s) of {len({t.title for t in loaded.trials})} tab(s), "
        f"{sum(t.n_frames for t in loaded.trials)} frames; {len(loaded.skipped)} bag(s) skipped"
    )
    return 1 if loaded.skipped else 0


if __name__ == "__main__":
    sys.exit(main())
