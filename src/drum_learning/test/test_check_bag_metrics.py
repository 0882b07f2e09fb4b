"""check_bag's scoring and audio-sync detection on hand-made inputs with known answers."""

import numpy as np
import pytest

from drum_learning import check_bag
from drum_learning.io.bagreader import NS, AudioStream


def test_perfect_hits_score_one() -> None:
    beats = np.array([1.0, 1.5, 2.0])
    c = check_bag.score_class(beats, beats + 0.0005)
    assert (c.f1_2ms, c.f1_50ms, c.missing, c.extra) == (1.0, 1.0, 0, 0)
    assert c.mean_abs_error_ms == pytest.approx(0.5)
    assert c.max_abs_error_ms == pytest.approx(0.5)


def test_late_missing_and_extra_hits() -> None:
    beats = np.array([1.0, 2.0, 3.0, 4.0])
    hits = np.array([1.0, 2.010, 3.0, 5.0])  # 10 ms late, one missing (4.0), one extra (5.0)
    c = check_bag.score_class(beats, hits)
    assert c.f1_2ms == pytest.approx(2 * 2 / 8)
    assert c.f1_50ms == pytest.approx(2 * 3 / 8)
    assert (c.missing, c.extra) == (1, 1)
    assert c.max_abs_error_ms == pytest.approx(10.0)
    assert c.mean_abs_error_ms == pytest.approx(10.0 / 3)


def test_a_hit_on_the_wrong_drum_does_not_count() -> None:
    t = np.array([1.0, 2.0])
    overall, per = check_bag.score_labelled(t, np.array(["SD/right", "HH/left"]), t, np.array(["SD/right", "CC/left"]))
    assert overall.f1_50ms == pytest.approx(0.5)
    assert (overall.missing, overall.extra) == (1, 1)
    assert per["HH/left"].missing == 1 and per["CC/left"].extra == 1
    assert per["SD/right"].f1_2ms == 1.0


def audio(samples: np.ndarray, rate: int = 44100) -> AudioStream:
    n = samples.size
    return AudioStream(
        sample_rate=rate,
        stamp_ns=np.array([0]),
        first_sample=np.array([0]),
        length=np.array([n]),
        samples=samples.astype(np.float32),
        sample_rates=np.array([rate]),
    )


def test_onset_lag_exact_without_noise() -> None:
    x = np.zeros(44100)
    t_ns = 500_000_000 + 3_000  # sample 22050.13 -> 22050
    n0 = 22050
    x[n0:] = 0.5 * np.exp(-np.arange(44100 - n0) / 2000.0) * np.sin(2 * np.pi * 200 * np.arange(44100 - n0) / 44100 + 1)
    assert check_bag.onset_lag(audio(x), t_ns) == 0
    assert check_bag.onset_lag(audio(x), t_ns - 10 * NS // 44100) == 10  # a stamp 10 samples early


def test_onset_lag_in_white_noise() -> None:
    rng = np.random.default_rng(0)
    x = 1e-3 * rng.standard_normal(44100)
    n0 = 30000
    x[n0:] += 0.4 * np.exp(-np.arange(44100 - n0) / 3000.0)
    assert check_bag.onset_lag(audio(x), n0 * NS // 44100 + 1) == 0


def test_no_onset_found_is_none() -> None:
    assert check_bag.onset_lag(audio(np.zeros(44100)), NS // 2) is None


def test_median_floors_lie_at_or_below_every_windows_median() -> None:
    rng = np.random.default_rng(4)
    for width in (48, 7):
        values = np.abs(rng.standard_normal(300))  # the steps of white noise
        count = values.size - width + 1
        medians = np.median(np.lib.stride_tricks.sliding_window_view(values, width), axis=1)
        floors = check_bag.median_floors(values, width, count)
        assert floors.shape == (count,) and (floors <= medians).all()
        # and near them, or it would prune nothing: about half of them (the quartile of twice the values)
        assert np.median(floors / medians) > 0.3


def first_attack_by_every_median(x: np.ndarray, context: int, search: int) -> int | None:
    """attack_step's rule with the median of every window computed."""
    step = np.abs(np.diff(x))
    medians = np.median(np.lib.stride_tricks.sliding_window_view(step[:-1], context)[: 2 * search], axis=1)
    for c in np.flatnonzero(step[context : context + 2 * search] > 5.0 * medians + 1e-6):
        n = c + context + 1
        if np.sqrt(np.mean(x[n : n + context // 2] ** 2)) > 2.5 * np.sqrt(np.mean(x[n - context : n] ** 2)) + 1e-6:
            return int(n)
    return None


def test_attack_step_finds_the_attack_that_every_median_finds() -> None:
    rng = np.random.default_rng(5)
    context, search = 48, 441
    found = 0
    for _ in range(200):
        x = 1e-3 * rng.standard_normal(2 * search + 2 * context + 1)
        start = int(rng.integers(context + 1, x.size))
        x[start:] += rng.uniform(0.0, 0.05) * rng.standard_normal(x.size - start)  # a burst, or nothing to find
        expected = first_attack_by_every_median(x, context, search)
        assert check_bag.attack_step(x, context, search) == expected
        found += expected is not None
    assert 0 < found < 200


def report_with_lags(lags) -> check_bag.BagReport:
    perfect = check_bag.score_class(np.array([1.0]), np.array([1.0]))
    return check_bag.BagReport(
        path="x.bag", topics={}, stream_problems=[], overall=perfect, per_drum={}, per_stick={}, sync_lags=list(lags)
    )


def test_sync_bar_exact_without_noise_majority_under_noise() -> None:
    assert check_bag.bars_failed(report_with_lags([0, 0, 1]), 0)  # noise off: every onset exact
    assert not check_bag.bars_failed(report_with_lags([0, 0, 0, None]), 0)  # a hit too soft to find is no fault
    assert not check_bag.bars_failed(report_with_lags([0, 2, -40, 3]), 8)  # one detection fooled by the noise
    assert check_bag.bars_failed(report_with_lags([441, 441, 0]), 8)  # most onsets a window late
