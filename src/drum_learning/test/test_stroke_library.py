"""The stroke library: what it learns from recorded commands and hits, and what it makes of desired events."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from drum_learning.motion.stroke_library import Event, StrokeLibrary, StrokeLibraryError, thin

PERIOD = 0.005
JOINTS = tuple(f"{side}_{j}" for side in ("left", "right") for j in ("s0", "s1", "e0", "e1", "w0", "w1", "w2"))
DRUMS = ("SD", "HH")


def stroke_motion(hits, duration: float) -> np.ndarray:
    """A command whose right_w1 dips by 0.1 rad at every SD hit and whose left_w1 dips at every HH hit, a raised
    cosine 0.2 s wide (rest elsewhere): each hit is at the bottom of a dip."""
    t = np.arange(int(round(duration / PERIOD)) + 1) * PERIOD
    q = np.zeros((t.size, len(JOINTS)))
    for time_s, drum in hits:
        col = JOINTS.index("right_w1" if drum == "SD" else "left_w1")
        near = np.abs(t - time_s) < 0.1
        q[near, col] -= 0.05 * (1 + np.cos(np.pi * (t[near] - time_s) / 0.1))
    return q


def recorded(hits, duration: float = 3.0, speed: float = 0.28) -> SimpleNamespace:
    """The parts of a data.trials.Trial that the library reads."""
    return SimpleNamespace(
        bag="synthetic.bag",
        joints=JOINTS,
        drums=DRUMS,
        trial_start_ns=0,
        command_position=stroke_motion(hits, duration),
        hit_stamp_ns=np.array([round(t * 1e9) for t, _ in hits], np.int64),
        hit_drum=np.array([DRUMS.index(d) for _, d in hits]),
        hit_stick=np.array([1 if d == "SD" else 0 for _, d in hits], np.int8),
        hit_speed=np.full(len(hits), speed),
    )


TRAINING = [
    recorded([(0.5, "SD"), (1.0, "SD"), (1.6, "SD"), (0.8, "HH"), (1.5, "HH")]),
    recorded([(0.6, "SD"), (1.3, "SD"), (0.7, "HH"), (1.1, "HH"), (2.0, "HH")]),
]


def test_a_recorded_trial_is_played_back_from_its_own_hits() -> None:
    library = StrokeLibrary.fit(TRAINING, PERIOD)
    trial = TRAINING[0]
    events = [Event(t / 1e9, DRUMS[d], 0.7) for t, d in zip(trial.hit_stamp_ns, trial.hit_drum)]
    t, q = library.generate(events, 3.0)
    assert q.shape == trial.command_position.shape
    np.testing.assert_allclose(q, trial.command_position, atol=1e-12)


def test_new_intervals_put_the_bottom_of_each_stroke_at_its_event() -> None:
    library = StrokeLibrary.fit(TRAINING, PERIOD)
    wanted = [0.55, 1.12, 1.71, 2.4]  # intervals the recordings never had
    t, q = library.generate([Event(x, "SD") for x in wanted], 3.0)
    w1 = q[:, JOINTS.index("right_w1")]
    bottoms = [t[k] for k in range(1, len(t) - 1) if w1[k] < w1[k - 1] and w1[k] <= w1[k + 1] and w1[k] < -0.09]
    np.testing.assert_allclose(bottoms, wanted, atol=PERIOD)
    assert np.abs(q[:, JOINTS.index("left_w1")]).max() == 0.0  # no HH event: the left stick rests


def test_the_stick_and_the_shortest_interval_come_from_the_recordings() -> None:
    library = StrokeLibrary.fit(TRAINING, PERIOD)
    assert library.stick_of == {"SD": "right", "HH": "left"}
    assert library.sticks["right"].shortest_s["SD>SD"] == pytest.approx(0.5)
    assert library.sticks["left"].shortest_s["HH>HH"] == pytest.approx(0.4)


def test_events_too_close_for_the_recordings_lose_the_less_confident() -> None:
    shortest = {"SD>SD": 0.5}
    events = [
        Event(1.0, "SD", confidence=0.9),
        Event(1.2, "SD", confidence=0.4),
        Event(1.4, "SD", confidence=0.8),
        Event(2.0, "SD", confidence=0.1),
    ]
    assert [e.time_s for e in thin(events, shortest)] == [1.0, 2.0]
    assert [e.time_s for e in thin(events[:3], {"SD>SD": 0.1})] == [1.0, 1.2, 1.4]


def test_saved_and_loaded_it_generates_the_same_motion(tmp_path: Path) -> None:
    library = StrokeLibrary.fit(TRAINING, PERIOD)
    library.save(tmp_path / "lib.npz")
    again = StrokeLibrary.load(tmp_path / "lib.npz")
    events = [Event(0.7, "SD"), Event(1.4, "SD"), Event(0.9, "HH")]
    np.testing.assert_array_equal(library.generate(events, 2.5)[1], again.generate(events, 2.5)[1])
    assert not list(tmp_path.glob("*.partial"))


def test_no_command_to_learn_from_is_an_error(tmp_path: Path) -> None:
    empty = recorded([(0.5, "SD")])
    empty.command_position = np.zeros((0, len(JOINTS)))
    with pytest.raises(StrokeLibraryError, match="trajectory command"):
        StrokeLibrary.fit([empty], PERIOD)
    (tmp_path / "bad.npz").write_bytes(b"not a library")
    with pytest.raises(StrokeLibraryError, match="bad.npz"):
        StrokeLibrary.load(tmp_path / "bad.npz")
