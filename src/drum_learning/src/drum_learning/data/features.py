"""Audio features per camera frame: log-mel spectrogram columns over exactly the samples of each frame's span.

The columns of a frame are centred on equal sub-spans of the frame's own samples (not on a global hop), so the
spectrogram stays aligned with the frames whatever the frame rate and sample rate (50 Hz frames are 882 samples
at 44.1 kHz, which no power-of-two hop divides). Each column is a Hann-windowed FFT of n_fft samples around its
centre; samples outside the given audio count as silence.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

LOG_FLOOR_DB = -100.0  # log-mel of silence: 10 log10 of 1e-10


def hz_to_mel(f: np.ndarray | float) -> np.ndarray:
    return 2595.0 * np.log10(1.0 + np.asarray(f, dtype=np.float64) / 700.0)


def mel_to_hz(m: np.ndarray | float) -> np.ndarray:
    return 700.0 * (10.0 ** (np.asarray(m, dtype=np.float64) / 2595.0) - 1.0)


@lru_cache(maxsize=16)
def mel_filterbank(sample_rate: int, n_fft: int, n_mels: int, f_min: float, f_max: float) -> np.ndarray:
    """(n_mels, n_fft // 2 + 1) triangular filters, equally spaced in mel, each of unit area (Slaney norm)."""
    f_max = min(f_max, sample_rate / 2.0)
    if not 0 <= f_min < f_max:
        raise ValueError(f"mel band f_min={f_min} f_max={f_max} is empty at sample rate {sample_rate}")
    edges = mel_to_hz(np.linspace(hz_to_mel(f_min), hz_to_mel(f_max), n_mels + 2))
    freqs = np.fft.rfftfreq(n_fft, 1.0 / sample_rate)
    lower, centre, upper = edges[:-2, None], edges[1:-1, None], edges[2:, None]
    rising = (freqs[None] - lower) / (centre - lower)
    falling = (upper - freqs[None]) / (upper - centre)
    bank = np.maximum(0.0, np.minimum(rising, falling))
    bank *= 2.0 / (upper - lower)  # equal area: a broadband sound gives a flat mel spectrum
    bank.setflags(write=False)
    return bank


def column_centres(sample_bounds: np.ndarray, columns_per_frame: int) -> np.ndarray:
    """(frames, columns) sample positions (float) at the middle of each equal sub-span of each frame's span."""
    lo, hi = sample_bounds[:-1, None].astype(np.float64), sample_bounds[1:, None].astype(np.float64)
    frac = (np.arange(columns_per_frame) + 0.5) / columns_per_frame
    return lo + (hi - lo) * frac[None]


def log_mel_frames(
    samples: np.ndarray,
    first_sample: int,
    sample_rate: int,
    sample_bounds: np.ndarray,
    n_mels: int,
    columns_per_frame: int,
    n_fft: int,
    f_min: float,
    f_max: float,
    block: int = 256,
) -> np.ndarray:
    """(frames, n_mels, columns_per_frame) float32 log-mel power in dB.

    samples: audio whose first element is sample index `first_sample` of the stream.
    sample_bounds: (frames + 1,) absolute sample indices; frame k owns [bounds[k], bounds[k+1]).
    Frames are processed `block` at a time, which bounds memory for long trials.
    """
    bounds = np.asarray(sample_bounds)
    bank = mel_filterbank(sample_rate, n_fft, n_mels, float(f_min), float(f_max))
    window = np.hanning(n_fft + 1)[:-1].astype(np.float32)  # periodic Hann
    padded = np.concatenate([np.zeros(n_fft, np.float32), np.asarray(samples, np.float32), np.zeros(n_fft, np.float32)])
    out = np.empty((len(bounds) - 1, n_mels, columns_per_frame), np.float32)
    for lo in range(0, len(bounds) - 1, block):
        hi = min(lo + block, len(bounds) - 1)
        centres = column_centres(bounds[lo : hi + 1], columns_per_frame)
        starts = np.floor(centres).astype(np.int64) - n_fft // 2 - first_sample  # (F, C) into `samples`
        index = starts[..., None] + np.arange(n_fft) + n_fft  # (F, C, n_fft) into padded
        # Indices past either end land on the zero padding (clipped to its outer sample, also zero).
        segments = padded[np.clip(index, 0, padded.size - 1)]
        power = np.abs(np.fft.rfft(segments * window, axis=-1)) ** 2 / np.sum(window**2)
        mel = power @ bank.T  # (F, C, n_mels)
        db = 10.0 * np.log10(np.maximum(mel, 10.0 ** (LOG_FLOOR_DB / 10.0)))
        out[lo:hi] = db.transpose(0, 2, 1)
    return out
