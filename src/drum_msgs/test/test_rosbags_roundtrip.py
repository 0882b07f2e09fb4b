"""Every drum_msgs type written to a bag by rosbag (genpy) reads back equal through the venv's rosbags."""

import dataclasses
import io
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import rosbag
import rospy
from geometry_msgs.msg import Point
from rosbags.highlevel import AnyReader

from drum_msgs.msg import AudioChunk, Beat, DrumHit, DrumHits, Score


def beat() -> Beat:
    return Beat(stamp=rospy.Time(1, 250000000), drum="SD", stick="right", velocity=0.75)


def hit() -> DrumHit:
    return DrumHit(
        stamp=rospy.Time(1, 250012345), drum="HH", stick="left", speed=1.8125, position=Point(0.01, -0.02, 0.0)
    )


def messages():
    score = Score(title="Basic rock beat", beats=[beat(), beat()])
    score.header.frame_id = "base"
    score.beats[1].drum = "T1"
    hits = DrumHits(window_start=rospy.Time(1, 250000000), window_end=rospy.Time(1, 260000000), hits=[hit()])
    hits.header.stamp, hits.header.frame_id = rospy.Time(1, 260000000), "base"
    audio = AudioChunk(sample_rate=44100, first_sample=441, samples=[0.0, 0.5, -1.0, 1.0])
    audio.header.stamp = rospy.Time(0, 10000000)
    return {"/beat": beat(), "/score": score, "/hit": hit(), "/hits": hits, "/audio": audio}


def stamp_ns(t) -> int:
    return t.sec * 1_000_000_000 + t.nanosec


@pytest.fixture()
def bag_path(tmp_path: Path) -> Path:
    path = tmp_path / "roundtrip.bag"
    with rosbag.Bag(str(path), "w") as bag:
        for topic, msg in messages().items():
            bag.write(topic, msg, rospy.Time(2))
    return path


def wire(msg) -> bytes:
    buffer = io.BytesIO()
    msg.serialize(buffer)
    return buffer.getvalue()


def test_rosbag_reads_back_equal(bag_path: Path) -> None:
    with rosbag.Bag(str(bag_path)) as bag:
        read = {topic: wire(msg) for topic, msg, _ in bag.read_messages()}
    assert read == {topic: wire(msg) for topic, msg in messages().items()}


def plain(value: Any) -> Any:
    """A message as nested dicts, lists and numbers, whether genpy's or rosbags' classes hold it."""
    if hasattr(value, "secs") and hasattr(value, "nsecs"):
        return value.secs * 1_000_000_000 + value.nsecs
    if hasattr(value, "sec") and hasattr(value, "nanosec"):
        return value.sec * 1_000_000_000 + value.nanosec
    if dataclasses.is_dataclass(value):
        return {f.name: plain(getattr(value, f.name)) for f in dataclasses.fields(value) if f.name != "__msgtype__"}
    if hasattr(value, "__slots__") and hasattr(value, "_type"):
        return {name: plain(getattr(value, name)) for name in value.__slots__}
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    return value


def test_rosbags_reads_every_type(bag_path: Path) -> None:
    with AnyReader([bag_path]) as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
        read = {c.topic: reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages()}
    assert types == {
        "/beat": "drum_msgs/msg/Beat",
        "/score": "drum_msgs/msg/Score",
        "/hit": "drum_msgs/msg/DrumHit",
        "/hits": "drum_msgs/msg/DrumHits",
        "/audio": "drum_msgs/msg/AudioChunk",
    }
    # Every field of every message, the headers and stamps included (the values are exact in float32).
    for topic, msg in messages().items():
        assert plain(read[topic]) == plain(msg), topic
    assert plain(read["/hits"])["hits"][0]["stamp"] == 1_250_012_345
    assert plain(read["/audio"])["samples"] == [0.0, 0.5, -1.0, 1.0]
