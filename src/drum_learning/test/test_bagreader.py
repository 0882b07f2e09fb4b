"""io.bagreader: every stream of a synthesised bag reads back with header stamps; broken bags give BagError naming
them."""

from pathlib import Path

import numpy as np
import pytest
from bagfactory import JOINTS, SyntheticTrial, audio_signal, frame_time, joint_angle

from conftest import make_bag
from drum_learning.io import bagreader
from drum_learning.io.bagreader import BagError


def test_streams_read_back(default_bag: Path) -> None:
    trial = SyntheticTrial()
    s = bagreader.read_trial_bag(default_bag)
    assert s.title == "Test beat" and s.score.stamp_ns == 500_000_000
    assert s.trial_interval_ns() == (500_000_000, 1_500_000_000)
    # header stamps, not the (offset, jittered) receive times
    assert s.images.stamp_ns[:3].tolist() == [round(frame_time(trial, k) * 1e9) for k in range(3)]
    assert s.images.frames.shape[1:] == (64, 64, 3) and s.images.frames[3, 0, 0].tolist() == [3, 0, 7]
    assert s.joint_states.names == tuple(JOINTS)
    np.testing.assert_allclose(s.joint_states.position[10], joint_angle(10 / 200.0)[0])
    assert s.hits.hit_drum.tolist() == ["SD", "HH", "T1"]
    assert s.hits.hit_stamp_ns.tolist() == [700_000_000, 950_000_000, 1_200_000_000]
    assert s.hits.hit_speed.tolist() == [2.0, 1.5, 2.5]
    assert (s.hits.start_ns[1:] == s.hits.end_ns[:-1]).all()
    assert s.audio.sample_rate == 44100 and s.audio.start_sample == 0
    np.testing.assert_array_equal(s.audio.samples, audio_signal(trial, s.audio.samples.size))
    assert s.score.beat_drum.tolist() == ["SD", "HH", "T1"] and s.score.beat_stick.tolist() == ["right", "left", "left"]
    assert s.trial_done is not None and s.trial_done.ok and s.trial_done.hits == 3
    assert s.camera_info is not None and s.camera_info.width == 64
    assert len(s.trajectories) == 1 and s.trajectories[0].positions.shape == (11, 14)
    assert bagreader.check_streams(s) == []


@pytest.mark.parametrize(
    "defect, expected",
    [
        (dict(truncate_to=0.6), "truncated or corrupt"),
        (dict(omit_topics=("/drum/audio",)), "no messages on /drum/audio"),
        (dict(drop_audio_chunk=40), "/drum/audio: 1 gap(s); the first of 441 samples after sample 17640"),
        (dict(drop_hits_window=20), "/drum/hits: 1 gap(s) between windows"),
        (dict(drop_frames=(30,)), "/head_camera/image_raw: 1 gap(s)"),
        (dict(no_trial_done=True), "/drum_sim/trial_done: no message"),
    ],
)
def test_broken_bag_names_file_and_problem(tmp_path: Path, defect, expected: str) -> None:
    bag = make_bag(tmp_path / "broken_trial.bag", **defect)
    with pytest.raises(BagError) as err:
        bagreader.read_trial_bag(bag)
    assert str(err.value).startswith(str(bag) + ": ")
    assert expected in str(err.value)
    assert err.value.path == bag


def test_not_a_bag(tmp_path: Path) -> None:
    for name, content in (("empty.bag", b""), ("text.bag", b"hello, not a bag\n")):
        (tmp_path / name).write_bytes(content)
        with pytest.raises(BagError, match=name):
            bagreader.read_bag(tmp_path / name)
    with pytest.raises(BagError, match="no such file"):
        bagreader.read_bag(tmp_path / "missing.bag")


def test_problems_listed_without_raising(tmp_path: Path) -> None:
    """The checker's view: read_bag succeeds, check_streams lists every problem."""
    s = bagreader.read_bag(make_bag(tmp_path / "two.bag", drop_audio_chunk=5, drop_hits_window=5))
    streams = sorted(p.stream for p in bagreader.check_streams(s))
    assert streams == ["/drum/audio", "/drum/hits"]


def test_trial_not_covered(tmp_path: Path) -> None:
    """Streams that stop before the trial ends (recording cut) are named."""
    bag = tmp_path / "short.bag"
    from bagfactory import write_trial_bag

    write_trial_bag(bag, SyntheticTrial(record_s=-0.3))
    problems = [str(p) for p in bagreader.check_streams(bagreader.read_bag(bag))]
    assert any(p.startswith("/drum/audio: covers") for p in problems)
    assert any(p.startswith("/joint_states: covers") for p in problems)
