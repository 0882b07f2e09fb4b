"""Every drum_msgs type written to a bag by rosbag (genpy) reads back equal through the venv's rosbags."""
import io
from pathlib import Path

import pytest
import rosbag
import rospy
from drum_msgs.msg import AudioChunk, Beat, DrumHit, DrumHits, Score
from geometry_msgs.msg import Point
from rosbags.highlevel import AnyReader


def beat() -> Beat:
    return Beat(stamp=rospy.Time(1, 250000000), drum="SD", stick="right", velocity=0.75)


def hit() -> DrumHit:
    return DrumHit(stamp=rospy.Time(1, 250012345), drum="HH", stick="left", speed=1.8125,
                   position=Point(0.01, -0.02, 0.0))


def messages():
    score = Score(title="Basic rock beat", beats=[beat(), beat()])
    score.header.frame_id = "base"
    score.beats[1].drum = "T1"
    hits = DrumHits(window_start=rospy.Time(1, 250000000), window_end=rospy.Time(1, 260000000), hits=[hit()])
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


def test_rosbags_reads_every_type(bag_path: Path) -> None:
    with AnyReader([bag_path]) as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
        read = {c.topic: reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages()}
    assert types == {"/beat": "drum_msgs/msg/Beat", "/score": "drum_msgs/msg/Score", "/hit": "drum_msgs/msg/DrumHit",
                     "/hits": "drum_msgs/msg/DrumHits", "/audio": "drum_msgs/msg/AudioChunk"}
    assert stamp_ns(read["/beat"].stamp) == 1_250_000_000
    assert (read["/beat"].drum, read["/beat"].stick) == ("SD", "right")
    assert read["/beat"].velocity == pytest.approx(0.75)
    assert read["/score"].title == "Basic rock beat" and read["/score"].header.frame_id == "base"
    assert [b.drum for b in read["/score"].beats] == ["SD", "T1"]
    h = read["/hits"].hits[0]
    assert stamp_ns(h.stamp) == 1_250_012_345 and h.speed == 1.8125
    assert (h.position.x, h.position.y, h.position.z) == (0.01, -0.02, 0.0)
    assert stamp_ns(read["/hits"].window_end) - stamp_ns(read["/hits"].window_start) == 10_000_000
    audio = read["/audio"]
    assert (audio.sample_rate, audio.first_sample) == (44100, 441)
    assert audio.samples.tolist() == [0.0, 0.5, -1.0, 1.0]
