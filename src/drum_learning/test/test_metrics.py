"""evaluation.metrics: every number of the evaluation against values worked out by hand on tiny inputs."""

import numpy as np
import pytest

from drum_learning import check_bag
from drum_learning.evaluation import metrics


def test_subsets_of_three_and_four_modalities() -> None:
    s3 = metrics.input_subsets(("image", "audio", "joints"))
    assert len(s3) == 7 and s3[0] == ("image",) and s3[-1] == ("image", "audio", "joints")
    assert [metrics.subset_name(s) for s in s3[3:6]] == ["image+audio", "image+joints", "audio+joints"]
    assert len(metrics.input_subsets(("image", "audio", "joints", "tactile"))) == 15


def test_segments_tile_from_the_start() -> None:
    assert metrics.segment_starts(10, 4) == [0, 4]
    assert metrics.segment_starts(3, 4) == []
    idx = metrics.SegmentIndex.of_lengths([10, 8], 4)
    assert (idx.trial, idx.start, len(idx)) == ([0, 0, 1, 1], [0, 4, 0, 4], 4)


def test_mse_ratios() -> None:
    e = metrics.entry(0.5, 2.0, 0.25)
    assert (e.vs_mean, e.vs_nn) == (0.25, 2.0)
    assert metrics.ratio(0.0, 0.0) == 0.0 and metrics.ratio(1.0, 0.0) == float("inf")
    assert metrics.mse(np.array([1.0, 3.0]), np.array([0.0, 0.0])) == 5.0


def test_training_mean_is_per_element_over_all_frames() -> None:
    a = {"joints": np.array([[0.0, 2.0], [2.0, 2.0]], np.float32)}
    b = {"joints": np.array([[4.0, 8.0]], np.float32)}
    np.testing.assert_allclose(metrics.training_mean([a, b], "joints"), [2.0, 4.0])


def test_sliding_window_distances_by_hand() -> None:
    train = np.array([[0.0], [1.0], [2.0], [3.0]])
    query = np.array([[1.0], [2.0]])
    # t=0: (1-0)^2+(2-1)^2=2; t=1: 0; t=2: (1-2)^2+(2-3)^2=2
    np.testing.assert_allclose(metrics.sliding_window_distances(query, train, 2), [2.0, 0.0, 2.0], atol=1e-9)


def test_nearest_window_never_crosses_trials_and_uses_only_the_inputs() -> None:
    # two training trials of 3 frames; joints decide in one direction, audio in the other
    t1 = {"joints": np.array([[0.0], [0.0], [5.0]], np.float32), "audio": np.array([[9.0], [9.0], [9.0]], np.float32)}
    t2 = {"joints": np.array([[5.0], [6.0], [7.0]], np.float32), "audio": np.array([[0.0], [0.0], [0.0]], np.float32)}
    bank = metrics.TrainingBank.build([t1, t2], ("joints", "audio"), 2)
    assert bank.valid_start.tolist() == [True, True, False, True, True]  # start 2 would join the two trials
    query = {"joints": np.array([[5.0], [5.0]], np.float32), "audio": np.array([[9.0], [9.0]], np.float32)}
    seg = metrics.SegmentIndex([0], [0], 2)
    found = metrics.nearest_windows(bank, [query], seg, ("joints", "audio"), [("joints",), ("audio",)])
    # by joints: frames (5,5) nearest (5,6) = bank start 3 (dist 1), not the cross-trial (5,5) at start 2
    assert found[("joints",)].tolist() == [3]
    assert found[("audio",)].tolist() in ([0], [1])
    np.testing.assert_array_equal(metrics.bank_window(bank, [t1, t2], 3, "joints"), [[5.0], [6.0]])


def test_recall_at_k_by_hand() -> None:
    sim = np.array(
        [
            [0.9, 0.1, 0.0],  # query 0: own item first
            [0.8, 0.5, 0.7],  # query 1: own item third
            [0.2, 0.6, 0.6],
        ]
    )  # query 2: tied with item 1 -> counts as rank 2
    assert metrics.recall_at_k(sim, 1) == pytest.approx(1 / 3)
    assert metrics.recall_at_k(sim, 2) == pytest.approx(2 / 3)
    assert metrics.recall_at_k(sim, 5) == 1.0
    np.testing.assert_allclose(
        metrics.cosine_similarity(np.array([[1.0, 0.0]]), np.array([[2.0, 0.0], [0.0, 3.0]])), [[1.0, 0.0]]
    )


def test_onset_scores_by_hand() -> None:
    beats = np.array([1.0, 1.5, 2.0, 2.5])
    drums = ["SD", "HH", "SD", "T1"]
    sticks = ["right", "left", "right", "left"]
    # beat 1: 10 ms late, right drum; beat 2: 30 ms early, right drum; beat 3: on time, WRONG drum; beat 4: missed;
    # one extra hit far away.
    hits = np.array([1.010, 1.470, 2.0, 3.5])
    h_drums, h_sticks = ["SD", "HH", "T2", "SD"], ["right", "left", "right", "right"]
    s = metrics.score_onsets(beats, drums, sticks, hits, h_drums, h_sticks)
    assert (s.beats, s.hits, s.matched_50ms, s.matched_20ms, s.matched_in_time) == (4, 4, 2, 1, 3)
    assert s.onset_f1_50ms == pytest.approx(2 * 2 / 8)
    assert s.onset_f1_20ms == pytest.approx(2 * 1 / 8)
    assert s.right_drum_accuracy == pytest.approx(2 / 3)
    assert s.mean_timing_error_ms == pytest.approx(20.0)
    assert s.mean_signed_error_ms == pytest.approx(-10.0)
    assert sorted(s.timing_errors_ms) == pytest.approx([-30.0, 10.0])
    # the same F1 as check_bag's own scoring
    overall, _ = check_bag.score_labelled(beats, metrics.labels(drums, sticks), hits, metrics.labels(h_drums, h_sticks))
    assert overall.f1_50ms == s.onset_f1_50ms


def test_simultaneous_beats_on_two_drums() -> None:
    s = metrics.score_onsets(
        np.array([1.0, 1.0]), ["HH", "SD"], ["left", "right"], np.array([1.001, 1.002]), ["SD", "HH"], ["right", "left"]
    )
    assert (s.onset_f1_50ms, s.onset_f1_20ms, s.right_drum_accuracy) == (1.0, 1.0, 1.0)


def test_pooled_onsets_count_every_match() -> None:
    a = metrics.score_onsets(np.array([1.0]), ["SD"], ["right"], np.array([1.0]), ["SD"], ["right"])
    b = metrics.score_onsets(np.array([1.0, 2.0, 3.0]), ["SD"] * 3, ["right"] * 3, np.zeros(0), [], [])
    p = metrics.pool_onsets([a, b])
    assert (p.beats, p.hits, p.matched_50ms) == (4, 1, 1)
    assert p.onset_f1_50ms == pytest.approx(2 * 1 / 5)
    assert b.onset_f1_50ms == 0.0 and b.right_drum_accuracy == 0.0


def test_best_lag_finds_a_late_copy() -> None:
    t = np.arange(200) * 0.02
    ref = np.stack([np.sin(2 * np.pi * 1.3 * t), np.cos(2 * np.pi * 0.7 * t)], axis=1)
    late = np.roll(ref, 3, axis=0)  # 3 frames = 60 ms late
    assert metrics.best_lag(ref, late, 0.02) == pytest.approx(0.06)
    assert metrics.best_lag(ref, np.roll(ref, -2, axis=0), 0.02) == pytest.approx(-0.04)


def test_tactile_rms_scale_by_hand() -> None:
    """Normalizer.fit(tactile_scale="rms"): each tactile column by its RMS over frames, with a floor."""
    from types import SimpleNamespace

    from drum_learning.data.trials import Normalizer

    contact = np.zeros((4, 2), np.int32)
    contact[1, 0] = 1  # drum 0 struck in 1 of 4 frames, drum 1 never
    speed = np.zeros((4, 2), np.float32)
    speed[1, 0] = 2.0
    t = SimpleNamespace(
        image=np.zeros((4, 2, 2, 3), np.uint8),
        audio_logmel=np.zeros((4, 3, 2), np.float32),
        joint_position=np.zeros((4, 14)),
        impact_speed=speed,
        drums=("SD", "HH"),
        tactile=lambda: np.concatenate([contact, speed], axis=1).astype(np.float32),
    )
    rms = Normalizer.fit([t], tactile_scale="rms").tactile_scale
    np.testing.assert_allclose(rms, [0.5, Normalizer.MIN_TACTILE_RMS, 1.0, Normalizer.MIN_TACTILE_RMS])
    assert Normalizer.fit([t]).tactile_scale == [1.0, 1.0, 2.0, 2.0]  # "max", the default
    with pytest.raises(ValueError, match="tactile_scale"):
        Normalizer.fit([t], tactile_scale="std")
