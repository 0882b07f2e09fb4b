"""The evaluation's numbers, each a small function checked against hand-computed values in the tests.

- Reconstruction: for every non-empty subset of input modalities, the MSE of every output modality on held-out
  frames (in the normaliser's units, so modalities compare), next to two baselines that use no network: the
  training mean, and nearest-neighbour retrieval of a training segment by the same input modalities.
- Cross-modal retrieval: a held-out segment seen through one modality is looked up among every held-out segment
  seen through another (cosine similarity of mean LSTM outputs); recall at k.
- Onsets: hits against the beats they were meant to play (check_bag's mir_eval matching per drum and stick):
  onset F1 at 50 and 20 ms, right-drum accuracy, timing error.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field

import numpy as np
import torch

from .. import check_bag
from ..data.trials import Normalizer, Trial, model_inputs
from ..nets.inference import LoadedModel

ONSET_WINDOWS_S = {"50ms": 0.050, "20ms": 0.020}


# ---------------------------------------------------------------- subsets and segments


def input_subsets(modalities: Sequence[str]) -> list[tuple[str, ...]]:
    """Every non-empty subset, smallest first, in the modalities' order (7 of 3, 15 of 4)."""
    return [s for r in range(1, len(modalities) + 1) for s in itertools.combinations(modalities, r)]


def subset_name(subset: Sequence[str]) -> str:
    return "+".join(subset)


def segment_starts(n_frames: int, length: int) -> list[int]:
    """Non-overlapping segments of `length` frames tiling a trial from its start (a shorter rest is left out)."""
    return list(range(0, n_frames - length + 1, length))


@dataclass
class SegmentIndex:
    """Which trial and frames each held-out segment is."""

    trial: list[int]
    start: list[int]
    length: int

    def __len__(self) -> int:
        return len(self.trial)

    @classmethod
    def of_lengths(cls, lengths: Sequence[int], length: int) -> SegmentIndex:
        """Segments of trials of the given frame counts."""
        ti, st = [], []
        for i, n in enumerate(lengths):
            for s in segment_starts(n, length):
                ti.append(i)
                st.append(s)
        return cls(ti, st, length)


# ---------------------------------------------------------------- normalised signals


def targets(trials: Sequence[Trial], normalizer: Normalizer, tactile: bool) -> list[dict[str, np.ndarray]]:
    """Every trial's normalised signals per modality (N, ...), what the network reads and must reconstruct."""
    return [model_inputs(t, normalizer, tactile=tactile) for t in trials]


@torch.no_grad()
def predict(loaded: LoadedModel, signals: Mapping[str, np.ndarray], inputs: Sequence[str]) -> dict[str, np.ndarray]:
    """Normalised reconstructions of every modality of one sequence from the named inputs (one LSTM pass)."""
    given = {m: torch.from_numpy(np.ascontiguousarray(signals[m])).unsqueeze(0).to(loaded.device) for m in inputs}
    out = loaded.model(given)
    return {m: y[0].cpu().numpy() for m, y in out.reconstructions.items()}


@torch.no_grad()
def segment_latents(
    loaded: LoadedModel,
    signals: Sequence[Mapping[str, np.ndarray]],
    segments: SegmentIndex,
    inputs: Sequence[str],
    batch: int = 64,
) -> np.ndarray:
    """(S, L) mean LSTM output of each segment, each run as its own sequence from the named inputs."""
    out = []
    for lo in range(0, len(segments), batch):
        idx = range(lo, min(len(segments), lo + batch))
        given = {
            m: torch.from_numpy(
                np.stack(
                    [
                        signals[segments.trial[i]][m][segments.start[i] : segments.start[i] + segments.length]
                        for i in idx
                    ]
                )
            ).to(loaded.device)
            for m in inputs
        }
        out.append(loaded.model(given).latent.mean(dim=1).cpu().numpy())
    return np.concatenate(out) if out else np.zeros((0, loaded.model.fusion.latent_dim))


# ---------------------------------------------------------------- the baselines


def mse(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.mean((np.asarray(a, np.float64) - np.asarray(b, np.float64)) ** 2))


def training_mean(train_signals: Sequence[Mapping[str, np.ndarray]], modality: str) -> np.ndarray:
    """Per-element mean of a modality's normalised signal over every training frame (one frame's shape)."""
    total, n = 0.0, 0
    for s in train_signals:
        x = s[modality].astype(np.float64)
        total = total + x.sum(axis=0)
        n += x.shape[0]
    return (total / n).astype(np.float32)


def distance_features(signals: Mapping[str, np.ndarray], modality: str, image_pool: int = 4) -> np.ndarray:
    """(N, F) per-frame features the nearest-neighbour baseline compares, scaled so that each modality's squared
    distance is a mean over its elements (modalities weigh the same). Images are average-pooled first (cheap)."""
    x = signals[modality]
    if modality == "image" and image_pool > 1:
        n, c, h, w = x.shape
        p = image_pool if h % image_pool == 0 and w % image_pool == 0 else 1
        x = x.reshape(n, c, h // p, p, w // p, p).mean(axis=(3, 5))
    x = x.reshape(x.shape[0], -1).astype(np.float32)
    return x / np.sqrt(x.shape[1])


def sliding_window_distances(query: np.ndarray, train: np.ndarray, length: int) -> np.ndarray:
    """(T - length + 1,) sum over k < length of ||query[k] - train[t + k]||^2 for every start t.
    query (length, F), train (T, F)."""
    d = np.sum(query**2, axis=1)[:, None] + np.sum(train**2, axis=1)[None, :] - 2.0 * query @ train.T
    d = np.maximum(d, 0.0)
    n = train.shape[0] - length + 1
    out = np.zeros(max(n, 0), dtype=np.float64)
    for k in range(length):
        out += d[k, k : k + n]
    return out


@dataclass
class TrainingBank:
    """Every training frame's distance features per modality, concatenated over trials, with valid window starts."""

    features: dict[str, np.ndarray]  # modality -> (T, F)
    trial: np.ndarray  # (T,) training trial of each frame
    frame: np.ndarray  # (T,) frame within it
    valid_start: np.ndarray  # (T - L + 1,) bool: a window of L frames from here stays in one trial
    length: int

    @classmethod
    def build(
        cls, train_signals: Sequence[Mapping[str, np.ndarray]], modalities: Sequence[str], length: int
    ) -> TrainingBank:
        feats = {m: np.concatenate([distance_features(s, m) for s in train_signals]) for m in modalities}
        trial = np.concatenate([np.full(s[modalities[0]].shape[0], i) for i, s in enumerate(train_signals)])
        frame = np.concatenate([np.arange(s[modalities[0]].shape[0]) for s in train_signals])
        n = trial.size - length + 1
        valid = np.zeros(max(n, 0), dtype=bool)
        if n > 0:
            valid = trial[:n] == trial[length - 1 :]
        return cls(feats, trial, frame, valid, length)


def nearest_windows(
    bank: TrainingBank,
    query_signals: Sequence[Mapping[str, np.ndarray]],
    segments: SegmentIndex,
    modalities: Sequence[str],
    subsets: Sequence[Sequence[str]],
) -> dict[tuple[str, ...], np.ndarray]:
    """For each subset, (S,) the start (into the bank) of the training window nearest to each segment by those
    modalities: the sum over the subset of each modality's windowed distance."""
    L = bank.length
    per_modality = {m: np.zeros((len(segments), bank.valid_start.size)) for m in modalities}
    cache: dict[int, dict[str, np.ndarray]] = {}
    for s in range(len(segments)):
        i, st = segments.trial[s], segments.start[s]
        if i not in cache:
            cache = {i: {m: distance_features(query_signals[i], m) for m in modalities}}
        for m in modalities:
            per_modality[m][s] = sliding_window_distances(cache[i][m][st : st + L], bank.features[m], L)
    out = {}
    for subset in subsets:
        total = sum(per_modality[m] for m in subset)
        total = np.where(bank.valid_start[None, :], total, np.inf)
        out[tuple(subset)] = np.argmin(total, axis=1)
    return out


def bank_window(
    bank: TrainingBank, train_signals: Sequence[Mapping[str, np.ndarray]], start: int, modality: str
) -> np.ndarray:
    """The normalised signal of the training window that starts at bank index `start`."""
    i, f = int(bank.trial[start]), int(bank.frame[start])
    return train_signals[i][modality][f : f + bank.length]


# ---------------------------------------------------------------- reconstruction


@dataclass
class ReconstructionEntry:
    mse: float  # the network's, normalised units
    mean_baseline: float  # predicting the training mean
    nn_baseline: float  # the nearest training window by the same inputs
    vs_mean: float  # mse / mean_baseline (< 1: better than the mean)
    vs_nn: float  # mse / nn_baseline (< 1: better than nearest neighbour)


def ratio(a: float, b: float) -> float:
    return float(a / b) if b > 0 else (0.0 if a == 0 else float("inf"))


def entry(model_mse: float, mean_mse: float, nn_mse: float) -> ReconstructionEntry:
    return ReconstructionEntry(model_mse, mean_mse, nn_mse, ratio(model_mse, mean_mse), ratio(model_mse, nn_mse))


@dataclass
class NearestBaseline:
    """The nearest training window to each held-out segment, per input subset: it depends on the signals only, so
    two networks trained on the same data (the LSTM and the BiLSTM) share one (it is half of the table's cost)."""

    bank: TrainingBank
    segments: SegmentIndex
    nearest: dict[tuple[str, ...], np.ndarray]

    @classmethod
    def build(
        cls,
        train_signals: Sequence[Mapping[str, np.ndarray]],
        test_signals: Sequence[Mapping[str, np.ndarray]],
        modalities: Sequence[str],
        segment_length: int,
    ) -> NearestBaseline:
        segments = SegmentIndex.of_lengths([s[modalities[0]].shape[0] for s in test_signals], segment_length)
        bank = TrainingBank.build(train_signals, modalities, segment_length)
        return cls(bank, segments, nearest_windows(bank, test_signals, segments, modalities, input_subsets(modalities)))


def reconstruction_table(
    loaded: LoadedModel,
    train_signals: Sequence[Mapping[str, np.ndarray]],
    test_signals: Sequence[Mapping[str, np.ndarray]],
    segment_length: int,
    progress: bool = True,
    baseline: NearestBaseline | None = None,
) -> dict[str, dict[str, ReconstructionEntry]]:
    """{input subset: {output modality: entry}} on the frames of the held-out segments."""
    from tqdm import tqdm

    modalities = loaded.modalities
    subsets = input_subsets(modalities)
    baseline = baseline or NearestBaseline.build(train_signals, test_signals, modalities, segment_length)
    means = {m: training_mean(train_signals, m) for m in modalities}
    table: dict[str, dict[str, ReconstructionEntry]] = {}
    for subset in tqdm(subsets, desc="reconstruction", disable=not progress, leave=False):
        predictions = [predict(loaded, s, subset) for s in test_signals]
        table[subset_name(subset)] = {
            m: subset_errors([p[m] for p in predictions], train_signals, test_signals, baseline, subset, m, means[m])
            for m in modalities
        }
    return table


def subset_errors(
    predictions: Sequence[np.ndarray],
    train_signals: Sequence[Mapping[str, np.ndarray]],
    test_signals: Sequence[Mapping[str, np.ndarray]],
    baseline: NearestBaseline,
    subset: Sequence[str],
    modality: str,
    mean: np.ndarray | None = None,
) -> ReconstructionEntry:
    """One output modality's entry on the held-out segments: normalised predictions (one (N, ...) array per test
    trial) made from the inputs `subset`, against the training mean and the nearest training window by `subset`."""
    segments, bank, nearest = baseline.segments, baseline.bank, baseline.nearest[tuple(subset)]
    mean = training_mean(train_signals, modality) if mean is None else mean
    sq, count = [0.0, 0.0, 0.0], 0  # prediction, mean, nearest neighbour: sums of squared errors
    for k in range(len(segments)):
        i, st, n = segments.trial[k], segments.start[k], segments.length
        truth = test_signals[i][modality][st : st + n].astype(np.float64)
        sq[0] += float(((predictions[i][st : st + n] - truth) ** 2).sum())
        sq[1] += float(((mean[None] - truth) ** 2).sum())
        sq[2] += float(((bank_window(bank, train_signals, nearest[k], modality) - truth) ** 2).sum())
        count += truth.size
    return entry(*(v / max(count, 1) for v in sq))


def cross_modal(table: Mapping[str, Mapping[str, ReconstructionEntry]]) -> list[tuple[str, str]]:
    """(input subset, output modality) pairs where the output is not among the inputs."""
    return [(s, m) for s, row in table.items() for m in row if m not in s.split("+")]


# ---------------------------------------------------------------- retrieval


def cosine_similarity(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    a = a / np.maximum(np.linalg.norm(a, axis=1, keepdims=True), 1e-12)
    b = b / np.maximum(np.linalg.norm(b, axis=1, keepdims=True), 1e-12)
    return a @ b.T


def recall_at_k(similarity: np.ndarray, k: int) -> float:
    """Share of queries (rows) whose own item (the same index) is among the k most similar columns; ties count
    against the query (an item is ranked after every other item as similar as it)."""
    own = np.diag(similarity)
    rank = (similarity > own[:, None]).sum(axis=1) + (similarity == own[:, None]).sum(axis=1) - 1
    return float(np.mean(rank < k)) if similarity.shape[0] else 0.0


def retrieval_table(
    loaded: LoadedModel,
    test_signals: Sequence[Mapping[str, np.ndarray]],
    segment_length: int,
    ks: Sequence[int] = (1, 5),
) -> dict[str, object]:
    """{query->gallery: {R@k: value}} over every held-out segment; the gallery is each other modality, and all."""
    modalities = loaded.modalities
    segments = SegmentIndex.of_lengths([s[modalities[0]].shape[0] for s in test_signals], segment_length)
    keys = {m: segment_latents(loaded, test_signals, segments, (m,)) for m in modalities}
    keys["all"] = segment_latents(loaded, test_signals, segments, modalities)
    table: dict[str, object] = {
        "segments": len(segments),
        "segment_frames": segment_length,
        "chance_r1": 1.0 / max(len(segments), 1),
    }
    for q in modalities:
        for g in list(modalities) + ["all"]:
            if g == q:
                continue
            sim = cosine_similarity(keys[q], keys[g])
            table[f"{q}->{g}"] = {f"R@{k}": recall_at_k(sim, k) for k in ks}
    return table


# ---------------------------------------------------------------- onsets


@dataclass
class OnsetScore:
    beats: int
    hits: int
    onset_f1_50ms: float  # a hit counts for a beat of its own drum and stick within 50 ms
    onset_f1_20ms: float
    right_drum_accuracy: float  # matches on the right drum and stick / matches in time on any drum (50 ms)
    mean_timing_error_ms: float  # mean |hit - beat| of the 50 ms matches on the right drum and stick
    mean_signed_error_ms: float  # mean hit - beat (> 0: late)
    matched_50ms: int
    matched_20ms: int
    matched_in_time: int  # time-only matches (any drum) within 50 ms
    right_drum: int  # of which on the right drum
    timing_errors_ms: list[float] = field(default_factory=list)  # signed, per right-drum match

    def to_dict(self, with_errors: bool = False) -> dict[str, object]:
        d = asdict(self)
        if not with_errors:
            d.pop("timing_errors_ms")
        return d


def labels(drum: Sequence[str], stick: Sequence[str]) -> np.ndarray:
    return np.array([f"{d}/{s}" for d, s in zip(drum, stick)], dtype=str)


def score_onsets(
    beat_t: np.ndarray,
    beat_drum: Sequence[str],
    beat_stick: Sequence[str],
    hit_t: np.ndarray,
    hit_drum: Sequence[str],
    hit_stick: Sequence[str],
) -> OnsetScore:
    """Hits (times in s, drum, stick) against beats, both relative to the same trial start."""
    beat_t, hit_t = np.asarray(beat_t, np.float64), np.asarray(hit_t, np.float64)
    bl, hl = labels(beat_drum, beat_stick), labels(hit_drum, hit_stick)
    pairs = {k: check_bag.matched_pairs(beat_t, bl, hit_t, hl, w) for k, w in ONSET_WINDOWS_S.items()}
    n_b, n_h = len(beat_t), len(hit_t)
    in_time = check_bag.matched_pairs(beat_t, np.full(n_b, "any"), hit_t, np.full(n_h, "any"), ONSET_WINDOWS_S["50ms"])
    right = min(len(pairs["50ms"]), len(in_time))  # a most-pairs matching by label is one by time too
    errors = [1e3 * (h - b) for b, h, _ in pairs["50ms"]]
    return OnsetScore(
        beats=n_b,
        hits=n_h,
        onset_f1_50ms=check_bag._f1(len(pairs["50ms"]), n_b, n_h),
        onset_f1_20ms=check_bag._f1(len(pairs["20ms"]), n_b, n_h),
        right_drum_accuracy=right / len(in_time) if in_time else 0.0,
        mean_timing_error_ms=float(np.mean(np.abs(errors))) if errors else 0.0,
        mean_signed_error_ms=float(np.mean(errors)) if errors else 0.0,
        matched_50ms=len(pairs["50ms"]),
        matched_20ms=len(pairs["20ms"]),
        matched_in_time=len(in_time),
        right_drum=int(right),
        timing_errors_ms=errors,
    )


def pool_onsets(scores: Sequence[OnsetScore]) -> OnsetScore:
    """One score over several trials: every beat, hit and match counted together (micro average)."""
    n_b, n_h = sum(s.beats for s in scores), sum(s.hits for s in scores)
    m50, m20 = sum(s.matched_50ms for s in scores), sum(s.matched_20ms for s in scores)
    in_time, right = sum(s.matched_in_time for s in scores), sum(s.right_drum for s in scores)
    errors = [e for s in scores for e in s.timing_errors_ms]
    return OnsetScore(
        n_b,
        n_h,
        check_bag._f1(m50, n_b, n_h),
        check_bag._f1(m20, n_b, n_h),
        right / in_time if in_time else 0.0,
        float(np.mean(np.abs(errors))) if errors else 0.0,
        float(np.mean(errors)) if errors else 0.0,
        m50,
        m20,
        in_time,
        right,
        errors,
    )


def best_lag(reference: np.ndarray, generated: np.ndarray, dt: float, max_lag_s: float = 0.2) -> float:
    """The shift (s) that best aligns generated with reference (N, J): generated(t) ~ reference(t - lag), so a
    positive lag means the generated motion comes late. Found by the least squared error over whole frames."""
    max_k = int(round(max_lag_s / dt))
    best, best_err = 0, np.inf
    for k in range(-max_k, max_k + 1):
        if k >= 0:
            a, b = reference[: reference.shape[0] - k], generated[k:]
        else:
            a, b = reference[-k:], generated[: generated.shape[0] + k]
        if a.shape[0] < 2:
            continue
        err = float(np.mean((a - b) ** 2))
        if err < best_err:
            best, best_err = k, err
    return best * dt
