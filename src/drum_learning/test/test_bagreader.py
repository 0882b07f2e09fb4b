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


def _append_messages(path: Path, messages: list[tuple[str, object]]) -> Path:
    """Appends these (topic, message) pairs to the bag, one millisecond apart after its own messages."""
    import rosbag
    import rospy

    with rosbag.Bag(str(path), "a") as bag:
        for i, (topic, msg) in enumerate(messages):
            bag.write(topic, msg, rospy.Time(200, i * 1_000_000), raw=isinstance(msg, tuple))
    return path


def _joint_state(stamp_s: int, names: list[str], position: list[float], velocity: list[float]) -> object:
    import rospy
    from sensor_msgs.msg import JointState

    msg = JointState(name=names, position=position, velocity=velocity)
    msg.header.stamp = rospy.Time(stamp_s)
    msg.header.frame_id = "base"
    return msg


def test_joint_states_that_list_other_joints_fill_their_own_cells(tmp_path: Path) -> None:
    """A message that lists other joints, or no velocities, fills only its own cells; the names are their union."""
    extra = [
        _joint_state(51, ["left_s0", "extra"], [3.0, 4.0], []),
        _joint_state(50, ["extra", "left_s0"], [1.0, 2.0], [0.1, 0.2]),
    ]
    bag = _append_messages(make_bag(tmp_path / "js.bag"), [("/joint_states", m) for m in extra])
    js = bagreader.read_bag(bag).joint_states
    assert js.names == tuple(JOINTS) + ("extra",)
    assert js.stamp_ns[-2:].tolist() == [50 * 10**9, 51 * 10**9]
    left_s0, extra_column = js.names.index("left_s0"), len(JOINTS)
    np.testing.assert_array_equal(js.position[-2:, [left_s0, extra_column]], [[2.0, 1.0], [3.0, 4.0]])
    np.testing.assert_array_equal(js.velocity[-2:, [left_s0, extra_column]], [[0.2, 0.1], [np.nan, np.nan]])
    assert np.isnan(js.position[-2:, 1:extra_column]).all() and np.isnan(js.position[:-2, extra_column]).all()
    np.testing.assert_allclose(js.position[10, :extra_column], joint_angle(10 / 200.0)[0])


def test_trajectory_with_uneven_points_reads_each_point(tmp_path: Path) -> None:
    """Points with and without velocities: the ones without get NaN rows, the positions all read back."""
    import rospy
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    uneven = JointTrajectory(joint_names=["a", "b"])
    uneven.header.stamp = rospy.Time(60)
    uneven.points = [
        JointTrajectoryPoint(positions=[0.0, 1.0], velocities=[0.5, 0.5], time_from_start=rospy.Duration(0, 0)),
        JointTrajectoryPoint(positions=[2.0, 3.0], time_from_start=rospy.Duration(1, 500)),
    ]
    bag = _append_messages(make_bag(tmp_path / "t.bag"), [(bagreader.TOPIC_TRAJECTORY, uneven)])
    planned, appended = bagreader.read_bag(bag).trajectories
    assert appended.stamp_ns == 60 * 10**9 and appended.joint_names == ("a", "b")
    assert appended.time_from_start_ns.tolist() == [0, 1_000_000_500]
    np.testing.assert_array_equal(appended.positions, [[0.0, 1.0], [2.0, 3.0]])
    np.testing.assert_array_equal(appended.velocities, [[0.5, 0.5], [np.nan, np.nan]])
    assert planned.positions.shape == (11, 14) and np.isnan(planned.velocities).all()
    assert planned.time_from_start_ns[[3, -1]].tolist() == [300_000_000, 10**9]
    np.testing.assert_allclose(planned.positions[3], joint_angle(0.5 + 0.3)[0, :14])


def test_a_cut_joint_state_names_the_bag(tmp_path: Path) -> None:
    from io import BytesIO

    from sensor_msgs.msg import JointState

    buffer = BytesIO()
    _joint_state(60, ["a"], [1.0], [2.0]).serialize(buffer)
    cut = (JointState._type, buffer.getvalue()[:-4], JointState._md5sum, None, JointState)
    bag = _append_messages(make_bag(tmp_path / "cut.bag"), [("/joint_states", cut)])
    with pytest.raises(BagError, match=r"cut\.bag: .*JointState of \d+ bytes"):
        bagreader.read_bag(bag)


def _per_topic(pairs) -> dict[str, list[bytes]]:
    out: dict[str, list[bytes]] = {}
    for conn, data in pairs:
        out.setdefault(conn.topic, []).append(bytes(data))
    return out


def test_messages_read_by_chunk_are_rosbags_messages(tmp_path: Path) -> None:
    """Each topic's messages in rosbags' order over many chunks, a topic from two publishers (connections) included,
    its ties in time kept in the connections' order; rosbags' writer lays its headers out unlike rosbag's."""
    from rosbags.rosbag1 import Reader, Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS1_NOETIC)
    path = tmp_path / "two.bag"
    with Writer(path) as writer:
        writer.chunk_threshold = 200
        x_a = writer.add_connection("/x", "std_msgs/msg/String", typestore=store, callerid="/a")
        y = writer.add_connection("/y", "std_msgs/msg/String", typestore=store, callerid="/a")
        x_b = writer.add_connection("/x", "std_msgs/msg/String", typestore=store, callerid="/b")
        for i in range(30):
            for conn in (x_b, y, x_a):
                text = f"{conn.ext.callerid} {conn.topic} {i}".encode()
                writer.write(conn, 10**9 + (i // 2) * 10**6, len(text).to_bytes(4, "little") + text)
    with Reader(path) as reader:
        assert len(reader.chunk_infos) > 10
        expected = _per_topic((c, d) for c, _, d in reader.messages())
        read = _per_topic(bagreader._messages_by_connection(reader, reader.connections))
        rosbags_connections = [
            (c.id, c.topic, c.msgtype, c.digest, c.msgdef.data, c.msgcount) for c in reader.connections
        ]
    assert read == expected and len(read["/x"]) == 60 and len(read["/y"]) == 30
    # The bag's own index gives the same connections and messages, in the same order.
    plain = bagreader._PlainBag.read(path)
    assert plain is not None
    assert [(c.id, c.topic, c.msgtype, c.digest, c.msgdef.data, c.msgcount) for c in plain.connections] == (
        rosbags_connections
    )
    by_topic: dict[str, list] = {}
    for c in plain.connections:
        by_topic.setdefault(c.topic, []).append(c)
    runs = [(conn, data) for conns in by_topic.values() for conn, datas in plain.runs(conns) for data in datas]
    assert _per_topic(runs) == expected


def assert_same_streams(a, b, where: str = "streams") -> None:
    """Two readings of a bag hold the same values, array for array."""
    import dataclasses

    if dataclasses.is_dataclass(a):
        assert type(a) is type(b), where
        for f in dataclasses.fields(a):
            assert_same_streams(getattr(a, f.name), getattr(b, f.name), f"{where}.{f.name}")
    elif isinstance(a, np.ndarray):
        assert a.dtype == b.dtype and a.shape == b.shape, where
        np.testing.assert_array_equal(a, b, err_msg=where)
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same_streams(x, y, f"{where}[{i}]")
    elif isinstance(a, dict):
        assert a.keys() == b.keys(), where
        for k in a:
            assert_same_streams(a[k], b[k], f"{where}[{k}]")
    else:
        assert a == b, where


def test_a_bag_read_from_its_own_index_is_what_rosbags_reads(default_bag: Path, monkeypatch) -> None:
    """rosbag's layout (the synthesised bags are rosbag's): read through _PlainBag; the same through rosbags' reader."""
    assert bagreader._PlainBag.read(default_bag) is not None
    plain = bagreader.read_bag(default_bag)
    monkeypatch.setattr(bagreader._PlainBag, "read", classmethod(lambda cls, path: None))
    assert_same_streams(plain, bagreader.read_bag(default_bag))


@pytest.mark.parametrize("cut", [0.3, 0.7, 0.999])
def test_a_cut_bag_is_read_by_rosbags_and_named(default_bag: Path, tmp_path: Path, cut: float) -> None:
    data = default_bag.read_bytes()
    bag = tmp_path / "cut.bag"
    bag.write_bytes(data[: int(len(data) * cut)])
    assert bagreader._PlainBag.read(bag) is None
    with pytest.raises(BagError, match="cut.bag"):
        bagreader.read_bag(bag)


def _record(fields: list[tuple[bytes, bytes]], data: bytes) -> bytes:
    header = b"".join(len(k + b"=" + v).to_bytes(4, "little") + k + b"=" + v for k, v in fields)
    return len(header).to_bytes(4, "little") + header + len(data).to_bytes(4, "little") + data


def test_a_message_is_found_under_any_header_layout() -> None:
    """rosbag's own layout (the fast look), fields in another order, and a connection record before the message."""
    conn, time = (3).to_bytes(4, "little"), bytes(range(8))
    rosbags_layout = _record([(b"conn", conn), (b"op", b"\x02"), (b"time", time)], b"payload")
    assert bagreader._message_at(b"xx" + rosbags_layout, 2) == b"payload"
    other_order = _record([(b"op", b"\x02"), (b"time", time), (b"conn", conn)], b"second")
    connection = _record([(b"conn", conn), (b"op", b"\x07"), (b"topic", b"/x")], b"a connection header")
    assert bagreader._message_at(other_order, 0) == b"second"
    assert bagreader._message_at(connection + other_order, 0) == b"second"
    one_field_more = _record([(b"conn", conn), (b"op", b"\x02"), (b"time", time), (b"x", b"1")], b"third")
    assert bagreader._message_at(one_field_more, 0) == b"third"


@pytest.mark.parametrize("cut", [1, 10])
def test_a_cut_message_record_is_an_error(cut: int) -> None:
    record = _record([(b"conn", bytes(4)), (b"op", b"\x02"), (b"time", bytes(8))], b"payload")
    with pytest.raises(Exception, match="whole message record|unpack"):
        bagreader._message_at(record[:-cut], 0)


@pytest.mark.parametrize(
    "topic, together, one_by_one",
    [
        (bagreader.TOPIC_JOINT_STATES, bagreader._uniform_joint_states, bagreader._joint_states),
        (
            bagreader.TOPIC_IMAGE,
            lambda d: bagreader._uniform_images(Path("x.bag"), d),
            lambda m: bagreader._images(Path("x.bag"), m),
        ),
        (bagreader.TOPIC_AUDIO, bagreader._uniform_audio, bagreader._audio),
        (bagreader.TOPIC_HITS, bagreader._hit_windows_from_bytes, bagreader._hit_windows),
    ],
)
def test_a_stream_decoded_together_is_what_rosbags_gives_one_by_one(default_bag: Path, topic, together, one_by_one):
    """Messages of one layout, decoded as the rows of one array, against rosbags' deserialiser message by message."""
    import dataclasses

    from rosbags.rosbag1 import Reader

    with Reader(default_bag) as reader:
        conns = [c for c in reader.connections if c.topic == topic]
        assert bagreader._DECODED_TOGETHER[topic] == (conns[0].msgtype, conns[0].digest)
        datas = [d for _, d in bagreader._messages_by_connection(reader, conns)]
        store = bagreader._typestore(conns)
        decoded = [store.deserialize_ros1(d, conns[0].msgtype) for d in datas]
    fast, reference = together(datas), one_by_one(decoded)
    assert fast is not None and len(datas) > 10
    for f in dataclasses.fields(reference):
        a, b = getattr(fast, f.name), getattr(reference, f.name)
        if isinstance(b, np.ndarray):
            assert a.dtype == b.dtype
            np.testing.assert_array_equal(a, b, err_msg=f.name)
        else:
            assert a == b, f.name
    assert together(datas[:3] + [datas[3][:-8]]) is None  # one message of another size


def test_the_audio_chunk_definition_read_from_its_bytes_is_drum_msgs() -> None:
    from drum_msgs.msg import AudioChunk

    assert bagreader._DECODED_TOGETHER[bagreader.TOPIC_AUDIO] == ("drum_msgs/msg/AudioChunk", AudioChunk._md5sum)


def test_the_drum_hits_definition_read_from_its_bytes_is_drum_msgs() -> None:
    from drum_msgs.msg import DrumHits

    assert bagreader._DECODED_TOGETHER[bagreader.TOPIC_HITS] == ("drum_msgs/msg/DrumHits", DrumHits._md5sum)


def test_joint_states_without_velocities_decoded_together_have_nan_velocities() -> None:
    from io import BytesIO

    def serialised(msg) -> bytes:
        buffer = BytesIO()
        msg.serialize(buffer)
        return buffer.getvalue()

    datas = [serialised(_joint_state(s, ["a", "b"], [s, -s], [])) for s in (2, 1)]
    js = bagreader._uniform_joint_states(datas)
    assert js is not None and js.names == ("a", "b") and js.stamp_ns.tolist() == [10**9, 2 * 10**9]
    np.testing.assert_array_equal(js.position, [[1.0, -1.0], [2.0, -2.0]])
    assert np.isnan(js.velocity).all() and np.isnan(js.effort).all()
    assert bagreader._uniform_joint_states(datas + [serialised(_joint_state(3, ["a", "c"], [0, 0], []))]) is None


def test_a_process_that_reads_bag_after_bag_reuses_its_pages(default_bag: Path) -> None:
    """After the first read, reading the bag again faults (almost) no page in: glibc keeps what each read freed (517
    faults a read of this bag without _keep_freed_memory)."""
    import resource

    bagreader.read_bag(default_bag)
    before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    for _ in range(5):
        bagreader.read_bag(default_bag)
    assert (resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before) / 5 < 50


@pytest.mark.parametrize(
    "topic, domain",
    [
        (bagreader.TOPIC_SCORE, lambda m: bagreader._score(Path("x.bag"), [m])),
        (bagreader.TOPIC_TRIAL_DONE, bagreader._trial_done),
        (bagreader.TOPIC_CAMERA_INFO, bagreader._camera_info),
    ],
)
def test_a_message_read_from_its_bytes_is_what_rosbags_gives(default_bag: Path, topic, domain) -> None:
    from rosbags.rosbag1 import Reader

    with Reader(default_bag) as reader:
        conns = [c for c in reader.connections if c.topic == topic]
        decode = bagreader._FROM_BYTES[conns[0].msgtype, conns[0].digest]
        datas = [d for _, d in bagreader._messages_by_connection(reader, conns)]
        store = bagreader._typestore(conns)
    assert datas
    for data in datas:
        ours = decode(data)
        assert ours is not None
        assert_same_streams(domain(ours), domain(store.deserialize_ros1(data, conns[0].msgtype)))
        assert decode(data[:-1]) is None and decode(data + b"x") is None  # rosbags reads those, and says what is wrong


def test_the_definitions_read_from_their_bytes_are_the_packages() -> None:
    from sensor_msgs.msg import CameraInfo
    from trajectory_msgs.msg import JointTrajectory

    from drum_msgs.msg import Score, TrialDone

    read = {msgtype: md5 for msgtype, md5 in bagreader._FROM_BYTES}
    assert read == {
        "drum_msgs/msg/Score": Score._md5sum,
        "drum_msgs/msg/TrialDone": TrialDone._md5sum,
        "sensor_msgs/msg/CameraInfo": CameraInfo._md5sum,
        "trajectory_msgs/msg/JointTrajectory": JointTrajectory._md5sum,
    }


def test_a_plain_bag_is_read_and_checked_without_rosbags(default_bag: Path) -> None:
    """Every message of a trial is read from its bytes: rosbags (its import and its type store, most of a dataset
    worker's first check) is not loaded."""
    import subprocess
    import sys

    code = (
        "import sys\nfrom drum_learning import check_bag\nfrom drum_learning.io.bagreader import read_bag\n"
        f"check_bag.check(read_bag({str(default_bag)!r}), 8)\n"
        "print(sorted(m for m in sys.modules if m.startswith('rosbags')))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"
