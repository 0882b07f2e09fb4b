"""Retrieval: the recorded joint angles of the training windows nearest in the learned space (mean LSTM output of
one input modality), overlap-added."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..data.trials import Trial
from ..nets import inference
from .tabs import ClosedLoopError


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

    keys: np.ndarray  # (W, L) unit vectors
    trial: np.ndarray  # (W,) index into joints
    start: np.ndarray  # (W,) first frame
    joints: list[np.ndarray]  # per training trial (N, J) rad
    window: int

    @classmethod
    def build(
        cls, loaded: inference.LoadedModel, trials: Sequence[Trial], modality: str, window: int, stride: int = 1
    ) -> RetrievalBank:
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
        return cls(
            unit_rows(np.concatenate(keys)), np.array(ti), np.array(st), [t.joint_position for t in trials], window
        )

    def window_joints(self, b: int) -> np.ndarray:
        i, k = int(self.trial[b]), int(self.start[b])
        return self.joints[i][k : k + self.window]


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
        total[s : s + w] += weight[:, None] * bank.window_joints(int(b))
        norm_w[s : s + w] += weight
    return total / norm_w[:, None]
