"""Decoders: beats read off what the network generates (its tactile output, or the stick-tip heights that its joint
angles imply), and their calibration on training trials."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..data.trials import FULL_STRIKE_SPEED
from ..motion.kinematics import Description
from . import metrics
from .tabs import Beats


@dataclass
class DecoderParams:
    threshold: float  # tactile: contact level of a hit; kinematics: tip height (m) a strike gets below
    offset_s: float = 0.0  # added to every decoded time (the decoder's lag, negated)


def _peaks(x: np.ndarray, threshold: float, min_gap: int) -> list[int]:
    """Indices of local maxima of x at or above threshold, at least min_gap apart (the higher wins)."""
    cand = [
        k
        for k in range(x.size)
        if x[k] >= threshold and (k == 0 or x[k] >= x[k - 1]) and (k == x.size - 1 or x[k] > x[k + 1])
    ]
    kept: list[int] = []
    for k in sorted(cand, key=lambda k: -x[k]):
        if all(abs(k - j) >= min_gap for j in kept):
            kept.append(k)
    return sorted(kept)


def _centroid_time(x: np.ndarray, t: np.ndarray, k: int) -> float:
    lo, hi = max(0, k - 1), min(x.size, k + 2)
    w = np.maximum(x[lo:hi], 0.0)
    return float((w * t[lo:hi]).sum() / w.sum()) if w.sum() > 0 else float(t[k])


def beats_from_tactile(
    tactile: np.ndarray,
    t: np.ndarray,
    drums: Sequence[str],
    stick_of: Mapping[str, str],
    params: DecoderParams,
    min_gap_s: float = 0.08,
) -> Beats:
    """Beats from the network's tactile output (N, 2D): a hit per local maximum of a drum's contact level above
    the threshold, at the contact-weighted time of its frame and neighbours, as loud as its impact speed. A stick
    strikes one drum at a time: of peaks of one stick closer than min_gap_s, only the highest is kept. A drum
    that stick_of gives no stick (one the stroke library never saw struck) is not decoded."""
    d = len(drums)
    dt = float(np.median(np.diff(t)))
    gap = max(1, int(round(min_gap_s / dt)))
    candidates = []  # (level, time, drum, stick, velocity)
    for i, drum in enumerate(drums):
        if drum not in stick_of:
            continue
        contact, speed = tactile[:, i], tactile[:, d + i]
        for k in _peaks(contact, params.threshold, gap):
            candidates.append(
                (
                    float(contact[k]),
                    _centroid_time(contact, t, k) + params.offset_s,
                    drum,
                    stick_of[drum],
                    float(np.clip(speed[k] / FULL_STRIKE_SPEED, 0.0, 1.0)),
                )
            )
    kept: list[tuple[float, str, str, float, float]] = []
    for level, time_s, drum, stick, velocity in sorted(candidates, key=lambda c: -c[0]):
        if all(s != stick or abs(time_s - k) >= min_gap_s for k, _, s, _, _ in kept):
            kept.append((time_s, drum, stick, velocity, level))
    return Beats.from_rows(kept)


@dataclass
class StrikeProfile:
    """Per stick, over a fine time grid: the tip's height over the nearest of its drums that it is over."""

    time_s: np.ndarray  # (F,)
    height: dict[str, np.ndarray]  # stick -> (F,) m, inf where over none of its drums
    drum: dict[str, list[str]]  # stick -> (F,) code of that drum


def strike_profile(
    joints: np.ndarray,
    t: np.ndarray,
    joint_names: Sequence[str],
    desc: Description,
    upsample: int = 5,
    radius_margin_m: float = 0.03,
) -> StrikeProfile:
    """Forward kinematics of joint angles (N, J) at times t, upsampled by a cubic spline (so that a tip's lowest
    point falls between frames where it does): the expensive half of beats_from_kinematics, done once per motion."""
    from scipy.interpolate import CubicSpline

    fine = np.linspace(t[0], t[-1], (len(t) - 1) * upsample + 1)
    q = (
        CubicSpline(t, joints, axis=0)(fine)
        if len(t) > 3
        else np.stack([np.interp(fine, t, joints[:, j]) for j in range(joints.shape[1])], axis=1)
    )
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
        below = (
            np.flatnonzero(
                finite[1:-1] & (hmin[1:-1] <= params.threshold) & (hmin[1:-1] <= hmin[:-2]) & (hmin[1:-1] < hmin[2:])
            )
            + 1
        )
        last = None
        for k in below:
            if last is not None:  # armed again once the tip rose rearm_m above the last strike, or left the drums
                seg = hmin[last : k + 1]
                if np.isfinite(seg).all() and float(seg.max()) - hmin[last] < rearm_m:
                    continue
            back = max(0, k - back_n)
            speed = (hmin[back] - hmin[k]) / ((k - back) * dt) if np.isfinite(hmin[back]) else 0.0
            rows.append(
                (
                    float(fine[k]) + params.offset_s,
                    profile.drum[side][k],
                    side,
                    float(np.clip(speed / FULL_STRIKE_SPEED, 0.3, 1.0)),
                )
            )
            last = k
    return Beats.from_rows(rows)


def beats_from_kinematics(
    joints: np.ndarray,
    t: np.ndarray,
    joint_names: Sequence[str],
    desc: Description,
    params: DecoderParams,
    upsample: int = 5,
    rearm_m: float = 0.02,
    radius_margin_m: float = 0.03,
) -> Beats:
    """Beats implied by joint angles (N, J) at times t: strikes() of their strike_profile()."""
    return strikes(strike_profile(joints, t, joint_names, desc, upsample, radius_margin_m), params, rearm_m)


def score_beats(reference: Beats, played: Beats) -> metrics.OnsetScore:
    return metrics.score_onsets(
        reference.time_s, reference.drum, reference.stick, played.time_s, played.drum, played.stick
    )


def calibrate(decode, cases: Sequence[tuple[Any, Beats]], thresholds: Sequence[float]) -> tuple[DecoderParams, float]:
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
