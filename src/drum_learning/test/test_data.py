"""data.trials: alignment of every modality to the camera frames, the content-keyed cache, skipping broken bags,
splits."""

import logging
import shutil
from pathlib import Path

import numpy as np
import pytest
from bagfactory import SyntheticTrial, audio_signal, frame_time, joint_angle, write_trial_bag

from conftest import make_bag
from drum_learning.config import FeatureConfig
from drum_learning.data import trials
from drum_learning.io.bagreader import BagError

FC = FeatureConfig()


@pytest.fixture(scope="module")
def trial(default_bag: Path) -> trials.Trial:
    return trials.load_trial(default_bag, None, FC)


def test_frames_are_the_camera_frames_of_the_trial(trial: trials.Trial) -> None:
    synth = SyntheticTrial()
    # frames stamped in [0.5, 1.5] s: camera frames 25..74 (at 0.0073 + k / 50)
    expected = [round(frame_time(synth, k) * 1e9) for k in range(25, 75)]
    assert trial.n_frames == 50 and trial.frame_stamp_ns.tolist() == expected
    assert trial.image.shape == (50, 64, 64, 3) and trial.image.dtype == np.uint8
    assert trial.image[:, 0, 0, 0].tolist() == list(range(25, 75))  # the frame index drawn in pixel (0, 0)
    assert trial.title == "Test beat" and trial.trial_start_ns == 500_000_000 and trial.trial_end_ns == 1_500_000_000
    # bounds half-way between stamps (the outer ones half a period out), clipped to the trial
    b = trial.frame_bound_ns
    assert b[0] == 500_000_000 and b[-1] == trial.frame_stamp_ns[-1] + 10_000_000 == 1_497_300_000
    assert (b[1:-1] == trial.frame_stamp_ns[:-1] + 10_000_000).all()


def test_joints_interpolated_at_frame_times(trial: trials.Trial) -> None:
    t_js = np.arange(0, 321) / 200.0
    q_js = joint_angle(t_js)[:, :14]
    t = trial.frame_stamp_ns / 1e9
    want = np.stack([np.interp(t, t_js, q_js[:, j]) for j in range(14)], axis=1)
    np.testing.assert_allclose(trial.joint_position, want, atol=1e-12)
    np.testing.assert_allclose(trial.joint_position, joint_angle(t)[:, :14], atol=1e-3)  # close to the motion itself
    assert trial.joints == FC.joints and trial.joint_position.shape == (50, 14)


def test_audio_spans_add_up_to_the_stream(trial: trials.Trial) -> None:
    sb = trial.audio_sample_bound
    assert sb[0] == 22050 and sb[-1] == 66031  # the first samples at or after 0.5 s and 1.4973 s
    spans = np.diff(sb)
    assert (spans > 0).all() and spans.sum() == trial.audio_samples.size
    assert (spans[1:-1] == 882).all()  # 20 ms of 44.1 kHz between interior frames
    whole = audio_signal(SyntheticTrial(), 70560)
    np.testing.assert_array_equal(
        np.concatenate([trial.audio_of_frame(k) for k in range(trial.n_frames)]), whole[22050:66031]
    )
    assert trial.audio_logmel.shape == (50, FC.n_mels, FC.columns_per_frame)
    assert np.isfinite(trial.audio_logmel).all()


def test_hits_land_in_the_nearest_frame(trial: trials.Trial) -> None:
    hits = np.array([700_000_000, 950_000_000, 1_200_000_000])
    nearest = np.abs(hits[:, None] - trial.frame_stamp_ns[None]).argmin(axis=1)
    assert trial.hit_stamp_ns.tolist() == hits.tolist() and trial.hit_frame.tolist() == nearest.tolist()
    assert [trial.drums[d] for d in trial.hit_drum] == ["SD", "HH", "T1"]
    assert trial.hit_stick.tolist() == [1, 0, 0]
    assert trial.contact_count.sum() == 3
    for k, d, speed in zip(nearest, trial.hit_drum, [2.0, 1.5, 2.5]):
        assert trial.contact_count[k, d] == 1 and trial.impact_speed[k, d] == pytest.approx(speed)
        # the onset is loudest in the frame the hit belongs to (a 23 ms FFT window leaks into its neighbours)
        loudness = trial.audio_logmel[k - 2 : k + 3].max(axis=(1, 2))
        assert loudness.argmax() == 2 and loudness[2] > loudness[0] + 20
    tactile = trial.tactile()
    assert tactile.shape == (50, 12) and tactile[:, :6].sum() == 3
    assert [trial.drums[d] for d in trial.beat_drum] == ["SD", "HH", "T1"]


def test_images_resized_to_the_model_input(default_bag: Path) -> None:
    small = trials.load_trial(default_bag, None, FeatureConfig(image_size=16))
    assert small.image.shape == (50, 16, 16, 3)


def test_cache_reused_and_keyed_by_content(tmp_path: Path, default_bag: Path, monkeypatch) -> None:
    cache = tmp_path / "cache"
    first = trials.load_trial(default_bag, cache, FC)
    entries = list(cache.glob("*.npz"))
    assert len(entries) == 1 and entries[0].name == first.key + ".npz"
    assert not list(cache.glob("*.partial"))
    with np.load(entries[0], allow_pickle=False) as z:  # plain arrays, no pickled objects
        assert z["image"].dtype == np.uint8

    def no_reading(*args, **kwargs):
        raise AssertionError("the bag was read again")

    monkeypatch.setattr(trials.bagreader, "read_trial_bag", no_reading)
    again = trials.load_trial(default_bag, cache, FC)
    renamed = tmp_path / "renamed.bag"
    shutil.copy(default_bag, renamed)
    copy = trials.load_trial(renamed, cache, FC)  # same bytes, another name: the same entry
    assert copy.key == first.key and copy.bag == str(renamed)
    for name in trials.Trial.ARRAYS:
        np.testing.assert_array_equal(getattr(again, name), getattr(first, name))
    monkeypatch.undo()

    other = write_trial_bag(tmp_path / "other.bag", SyntheticTrial(seed=9))  # other content: another entry
    assert trials.load_trial(other, cache, FC).key != first.key
    assert trials.load_trial(default_bag, cache, FeatureConfig(n_mels=32)).key != first.key  # other features too
    assert len(list(cache.glob("*.npz"))) == 3

    entries[0].write_bytes(b"damaged")  # a damaged entry is rebuilt, not used
    rebuilt = trials.load_trial(default_bag, cache, FC)
    np.testing.assert_array_equal(rebuilt.audio_logmel, first.audio_logmel)


def test_load_trials_skips_broken_bags_by_name(tmp_path: Path, default_bag: Path, caplog) -> None:
    shutil.copy(default_bag, tmp_path / "good.bag")
    make_bag(tmp_path / "truncated.bag", truncate_to=0.5)
    make_bag(tmp_path / "no_audio.bag", omit_topics=("/drum/audio",))
    with caplog.at_level(logging.WARNING):
        loaded = trials.load_trials([tmp_path], tmp_path / "cache", FC, progress=False)
    assert [Path(t.bag).name for t in loaded.trials] == ["good.bag"]
    assert sorted(e.path.name for e in loaded.skipped) == ["no_audio.bag", "truncated.bag"]
    assert "truncated.bag" in caplog.text and "no_audio.bag: no messages on /drum/audio" in caplog.text
    assert len(list((tmp_path / "cache").glob("*.npz"))) == 1  # nothing cached for the broken ones


def test_unknown_drum_is_an_error(tmp_path: Path) -> None:
    bag = write_trial_bag(tmp_path / "bd.bag", SyntheticTrial(hits=((0.2, "SD", 1.0),)))
    with pytest.raises(BagError, match="bd.bag: hits on drum"):
        trials.load_trial(bag, None, FeatureConfig(drums=("HH",)))


def test_split_by_tab_is_disjoint_and_deterministic() -> None:
    titles = [f"tab {i}" for i in range(10)] * 3
    split = trials.split_by_tab(titles, 0.2, 0.2, seed=1)
    assert len(split.train) == 6 and len(split.val) == 2 and len(split.test) == 2
    assert set(split.train) | set(split.val) | set(split.test) == set(titles)
    assert not (set(split.train) & set(split.test)) and not (set(split.val) & set(split.test))
    assert trials.split_by_tab(reversed(titles), 0.2, 0.2, seed=1) == split
    assert trials.split_by_tab(titles, 0.2, 0.2, seed=2) != split
    forced = trials.split_by_tab(titles, 0.2, 0.2, seed=1, test_tabs=["tab 0"])
    assert "tab 0" in forced.test and len(forced.test) == 2
    assert trials.split_by_tab(["a", "b"], 0.2, 0.2).train == ["a", "b"]  # too few tabs to hold any out


def test_windows_cover_every_frame(trial: trials.Trial) -> None:
    norm = trials.Normalizer.fit([trial])
    ds = trials.TrialDataset([trial], norm, window=16, stride=10, tactile=True)
    assert [s for _, s in ds.windows] == [0, 10, 20, 30, 34]  # the last window ends at the last frame
    item = ds[1]
    assert item["image"].shape == (16, 3, 64, 64) and item["audio"].shape == (16, 1, 64, 4)
    assert item["joints"].shape == (16, 14) and item["tactile"].shape == (16, 12)
    x = trials.model_inputs(trial, norm)
    assert abs(float(x["joints"].mean())) < 1e-5 and abs(float(x["audio"].mean())) < 1e-4
    np.testing.assert_allclose(norm.denormalize("joints", x["joints"]), trial.joint_position, atol=1e-5)
    assert trials.Normalizer.from_dict(norm.to_dict()) == norm
