"""Every stream of one recorded drumming trial, read from a ROS 1 bag (no ROS master): a plain bag from its own index
(`_PlainBag`), any other with rosbags' reader; messages rosbags decodes where no decoder here reads their bytes.

This module only reads and checks; it knows nothing about frames or features (that is `data.trials`), so the bag
checker can reuse it. Times are integer nanoseconds of sim time taken from message header stamps (or the
fields the contract defines (docs/contract.md): DrumHits windows, AudioChunk first_sample), never the bag's receive
times.

- `read_bag(path)` reads every stream it knows into numpy arrays (`TrialStreams`); a bag that cannot be read
  at all (not a bag, truncated, unindexed, a message that does not deserialise, a required topic missing)
  raises `BagError` naming the file and the problem.
- `check_streams(streams)` lists what breaks the completeness bar of docs/contract.md (gaps, overlaps, disorder,
  a missing trial_done, streams that do not cover the trial) as `StreamProblem`s, so a checker can report
  them all.
- `read_trial_bag(path)` does both and raises `BagError` listing every problem: what the dataset uses.

A process's first read has glibc keep the memory it frees (`_keep_freed_memory`): a process reads bag after bag.
"""

from __future__ import annotations

import ctypes
import functools
import heapq
import math
import struct
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

NS = 1_000_000_000

ARM_JOINTS: tuple[str, ...] = tuple(
    f"{side}_{joint}" for side in ("left", "right") for joint in ("s0", "s1", "e0", "e1", "w0", "w1", "w2")
)

TOPIC_JOINT_STATES = "/joint_states"
TOPIC_IMAGE = "/head_camera/image_raw"
TOPIC_CAMERA_INFO = "/head_camera/camera_info"
TOPIC_TRAJECTORY = "/drum_sim/joint_trajectory"
TOPIC_SCORE = "/drum/score"
TOPIC_HITS = "/drum/hits"
TOPIC_AUDIO = "/drum/audio"
TOPIC_TRIAL_DONE = "/drum_sim/trial_done"

# Without these a bag holds no trial the learning can use.
REQUIRED_TOPICS: tuple[str, ...] = (TOPIC_JOINT_STATES, TOPIC_IMAGE, TOPIC_SCORE, TOPIC_HITS, TOPIC_AUDIO)

# A stream "has a gap" when two consecutive stamps are further apart than this many median periods.
GAP_FACTOR = 1.5


class BagError(Exception):
    """A bag that cannot be used, with the file and every problem found in it."""

    def __init__(self, path: Path | str, problem: str, problems: Sequence[str] = ()):
        self.path = Path(path)
        self.problem = problem
        self.problems = list(problems) or [problem]
        super().__init__(f"{self.path}: {problem}")


@dataclass(frozen=True)
class StreamProblem:
    stream: str  # topic (or "trial") the problem is in
    message: str

    def __str__(self) -> str:
        return f"{self.stream}: {self.message}"


@dataclass
class JointStates:
    names: tuple[str, ...]
    stamp_ns: np.ndarray  # (N,) int64
    position: np.ndarray  # (N, J) float64, columns in `names` order
    velocity: np.ndarray  # (N, J) float64 (NaN where a message had none)
    effort: np.ndarray  # (N, J) float64 (NaN where a message had none)

    def columns(self, joints: Sequence[str]) -> list[int]:
        return [self.names.index(j) for j in joints]


@dataclass
class ImageStream:
    stamp_ns: np.ndarray  # (N,) int64
    frames: np.ndarray  # (N, H, W, 3) uint8 RGB
    encoding: str  # encoding as recorded (frames are always converted to RGB)


@dataclass
class HitWindows:
    start_ns: np.ndarray  # (W,) int64 window_start
    end_ns: np.ndarray  # (W,) int64 window_end
    # one row per DrumHit, in the order recorded
    hit_stamp_ns: np.ndarray  # (M,) int64
    hit_drum: np.ndarray  # (M,) str
    hit_stick: np.ndarray  # (M,) str
    hit_speed: np.ndarray  # (M,) float64, m/s
    hit_position: np.ndarray  # (M, 3) float64, drum frame
    hit_window: np.ndarray  # (M,) int64 index of the window message that carried the hit


@dataclass
class AudioStream:
    sample_rate: int
    stamp_ns: np.ndarray  # (C,) int64 header stamps
    first_sample: np.ndarray  # (C,) int64
    length: np.ndarray  # (C,) int64 samples per chunk
    samples: np.ndarray  # (sum(length),) float32, the chunks concatenated in stamp order
    sample_rates: np.ndarray  # (C,) int64, as recorded (checked to be constant)

    def chunk(self, i: int) -> np.ndarray:
        """The samples of chunk i (in first_sample order), as recorded."""
        offset = int(self.length[:i].sum())
        return self.samples[offset : offset + int(self.length[i])]

    @property
    def start_sample(self) -> int:
        return int(self.first_sample[0])

    @property
    def end_sample(self) -> int:
        """One past the last sample (the stream is contiguous when check_streams finds no problem)."""
        return int(self.first_sample[-1] + self.length[-1])


@dataclass
class Score:
    stamp_ns: int  # the trial's start: beats are at this time + tab time
    title: str
    beat_stamp_ns: np.ndarray  # (B,) int64 absolute sim time
    beat_drum: np.ndarray  # (B,) str
    beat_stick: np.ndarray  # (B,) str
    beat_velocity: np.ndarray  # (B,) float32
    copies: int = 1  # Score messages in the bag (a latched topic may be recorded more than once)
    distinct: int = 1  # of which different


@dataclass
class TrialDone:
    stamp_ns: int
    trial: int
    start_ns: int
    end_ns: int
    hits: int
    ok: bool
    message: str


@dataclass
class CameraInfo:
    width: int
    height: int
    k: tuple[float, ...]


@dataclass
class TrajectoryCommand:
    stamp_ns: int
    joint_names: tuple[str, ...]
    time_from_start_ns: np.ndarray  # (P,) int64
    positions: np.ndarray  # (P, J) float64
    velocities: np.ndarray  # (P, J) float64 (NaN where absent)
    accelerations: np.ndarray  # (P, J) float64 (NaN where absent)


@dataclass
class TrialStreams:
    path: Path
    topics: dict[str, tuple[str, int]]  # topic -> (message type, count)
    joint_states: JointStates
    images: ImageStream
    hits: HitWindows
    audio: AudioStream
    score: Score
    trial_done: TrialDone | None = None
    camera_info: CameraInfo | None = None
    trajectories: list[TrajectoryCommand] = field(default_factory=list)

    @property
    def title(self) -> str:
        return self.score.title

    def trial_interval_ns(self) -> tuple[int, int]:
        """[start, end] of the trial: the Score's stamp to TrialDone.end (or the last frame without one)."""
        end = self.trial_done.end_ns if self.trial_done is not None else int(self.images.stamp_ns[-1])
        return self.score.stamp_ns, end


# ---------------------------------------------------------------- reading


def stamp_to_ns(t: Any) -> int:
    return int(t.sec) * NS + int(t.nanosec)


_FREED_MEMORY_KEPT = False


def _keep_freed_memory() -> None:
    """From now on in this process, buffers under 32 MB come from the heap and up to 64 MB of freed heap is kept
    (glibc's mallopt; nothing elsewhere). A trial's chunks and streams, a few MB, had pages of their own that went back
    at every free: about 1200 page faults a bag, and a read and check of 15 ms instead of 11 (40 dataset bags, 3
    rounds)."""
    global _FREED_MEMORY_KEPT
    if _FREED_MEMORY_KEPT:
        return
    _FREED_MEMORY_KEPT = True
    try:
        mallopt = ctypes.CDLL("libc.so.6").mallopt
    except (OSError, AttributeError):
        return
    m_trim_threshold, m_mmap_threshold = -1, -3  # malloc.h
    mallopt(m_mmap_threshold, 32 << 20)  # glibc's largest
    mallopt(m_trim_threshold, 64 << 20)


def read_bag(path: Path | str, required: Iterable[str] = REQUIRED_TOPICS) -> TrialStreams:
    """All known streams of a bag; BagError when it cannot be read or lacks a required topic."""
    _keep_freed_memory()
    path = Path(path)
    if not path.is_file():
        raise BagError(path, "no such file")
    try:
        raw = _read_messages(path)
    except BagError:
        raise
    except Exception as err:  # rosbags raises its own errors, but also struct/zlib/assertion errors on damage
        raise BagError(path, f"unreadable bag ({type(err).__name__}: {err}); truncated or corrupt?") from err
    missing = [t for t in required if not raw["messages"].get(t)]
    if missing:
        raise BagError(path, "no messages on " + ", ".join(missing))
    try:
        return _assemble(path, raw)
    except BagError:
        raise
    except (AttributeError, ValueError, IndexError, TypeError) as err:
        raise BagError(path, f"malformed message ({type(err).__name__}: {err})") from err


_KNOWN_TOPICS = (
    TOPIC_JOINT_STATES,
    TOPIC_IMAGE,
    TOPIC_CAMERA_INFO,
    TOPIC_TRAJECTORY,
    TOPIC_SCORE,
    TOPIC_HITS,
    TOPIC_AUDIO,
    TOPIC_TRIAL_DONE,
)


_TYPESTORES: dict[frozenset, Any] = {}


def _typestore(connections: Sequence[Any]) -> Any:
    """The rosbags typestore for these connections' message definitions, built once per process for each set
    of (type, md5sum): parsing the definitions and generating the deserialisers costs about 0.3 s, far more
    than reading a trial's messages, and every bag of a dataset carries the same definitions."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    key = frozenset((c.msgtype, c.digest) for c in connections)
    if key not in _TYPESTORES:
        types: dict[str, Any] = {}
        for conn in connections:
            types.update(get_types_from_msg(conn.msgdef.data, conn.msgtype))
        store = get_typestore(Stores.EMPTY)
        store.register(types)
        for conn in connections:
            if conn.digest and store.generate_msgdef(conn.msgtype)[1] != conn.digest:
                raise ValueError(f"message type {conn.msgtype}: md5sum {conn.digest} does not match its definition")
        _TYPESTORES[key] = store
    return _TYPESTORES[key]


def _read_messages(path: Path) -> dict[str, Any]:
    """Each known topic's messages: from the bag's own index where it is a plain one (_PlainBag), through rosbags'
    reader otherwise; decoded the same way."""
    plain = _PlainBag.read(path)
    if plain is not None:
        return _decode_messages(path, plain.connections, plain.runs)
    from rosbags.rosbag1 import Reader  # imported here: the rest of drum_learning runs without it

    with Reader(path) as reader:
        return _decode_messages(path, reader.connections, lambda conns: _runs(_messages_by_connection(reader, conns)))


def _runs(pairs: Iterable[tuple[Any, bytes]]) -> Iterator[tuple[Any, list[bytes]]]:
    """(connection, its messages) of each run of consecutive messages from one connection."""
    conn, datas = None, []
    for c, data in pairs:
        if c is not conn and datas:
            yield conn, datas
            datas = []
        conn = c
        datas.append(data)
    if datas:
        yield conn, datas


def _decode_messages(path: Path, connections: Sequence[Any], runs: Any) -> dict[str, Any]:
    """runs(connections of one topic): (connection, serialised messages) of each run of that topic's messages, in
    rosbags' order (by time)."""
    messages: dict[str, list[Any]] = {t: [] for t in _KNOWN_TOPICS}
    counts: dict[str, tuple[str, int]] = {}
    for conn in connections:
        counts[conn.topic] = (conn.msgtype, counts.get(conn.topic, ("", 0))[1] + int(conn.msgcount))
    wanted = [c for c in connections if c.topic in messages]
    if not wanted:
        return {"topics": counts, "messages": messages}
    # rosbags' type store only for a message no decoder here reads: building it, 50 ms of CPU, was most of a dataset
    # worker's first check.
    store = functools.cache(partial(_typestore, wanted))

    def decoded(conn: Any, data: bytes) -> Any:
        decode = _FROM_BYTES.get((conn.msgtype, conn.digest))
        msg = decode(data) if decode is not None else None
        return msg if msg is not None else store().deserialize_ros1(data, conn.msgtype)

    by_topic: dict[str, list[Any]] = {}
    for conn in wanted:
        by_topic.setdefault(conn.topic, []).append(conn)
    for topic, conns in by_topic.items():
        topic_runs = list(runs(conns))
        if topic == TOPIC_CAMERA_INFO:  # the trial uses the latest; the others are counted, not decoded
            if topic_runs:
                conn, datas = topic_runs[-1]
                messages[topic].append(decoded(conn, datas[-1]))
            continue
        for conn, datas in topic_runs:
            if _DECODED_TOGETHER.get(topic) == (conn.msgtype, conn.digest):
                messages[topic] += datas  # decoded with the others of its topic
            else:
                messages[topic] += [decoded(conn, data) for data in datas]
    together = {
        TOPIC_JOINT_STATES: _uniform_joint_states,
        TOPIC_IMAGE: partial(_uniform_images, path),
        TOPIC_AUDIO: _uniform_audio,
        TOPIC_HITS: _hit_windows_from_bytes,
    }
    for topic, decode in together.items():
        msgs = messages[topic]
        stream = decode(msgs) if msgs and all(isinstance(m, bytes) for m in msgs) else None
        if stream is not None:
            messages[topic] = stream
        elif topic != TOPIC_JOINT_STATES:  # one by one (joint states: _joint_states decodes their bytes)
            kind = _DECODED_TOGETHER[topic][0]
            messages[topic] = [store().deserialize_ros1(m, kind) if isinstance(m, bytes) else m for m in msgs]
    return {"topics": counts, "messages": messages}


_OP_MSG_DATA, _OP_CONNECTION = 2, 7  # record types of the ROS 1 bag format 2.0
# How rosbag::Bag (and drum_recording's BagWriter) lays out a message record's header: 38 bytes of conn=<uint32>,
# op=<2>, time=<8 bytes>, each after its length; op's field starts at its 18th byte.
_ROSBAG_MSG_HEADER = struct.pack("<2I", 38, 9) + b"conn="
_ROSBAG_MSG_HEADER_AT_OP = struct.pack("<I", 4) + b"op=\x02" + struct.pack("<I", 13) + b"time="


_BAG_MAGIC = b"#ROSBAG V2.0\n"
_OP_INDEX_DATA, _OP_BAG_HEADER, _OP_CHUNK, _OP_CHUNK_INFO = 4, 3, 5, 6
_INDEX_ENTRY = np.dtype([("sec", "<u4"), ("nsec", "<u4"), ("offset", "<u4")])
_U64 = struct.Struct("<Q")
# The bytes of _ROSBAG_MSG_HEADER's and _ROSBAG_MSG_HEADER_AT_OP's look, as one pattern over a record's first 34.
_HEADER_PATTERN = np.frombuffer(_ROSBAG_MSG_HEADER + bytes(4) + _ROSBAG_MSG_HEADER_AT_OP, np.uint8)
_HEADER_COMPARED = np.r_[: len(_ROSBAG_MSG_HEADER), len(_ROSBAG_MSG_HEADER) + 4 : _HEADER_PATTERN.size]  # not the id


@dataclass(frozen=True)
class _MessageDefinition:
    data: str


@dataclass(frozen=True)
class _Connection:
    """A bag's connection, with the fields of rosbags' that this module reads."""

    id: int
    topic: str
    msgtype: str  # as rosbags names it: pkg/msg/Type
    digest: str
    msgdef: _MessageDefinition
    msgcount: int


def _fields(buf: bytes, at: int, end: int) -> dict[bytes, bytes]:
    """A record header's fields (name=value, each after its length) from `at` to `end`."""
    fields = {}
    while at < end:
        (size,) = _U32.unpack_from(buf, at)
        name, sep, value = buf[at + 4 : at + 4 + size].partition(b"=")
        if not sep or at + 4 + size > end:
            raise ValueError(f"a malformed header field at byte {at}")
        fields[name] = value
        at += 4 + size
    return fields


def _record(buf: bytes, at: int, op: int) -> tuple[dict[bytes, bytes], int, int]:
    """The record of type `op` at `at`: its header fields, where its data starts and where it ends."""
    (header_size,) = _U32.unpack_from(buf, at)
    fields = _fields(buf, at + 4, at + 4 + header_size)
    if fields.get(b"op") != bytes([op]):
        raise ValueError(f"no record of type {op} at byte {at}")
    (data_size,) = _U32.unpack_from(buf, at + 4 + header_size)
    data = at + 8 + header_size
    if data + data_size > len(buf):
        raise ValueError(f"the record at byte {at} is cut short")
    return fields, data, data + data_size


class _PlainBag:
    """A bag as drum_recording's BagWriter and rosbag write them (format 2.0, indexed, chunks uncompressed), read whole
    into memory, its index as arrays. rosbags' reader made an object of each index entry and sorted them one
    comparison at a time in Python, and took each message out of its chunk one at a time: two thirds of a dataset
    trial's read and check. The same messages in the same order (test_bagreader compares them with rosbags')."""

    def __init__(self, buf: bytes) -> None:
        self.buf = buf
        header, _, after_header = _record(buf, len(_BAG_MAGIC), _OP_BAG_HEADER)
        (index_pos,) = _U64.unpack(header[b"index_pos"])
        (conn_count,) = _U32.unpack(header[b"conn_count"])
        (chunk_count,) = _U32.unpack(header[b"chunk_count"])
        if index_pos == 0 or chunk_count == 0 or header.get(b"encryptor"):
            raise ValueError("not an indexed bag with chunks")
        at = index_pos
        described = []
        for _ in range(conn_count):
            fields, data, at = _record(buf, at, _OP_CONNECTION)
            (conn_id,) = _U32.unpack(fields[b"conn"])
            connection = _fields(buf, data, at)
            topic = fields[b"topic"].decode()  # as rosbags normalises it: no empty name between slashes
            described.append(
                (conn_id, "/" * topic.startswith("/") + "/".join(p for p in topic.split("/") if p), connection)
            )
        chunks = []
        for _ in range(chunk_count):
            fields, data, at = _record(buf, at, _OP_CHUNK_INFO)
            if _U32.unpack(fields[b"ver"])[0] != 1:
                raise ValueError("a chunk info of another version")
            chunks.append((_U64.unpack(fields[b"chunk_pos"])[0], _U32.unpack(fields[b"count"])[0]))
        found: dict[int, list[tuple[np.ndarray, int, int, np.ndarray]]] = {c: [] for c, _, _ in described}
        for chunk_pos, connections_in_chunk in chunks:
            fields, start, end = _record(buf, chunk_pos, _OP_CHUNK)
            if fields[b"compression"] != b"none":
                raise ValueError("a compressed chunk")
            at = end
            for _ in range(connections_in_chunk):
                fields, data, at = _record(buf, at, _OP_INDEX_DATA)
                (conn_id,) = _U32.unpack(fields[b"conn"])
                (count,) = _U32.unpack(fields[b"count"])
                if _U32.unpack(fields[b"ver"])[0] != 1 or at - data != count * _INDEX_ENTRY.itemsize:
                    raise ValueError("an index record of another version or size")
                entries = np.frombuffer(buf, _INDEX_ENTRY, count, data)
                found[conn_id].append((entries["sec"].astype(np.int64) * NS + entries["nsec"], start, end, entries))
        self._index: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
        self.connections = []
        for conn_id, topic, connection in described:
            parts = found[conn_id]
            times = np.concatenate([p[0] for p in parts]) if parts else np.zeros(0, np.int64)
            starts = np.concatenate([p[1] + p[3]["offset"].astype(np.int64) for p in parts]) if parts else times
            ends = np.concatenate([np.full(len(p[0]), p[2], np.int64) for p in parts]) if parts else times
            order = np.argsort(times, kind="stable")  # as rosbags sorts them: by time, in the order found
            self._index[conn_id] = (times[order], starts[order], ends[order])
            msgtype = connection[b"type"].decode()
            package, _, name = msgtype.rpartition("/")
            self.connections.append(
                _Connection(
                    conn_id,
                    topic,
                    msgtype if package.endswith(("/msg", "/action")) else f"{package}/msg/{name}",
                    connection[b"md5sum"].decode(),
                    _MessageDefinition(connection.get(b"message_definition", b"").decode()),
                    len(times),
                )
            )

    @classmethod
    def read(cls, path: Path) -> _PlainBag | None:
        """The bag, or None when it is not a plain one (rosbags reads those, and names what is wrong with them)."""
        buf = path.read_bytes()
        if not buf.startswith(_BAG_MAGIC):
            return None
        try:
            return cls(buf)
        except (struct.error, ValueError, KeyError, IndexError, UnicodeDecodeError):
            return None

    def runs(self, connections: Sequence[_Connection]) -> Iterator[tuple[_Connection, list[bytes]]]:
        """(connection, messages) of each run of one topic's messages from one connection, by time; a tie in the
        connections' order (as rosbags merges them)."""
        if len(connections) == 1:
            yield connections[0], self._messages(*self._index[connections[0].id][1:])
            return
        indexes = [self._index[c.id] for c in connections]
        times = np.concatenate([i[0] for i in indexes])
        rank = np.concatenate([np.full(len(i[0]), k) for k, i in enumerate(indexes)])
        order = np.lexsort((rank, times))
        starts = np.concatenate([i[1] for i in indexes])[order]
        ends = np.concatenate([i[2] for i in indexes])[order]
        rank = rank[order]
        cuts = np.flatnonzero(np.diff(rank)) + 1
        for begin, stop in zip([0, *cuts.tolist()], [*cuts.tolist(), len(rank)]):
            yield connections[int(rank[begin])], self._messages(starts[begin:stop], ends[begin:stop])

    def _messages(self, starts: np.ndarray, ends: np.ndarray) -> list[bytes]:
        """The data of the message records at `starts`, each in a chunk that ends at `ends`: those under rosbag's own
        header found all at once, any other as _message_at finds it."""
        buf = self.buf
        if starts.size == 0:
            return []
        data = np.frombuffer(buf, np.uint8)
        inside = starts + 46 <= ends
        at = np.where(inside, starts, 0)
        header = data[at[:, None] + np.arange(_HEADER_PATTERN.size)]
        size = data[at[:, None] + np.arange(42, 46)].copy().view("<u4")[:, 0].astype(np.int64)
        plain = inside & (header[:, _HEADER_COMPARED] == _HEADER_PATTERN[_HEADER_COMPARED]).all(axis=1)
        plain &= starts + 46 + size <= ends
        if plain.all():
            return [buf[s : s + n] for s, n in zip((starts + 46).tolist(), size.tolist())]
        return [
            buf[s + 46 : s + 46 + n] if ok else _message_at(buf, s, e)
            for s, e, n, ok in zip(starts.tolist(), ends.tolist(), size.tolist(), plain.tolist())
        ]


def _messages_by_connection(reader: Any, connections: Sequence[Any]) -> Iterator[tuple[Any, bytes]]:
    """(connection, serialised message) of every message of these connections: a topic's in the order rosbags'
    reader.messages yields them (by time), topic after topic. rosbags' own iteration parses every record's header
    into a dict, which cost more than all the decoding; here each chunk is read once and a message is found at the
    offset its index entry gives, under a header of a few fields."""
    by_topic: dict[str, list[Any]] = {}
    for conn in connections:
        by_topic.setdefault(conn.topic, []).append(conn)
    chunks: dict[int, bytes] = {}
    for conns in by_topic.values():
        if len(conns) == 1:
            entries: Iterable[tuple[Any, Any]] = ((e, conns[0]) for e in reader.indexes[conns[0].id])
        else:  # a topic from several publishers: by time, a tie in the connections' order (as rosbags merges)
            entries = heapq.merge(*[[(e, c) for e in reader.indexes[c.id]] for c in conns], key=lambda ec: ec[0].time)
        for entry, conn in entries:
            chunk = chunks.get(entry.chunk_pos)
            if chunk is None:
                info = reader.chunks[entry.chunk_pos]
                reader.bio.seek(info.datapos)
                raw = reader.bio.read(info.datasize)
                if len(raw) != info.datasize:
                    raise ValueError(f"the chunk at byte {info.datapos} is cut short")
                chunk = chunks[entry.chunk_pos] = info.decompressor(raw)
            yield conn, _message_at(chunk, entry.offset)


def _message_at(chunk: bytes, at: int, stop: int | None = None) -> bytes:
    """The data of the message record at `at` in a chunk, past any connection records before it; stop: where the chunk
    ends in `chunk` (a whole bag's bytes), its end by default."""
    stop = len(chunk) if stop is None else stop
    if chunk.startswith(_ROSBAG_MSG_HEADER, at) and chunk.startswith(_ROSBAG_MSG_HEADER_AT_OP, at + 17):
        (data_size,) = _U32.unpack_from(chunk, at + 42)
        if at + 46 + data_size <= stop:
            return chunk[at + 46 : at + 46 + data_size]
    while True:
        (header_size,) = _U32.unpack_from(chunk, at)
        op, end = None, at + 4 + header_size
        field = at + 4
        while field < end:
            (size,) = _U32.unpack_from(chunk, field)
            if chunk.startswith(b"op=", field + 4):
                op = chunk[field + 7]
            field += 4 + size
        (data_size,) = _U32.unpack_from(chunk, end)
        if op != _OP_CONNECTION:
            break
        at = end + 4 + data_size
    if op != _OP_MSG_DATA or end + 4 + data_size > stop:
        raise ValueError(f"no whole message record at byte {at} of a chunk")
    return chunk[end + 4 : end + 4 + data_size]


# The messages decoded here from their ROS 1 serialisation (little-endian; a string or an array is its uint32 length,
# then its items) where their definitions are the standard ones: the streams of a trial with the most messages
# (about 200 joint states, 50 images and 100 audio chunks per sim second), and the trajectory (about 150 points per
# sim second). rosbags' generic deserialiser took longer over them than over every other message of the trial.
_JOINT_STATE_MD5 = "3066dcd76a6cfaef579bd0f34173e9fd"  # sensor_msgs/JointState
_JOINT_TRAJECTORY_MD5 = "65b4f94a94d1ed67169da35a02f33d3f"  # trajectory_msgs/JointTrajectory
_IMAGE_MD5 = "060021388200f6f0f447d0fcd9c64743"  # sensor_msgs/Image
_AUDIO_CHUNK_MD5 = "e2a45af8343c824d936ca9fdb4669f87"  # drum_msgs/AudioChunk (test_bagreader checks it is drum_msgs')
_DRUM_HITS_MD5 = "ed64a6489287960da84eb5628ecfddb0"  # drum_msgs/DrumHits (test_bagreader checks it is drum_msgs')
# The streams whose messages, in these definitions, are read from their bytes all together (as the rows of one array
# when they share one layout, as a publisher's do), not one by one.
_DECODED_TOGETHER = {
    TOPIC_JOINT_STATES: ("sensor_msgs/msg/JointState", _JOINT_STATE_MD5),
    TOPIC_IMAGE: ("sensor_msgs/msg/Image", _IMAGE_MD5),
    TOPIC_AUDIO: ("drum_msgs/msg/AudioChunk", _AUDIO_CHUNK_MD5),
    TOPIC_HITS: ("drum_msgs/msg/DrumHits", _DRUM_HITS_MD5),
}
_U32 = struct.Struct("<I")
_STAMP_AND_FRAME_ID = struct.Struct("<3I")  # header.stamp (sec, nsec), the length of header.frame_id


@dataclass(frozen=True)
class _JointStateRow:
    """One sensor_msgs/JointState, as _joint_states needs it."""

    stamp_ns: int
    name: tuple[str, ...]
    position: np.ndarray
    velocity: np.ndarray
    effort: np.ndarray


class _JointStateDecoder:
    """sensor_msgs/JointState from its bytes. A publisher repeats one list of names: it is decoded once and then
    matched as bytes."""

    def __init__(self) -> None:
        self._names_bytes = b""
        self._names: tuple[str, ...] = ()

    def __call__(self, data: bytes) -> _JointStateRow:
        try:
            sec, nsec, frame_id = _STAMP_AND_FRAME_ID.unpack_from(data, 4)
            at = 16 + frame_id
            if self._names_bytes and data.startswith(self._names_bytes, at):
                at += len(self._names_bytes)
            else:
                first = at
                names, at = _strings(data, at)
                self._names_bytes, self._names = bytes(data[first:at]), tuple(names)
            arrays = []
            for _ in range(3):  # position, velocity, effort
                (count,) = _U32.unpack_from(data, at)
                arrays.append(np.frombuffer(data, np.float64, count, at + 4))
                at += 4 + 8 * count
        except (struct.error, ValueError, UnicodeDecodeError) as err:
            raise ValueError(f"sensor_msgs/JointState of {len(data)} bytes does not decode: {err}") from err
        if at != len(data):
            raise ValueError(f"sensor_msgs/JointState of {len(data)} bytes ends after {at}")
        return _JointStateRow(sec * NS + nsec, self._names, *arrays)


def _string(data: bytes, at: int) -> tuple[str, int]:
    """A string at `at`, and the offset after it."""
    (size,) = _U32.unpack_from(data, at)
    if at + 4 + size > len(data):
        raise ValueError("a string runs past the end")
    return bytes(data[at + 4 : at + 4 + size]).decode(), at + 4 + size


def _strings(data: bytes, at: int) -> tuple[list[str], int]:
    """A string[] at `at`: its items and the offset after it."""
    (count,) = _U32.unpack_from(data, at)
    at += 4
    items = []
    for _ in range(count):
        item, at = _string(data, at)
        items.append(item)
    return items, at


def _uniform_trajectory(data: bytes) -> TrajectoryCommand | None:
    """trajectory_msgs/JointTrajectory from its bytes when every point has as many values of each kind as the first
    (what the planner sends): the points are then one numpy record array. None otherwise (rosbags reads it)."""
    try:
        sec, nsec, frame_id = _STAMP_AND_FRAME_ID.unpack_from(data, 4)
        names, at = _strings(data, 16 + frame_id)
        (points,) = _U32.unpack_from(data, at)
        at += 4
        fields: list[tuple[str, str] | tuple[str, str, int]] = []
        probe = at
        for kind in ("positions", "velocities", "accelerations", "effort"):
            (size,) = _U32.unpack_from(data, probe)
            fields += [(kind + "_count", "<u4"), (kind, "<f8", size)]
            probe += 4 + 8 * size
        point = np.dtype(fields + [("sec", "<i4"), ("nsec", "<i4")])
        if points == 0 or at + points * point.itemsize != len(data):
            return None
        table = np.frombuffer(data, point, points, at)
    except (struct.error, ValueError, UnicodeDecodeError):
        return None
    if any((table[k + "_count"] != point[k].shape[0]).any() for k in ("positions", "velocities", "accelerations")):
        return None

    def matrix(kind: str) -> np.ndarray:
        width = point[kind].shape[0]
        return table[kind].copy() if width == len(names) else np.full((points, len(names)), np.nan)

    return TrajectoryCommand(
        stamp_ns=sec * NS + nsec,
        joint_names=tuple(names),
        time_from_start_ns=table["sec"].astype(np.int64) * NS + table["nsec"],
        positions=matrix("positions"),
        velocities=matrix("velocities"),
        accelerations=matrix("accelerations"),
    )


@dataclass(frozen=True)
class _Stamp:
    """A time as rosbags gives it."""

    sec: int
    nanosec: int


@dataclass(frozen=True)
class _Header:
    stamp: _Stamp


@dataclass(frozen=True)
class _Beat:
    stamp: _Stamp
    drum: str
    stick: str
    velocity: float


@dataclass(frozen=True)
class _ScoreMessage:
    header: _Header
    title: str
    beats: list[_Beat]


@dataclass(frozen=True)
class _TrialDoneMessage:
    header: _Header
    trial: int
    start: _Stamp
    end: _Stamp
    hits: int
    ok: bool
    message: str


@dataclass(frozen=True)
class _CameraInfoMessage:
    header: _Header
    height: int
    width: int
    K: tuple[float, ...]


_TIME = struct.Struct("<2I")
_F32 = struct.Struct("<f")
_TRIAL_DONE_FIELDS = struct.Struct("<I2I2II?")  # trial, start, end, hits, ok


def _header_of(data: bytes) -> tuple[_Header, int]:
    """A std_msgs/Header at the start of a message, and the offset after it."""
    sec, nsec, frame_id = _STAMP_AND_FRAME_ID.unpack_from(data, 4)
    if 16 + frame_id > len(data):
        raise ValueError("a frame_id runs past the end")
    return _Header(_Stamp(sec, nsec)), 16 + frame_id


def _whole(decode: Any) -> Any:
    """The decoder, giving None (rosbags then reads the message, and names what is wrong) for bytes it cannot read to
    their end."""

    def read(data: bytes) -> Any:
        try:
            msg, end = decode(data)
        except (struct.error, ValueError, UnicodeDecodeError):
            return None
        return msg if end == len(data) else None

    return read


@_whole
def _score_message(data: bytes) -> tuple[_ScoreMessage, int]:
    header, at = _header_of(data)
    title, at = _string(data, at)
    (count,) = _U32.unpack_from(data, at)
    at += 4
    beats = []
    for _ in range(count):
        sec, nsec = _TIME.unpack_from(data, at)
        drum, at = _string(data, at + 8)
        stick, at = _string(data, at)
        (velocity,) = _F32.unpack_from(data, at)
        at += 4
        beats.append(_Beat(_Stamp(sec, nsec), drum, stick, velocity))
    return _ScoreMessage(header, title, beats), at


@_whole
def _trial_done_message(data: bytes) -> tuple[_TrialDoneMessage, int]:
    header, at = _header_of(data)
    trial, start_s, start_ns, end_s, end_ns, hits, ok = _TRIAL_DONE_FIELDS.unpack_from(data, at)
    message, at = _string(data, at + _TRIAL_DONE_FIELDS.size)
    return _TrialDoneMessage(header, trial, _Stamp(start_s, start_ns), _Stamp(end_s, end_ns), hits, ok, message), at


@_whole
def _camera_info_message(data: bytes) -> tuple[_CameraInfoMessage, int]:
    header, at = _header_of(data)
    height, width = _TIME.unpack_from(data, at)
    _, at = _string(data, at + 8)  # distortion_model
    (count,) = _U32.unpack_from(data, at)
    at += 4 + 8 * count  # D
    k = struct.unpack_from("<9d", data, at)
    at += 8 * (9 + 9 + 12) + 4 * 2 + 4 * 4 + 1  # K, R, P, binning_x and _y, roi (four uint32 and do_rectify)
    return _CameraInfoMessage(header, height, width, k), at


# Messages read here from their bytes one at a time where their definitions are these (md5sums), each to what
# rosbags would give of it that the streams take (test_bagreader compares them); rosbags' type store reads any other.
_FROM_BYTES = {
    ("trajectory_msgs/msg/JointTrajectory", _JOINT_TRAJECTORY_MD5): _uniform_trajectory,
    ("drum_msgs/msg/Score", "0735d73b7d12602c12538d586cdfc25f"): _score_message,
    ("drum_msgs/msg/TrialDone", "a601f90e90a5505bdd89365f08dd9a5d"): _trial_done_message,
    ("sensor_msgs/msg/CameraInfo", "c9a58c1b0b154e0e6da7578cb991d214"): _camera_info_message,
}


def _joint_state_row(msg: Any) -> _JointStateRow:
    """A JointState that rosbags deserialised (a definition other than sensor_msgs')."""
    return _JointStateRow(
        stamp_to_ns(msg.header.stamp),
        tuple(msg.name),
        *(np.asarray(v, dtype=np.float64) for v in (msg.position, msg.velocity, msg.effort)),
    )


def _assemble(path: Path, raw: dict[str, Any]) -> TrialStreams:
    m = raw["messages"]
    trial_done = [_trial_done(x) for x in m[TOPIC_TRIAL_DONE]]
    if len(trial_done) > 1:
        raise BagError(path, f"{len(trial_done)} messages on {TOPIC_TRIAL_DONE}: a bag holds one trial")
    return TrialStreams(
        path=path,
        topics=raw["topics"],
        joint_states=js if isinstance(js := m[TOPIC_JOINT_STATES], JointStates) else _joint_states(js),
        images=m[TOPIC_IMAGE] if isinstance(m[TOPIC_IMAGE], ImageStream) else _images(path, m[TOPIC_IMAGE]),
        hits=m[TOPIC_HITS] if isinstance(m[TOPIC_HITS], HitWindows) else _hit_windows(m[TOPIC_HITS]),
        audio=m[TOPIC_AUDIO] if isinstance(m[TOPIC_AUDIO], AudioStream) else _audio(m[TOPIC_AUDIO]),
        score=_score(path, m[TOPIC_SCORE]) if m[TOPIC_SCORE] else _no_score(trial_done[0] if trial_done else None),
        trial_done=trial_done[0] if trial_done else None,
        camera_info=_camera_info(m[TOPIC_CAMERA_INFO][0]) if m[TOPIC_CAMERA_INFO] else None,
        trajectories=[x if isinstance(x, TrajectoryCommand) else _trajectory(x) for x in m[TOPIC_TRAJECTORY]],
    )


def _joint_states(msgs: list[Any]) -> JointStates:
    """msgs: sensor_msgs/JointState as their bytes (the standard definition) or as rosbags decoded them."""
    decode = _JointStateDecoder()
    rows = [decode(m) if isinstance(m, bytes) else _joint_state_row(m) for m in msgs]
    names: list[str] = []
    for listed in dict.fromkeys(r.name for r in rows):  # the union of names, first-seen order (publishers may
        names += [n for n in listed if n not in names]  # not always send every joint)
    index = {n: i for i, n in enumerate(names)}
    shape = (len(rows), len(names))
    position, velocity, effort = (np.full(shape, np.nan) for _ in range(3))
    # Rows that list the same names share their columns: each such group is one assignment per array.
    groups: dict[tuple, list[int]] = {}
    for i, r in enumerate(rows):
        groups.setdefault((r.name, len(r.position), len(r.velocity), len(r.effort)), []).append(i)
    for (listed, *sizes), members in groups.items():
        cols = [index[n] for n in listed]
        for target, size, field_name in zip((position, velocity, effort), sizes, ("position", "velocity", "effort")):
            if size == len(cols):
                target[np.ix_(members, cols)] = np.stack([getattr(rows[i], field_name) for i in members])
    stamps = np.array([r.stamp_ns for r in rows], dtype=np.int64)
    order = np.argsort(stamps, kind="stable")
    return JointStates(tuple(names), stamps[order], position[order], velocity[order], effort[order])


def _same_layout(datas: list[bytes], varying: list[tuple[int, int]]) -> np.ndarray | None:
    """The messages as the rows of one uint8 array, when each is as long as the first and the same as it outside the
    byte ranges `varying` (a header's seq and stamp, the values); None otherwise."""
    first = datas[0]
    if any(len(d) != len(first) for d in datas):
        return None
    rows = np.frombuffer(b"".join(datas), np.uint8).reshape(len(datas), len(first))
    same = np.ones(len(first), dtype=bool)
    for start, stop in varying:
        same[start:stop] = False
    return rows if (rows[:, same] == rows[0, same]).all() else None


def _header_stamps(rows: np.ndarray) -> np.ndarray:
    """header.stamp in ns of messages that start with a std_msgs/Header, as rows of their bytes."""
    stamp = rows[:, 4:12].copy().view("<u4")
    return stamp[:, 0].astype(np.int64) * NS + stamp[:, 1]


def _uniform_images(path: Path, datas: list[bytes]) -> ImageStream | None:
    """sensor_msgs/Images of one size and encoding (a camera's), decoded together; None otherwise."""
    first = datas[0]
    try:
        _, _, frame_id = _STAMP_AND_FRAME_ID.unpack_from(first, 4)
        at = 16 + frame_id
        height, width, encoding_size = struct.unpack_from("<3I", first, at)
        encoding = first[at + 12 : at + 12 + encoding_size].decode()
        at += 12 + encoding_size + 1  # is_bigendian: one byte
        step, size = struct.unpack_from("<2I", first, at)
        at += 8
    except (struct.error, UnicodeDecodeError):
        return None
    if at + size != len(first):
        return None
    rows = _same_layout(datas, [(0, 12), (at, at + size)])
    if rows is None:
        return None
    stamp_ns = _header_stamps(rows)
    order = np.argsort(stamp_ns, kind="stable")
    return ImageStream(stamp_ns[order], _rgb(path, rows[order, at:], encoding, height, width, step), encoding)


def _uniform_audio(datas: list[bytes]) -> AudioStream | None:
    """drum_msgs/AudioChunks of one rate and length (the synth's), decoded together; None otherwise."""
    first = datas[0]
    try:
        _, _, frame_id = _STAMP_AND_FRAME_ID.unpack_from(first, 4)
        at = 16 + frame_id
        rate, _, count = struct.unpack_from("<IQI", first, at)
    except struct.error:
        return None
    samples_at = at + 16
    if samples_at + 4 * count != len(first):
        return None
    rows = _same_layout(datas, [(0, 12), (at + 4, at + 12), (samples_at, len(first))])
    if rows is None:
        return None
    first_sample = rows[:, at + 4 : at + 12].copy().view("<u8")[:, 0].astype(np.int64)
    order = np.argsort(first_sample, kind="stable")
    return AudioStream(
        sample_rate=int(rate),
        stamp_ns=_header_stamps(rows)[order],
        first_sample=first_sample[order],
        length=np.full(len(datas), count, dtype=np.int64),
        samples=rows[order, samples_at:].copy().view("<f4").reshape(-1),
        sample_rates=np.full(len(datas), rate, dtype=np.int64),
    )


def _uniform_joint_states(datas: list[bytes]) -> JointStates | None:
    """sensor_msgs/JointStates that share one layout, decoded together as the rows of one array: the usual case, a
    publisher that repeats its frame_id, its joints and its arrays' sizes (and what _joint_states makes of them one by
    one, at a fraction of the time). None when they do not."""
    first, count = datas[0], len(datas)
    try:
        _, _, frame_id = _STAMP_AND_FRAME_ID.unpack_from(first, 4)
        names, at = _strings(first, 16 + frame_id)
        arrays = []  # (offset, length) of position, velocity, effort
        for _ in range(3):
            (size,) = _U32.unpack_from(first, at)
            arrays.append((at + 4, size))
            at += 4 + 8 * size
    except (struct.error, ValueError, UnicodeDecodeError):
        return None
    if at != len(first) or len(set(names)) != len(names):
        return None
    rows = _same_layout(datas, [(0, 12)] + [(offset, offset + 8 * size) for offset, size in arrays])
    if rows is None:
        return None
    stamp_ns = _header_stamps(rows)
    values = [
        rows[:, offset : offset + 8 * size].copy().view("<f8")
        if size == len(names)
        else np.full((count, len(names)), np.nan)
        for offset, size in arrays
    ]
    order = np.argsort(stamp_ns, kind="stable")
    return JointStates(tuple(names), stamp_ns[order], *(v[order] for v in values))


_CHANNELS = {"rgb8": 3, "bgr8": 3, "rgba8": 4, "bgra8": 4, "mono8": 1}


def _rgb(path: Path, data: np.ndarray, encoding: str, h: int, w: int, step: int) -> np.ndarray:
    """(N, h, w, 3) RGB frames from N images' data (N, bytes) in one encoding and size."""
    enc = encoding.lower()
    if enc not in _CHANNELS:
        raise BagError(path, f"{TOPIC_IMAGE}: unsupported encoding {encoding!r} (want rgb8)")
    ch = _CHANNELS[enc]
    if step < w * ch or data.shape[1] != h * step:
        raise BagError(
            path, f"{TOPIC_IMAGE}: image data of {data.shape[1]} bytes does not match {w}x{h} {enc} with step {step}"
        )
    img = data.reshape(-1, h, step)[:, :, : w * ch].reshape(-1, h, w, ch)
    if enc.startswith("bgr"):
        img = img[..., [2, 1, 0]]
    elif enc == "mono8":
        img = np.repeat(img, 3, axis=3)
    return img[..., :3]


def _image_rgb(path: Path, msg: Any) -> np.ndarray:
    data = np.asarray(msg.data, dtype=np.uint8)
    return _rgb(path, data.reshape(1, -1), msg.encoding, int(msg.height), int(msg.width), int(msg.step))[0]


def _images(path: Path, msgs: list[Any]) -> ImageStream:
    frames = [_image_rgb(path, m) for m in msgs]
    shapes = {f.shape for f in frames}
    if len(shapes) > 1:
        raise BagError(path, f"{TOPIC_IMAGE}: frames of different sizes {sorted(shapes)}")
    stamps = np.array([stamp_to_ns(m.header.stamp) for m in msgs], dtype=np.int64)
    order = np.argsort(stamps, kind="stable")
    return ImageStream(stamps[order], np.stack(frames)[order], msgs[0].encoding)


def _hit_windows(msgs: list[Any]) -> HitWindows:
    starts = np.array([stamp_to_ns(m.window_start) for m in msgs], dtype=np.int64)
    order = np.argsort(starts, kind="stable")
    msgs = [msgs[i] for i in order]
    rows = [
        (stamp_to_ns(h.stamp), h.drum, h.stick, float(h.speed), (h.position.x, h.position.y, h.position.z), w)
        for w, m in enumerate(msgs)
        for h in m.hits
    ]
    return _hit_windows_of(starts[order], [stamp_to_ns(m.window_end) for m in msgs], rows)


def _hit_windows_of(start_ns: Sequence[int], end_ns: Sequence[int], rows: list[tuple]) -> HitWindows:
    """The windows in start order, and their hits as rows (stamp_ns, drum, stick, speed, position, window)."""
    return HitWindows(
        start_ns=np.asarray(start_ns, dtype=np.int64),
        end_ns=np.asarray(end_ns, dtype=np.int64),
        hit_stamp_ns=np.array([r[0] for r in rows], dtype=np.int64),
        hit_drum=np.array([r[1] for r in rows], dtype=str),
        hit_stick=np.array([r[2] for r in rows], dtype=str),
        hit_speed=np.array([r[3] for r in rows], dtype=np.float64),
        hit_position=np.array([r[4] for r in rows], dtype=np.float64).reshape(-1, 3),
        hit_window=np.array([r[5] for r in rows], dtype=np.int64),
    )


_WINDOW = struct.Struct("<4I")  # window_start, window_end: (sec, nsec) each
_HIT_STAMP = struct.Struct("<2I")
_HIT_SPEED_AND_POSITION = struct.Struct("<4d")


def _hit_windows_from_bytes(datas: list[bytes]) -> HitWindows | None:
    """drum_msgs/DrumHits read from their bytes: what _hit_windows makes of them one by one (rosbags' deserialiser cost
    each one more than the rest of its reading). Most windows carry no hit: their fields are read for all of them at
    once, and only the windows with hits one at a time. None when one does not parse to its end."""
    try:
        sizes = np.fromiter(map(len, datas), np.int64, len(datas))
        data = np.frombuffer(b"".join(datas), np.uint8)
        starts = np.cumsum(sizes) - sizes

        def uint32s(at: np.ndarray, count: int) -> np.ndarray:
            return data[at[:, None] + np.arange(4 * count)].copy().view("<u4").astype(np.int64)

        fields = 16 + uint32s(starts + 12, 1)[:, 0]  # past the header: seq, stamp and frame_id
        window = uint32s(starts + fields, 5)  # window_start, window_end (sec, nsec each), the number of hits
        start_ns, end_ns, count = window[:, 0] * NS + window[:, 1], window[:, 2] * NS + window[:, 3], window[:, 4]
        if ((count == 0) & (fields + 20 != sizes)).any():
            return None
        order = np.argsort(start_ns, kind="stable")  # as _hit_windows sorts them
        rows = []
        for w in np.flatnonzero(count[order] > 0).tolist():
            i = int(order[w])
            message, at = datas[i], int(fields[i]) + 20
            for _ in range(int(count[i])):
                sec, nsec = _HIT_STAMP.unpack_from(message, at)
                drum, at = _string(message, at + 8)
                stick, at = _string(message, at)
                speed, *position = _HIT_SPEED_AND_POSITION.unpack_from(message, at)
                at += _HIT_SPEED_AND_POSITION.size
                rows.append((sec * NS + nsec, drum, stick, speed, position, w))
            if at != len(message):
                return None
    except (struct.error, ValueError, IndexError, UnicodeDecodeError):
        return None
    return _hit_windows_of(start_ns[order].tolist(), end_ns[order].tolist(), rows)


def _audio(msgs: list[Any]) -> AudioStream:
    first = np.array([int(m.first_sample) for m in msgs], dtype=np.int64)
    order = np.argsort(first, kind="stable")
    msgs = [msgs[i] for i in order]
    chunks = [np.asarray(m.samples, dtype=np.float32) for m in msgs]
    rates = np.array([int(m.sample_rate) for m in msgs], dtype=np.int64)
    return AudioStream(
        sample_rate=int(rates[0]),
        stamp_ns=np.array([stamp_to_ns(m.header.stamp) for m in msgs], dtype=np.int64),
        first_sample=first[order],
        length=np.array([c.size for c in chunks], dtype=np.int64),
        samples=np.concatenate(chunks) if chunks else np.zeros(0, np.float32),
        sample_rates=rates,
    )


def _score_key(msg: Any) -> tuple:
    return (
        stamp_to_ns(msg.header.stamp),
        msg.title,
        tuple((stamp_to_ns(b.stamp), b.drum, b.stick, float(b.velocity)) for b in msg.beats),
    )


def _score(path: Path, msgs: list[Any]) -> Score:
    keys = {_score_key(m) for m in msgs}
    if len(keys) > 1:
        raise BagError(path, f"{len(keys)} different messages on {TOPIC_SCORE}: a bag holds one trial")
    stamp, title, beats = _score_key(msgs[0])
    return Score(
        stamp_ns=stamp,
        title=title,
        beat_stamp_ns=np.array([b[0] for b in beats], dtype=np.int64),
        beat_drum=np.array([b[1] for b in beats], dtype=str),
        beat_stick=np.array([b[2] for b in beats], dtype=str),
        beat_velocity=np.array([b[3] for b in beats], dtype=np.float32),
        copies=len(msgs),
        distinct=len(keys),
    )


def _no_score(done: TrialDone | None) -> Score:
    """The empty score of a trial driven by a raw trajectory (no planner, so no /drum/score): it starts at
    TrialDone.start (0 without one) and asks for no beat."""
    empty = np.zeros(0, dtype=str)
    return Score(
        stamp_ns=done.start_ns if done is not None else 0,
        title="",
        beat_stamp_ns=np.zeros(0, np.int64),
        beat_drum=empty,
        beat_stick=empty,
        beat_velocity=np.zeros(0, np.float32),
        copies=0,
        distinct=0,
    )


def _trial_done(msg: Any) -> TrialDone:
    return TrialDone(
        stamp_ns=stamp_to_ns(msg.header.stamp),
        trial=int(msg.trial),
        start_ns=stamp_to_ns(msg.start),
        end_ns=stamp_to_ns(msg.end),
        hits=int(msg.hits),
        ok=bool(msg.ok),
        message=str(msg.message),
    )


def _camera_info(msg: Any) -> CameraInfo:
    k = msg.K if hasattr(msg, "K") else msg.k  # ROS 1 spells it K, ROS 2 k
    return CameraInfo(width=int(msg.width), height=int(msg.height), k=tuple(float(x) for x in k))


def _trajectory(msg: Any) -> TrajectoryCommand:
    n = len(msg.joint_names)

    def matrix(attr: str) -> np.ndarray:
        out = np.full((len(msg.points), n), np.nan)
        for i, p in enumerate(msg.points):
            values = getattr(p, attr)
            if len(values) == n:
                out[i] = values
        return out

    return TrajectoryCommand(
        stamp_ns=stamp_to_ns(msg.header.stamp),
        joint_names=tuple(msg.joint_names),
        time_from_start_ns=np.array(
            [p.time_from_start.sec * NS + p.time_from_start.nanosec for p in msg.points], dtype=np.int64
        ),
        positions=matrix("positions"),
        velocities=matrix("velocities"),
        accelerations=matrix("accelerations"),
    )


# ---------------------------------------------------------------- checking


def _ms(ns: float) -> str:
    return f"{ns / 1e6:.3f} ms"


def _s(ns: float) -> str:
    return f"{ns / 1e9:.6f} s"


def check_stamps(stream: str, stamps: np.ndarray, gap_factor: float = GAP_FACTOR) -> list[StreamProblem]:
    """Stamps strictly increasing, and no step longer than gap_factor median steps (a gap: messages lost)."""
    problems: list[StreamProblem] = []
    if stamps.size < 2:
        return [StreamProblem(stream, f"{stamps.size} message(s); a trial needs at least 2")]
    steps = np.diff(stamps)
    if (steps <= 0).any():
        i = int(np.argmax(steps <= 0))
        problems.append(
            StreamProblem(stream, f"{int((steps <= 0).sum())} stamp(s) not increasing, first at {_s(stamps[i + 1])}")
        )
    period = float(np.median(steps))
    gaps = np.flatnonzero(steps > gap_factor * period)
    if gaps.size:
        i = int(gaps[0])
        problems.append(
            StreamProblem(
                stream,
                f"{gaps.size} gap(s) in a stream of period {_ms(period)}; the first "
                f"of {_ms(steps[i])} after {_s(stamps[i])}",
            )
        )
    return problems


def check_streams(
    s: TrialStreams, arm_joints: Sequence[str] = ARM_JOINTS, require_trial_done: bool = True
) -> list[StreamProblem]:
    """Everything in the bag that breaks the completeness bar of docs/contract.md; empty when the trial is whole."""
    problems: list[StreamProblem] = []
    problems += _check_joint_states(s.joint_states, arm_joints)
    problems += check_stamps(TOPIC_IMAGE, s.images.stamp_ns)
    problems += _check_hits(s.hits)
    problems += _check_audio(s.audio)
    problems += _check_trial(s, require_trial_done)
    return problems


def _check_joint_states(js: JointStates, arm_joints: Sequence[str]) -> list[StreamProblem]:
    problems = check_stamps(TOPIC_JOINT_STATES, js.stamp_ns)
    missing = [j for j in arm_joints if j not in js.names]
    if missing:
        problems.append(StreamProblem(TOPIC_JOINT_STATES, "no " + " ".join(missing)))
    else:
        bad = ~np.isfinite(js.position[:, js.columns(arm_joints)])
        if bad.any():
            problems.append(
                StreamProblem(
                    TOPIC_JOINT_STATES,
                    f"{int(bad.any(axis=1).sum())} message(s) without a finite position for every arm joint",
                )
            )
    return problems


def _check_hits(h: HitWindows) -> list[StreamProblem]:
    t = TOPIC_HITS
    if h.start_ns.size == 0:
        return [StreamProblem(t, "no windows")]
    problems = []
    if (h.end_ns <= h.start_ns).any():
        problems.append(StreamProblem(t, f"{int((h.end_ns <= h.start_ns).sum())} window(s) that end before they start"))
    joins = h.start_ns[1:] - h.end_ns[:-1]
    if (joins > 0).any():
        i = int(np.argmax(joins > 0))
        problems.append(
            StreamProblem(
                t,
                f"{int((joins > 0).sum())} gap(s) between windows; the first from "
                f"{_s(h.end_ns[i])} to {_s(h.start_ns[i + 1])}",
            )
        )
    if (joins < 0).any():
        i = int(np.argmax(joins < 0))
        problems.append(
            StreamProblem(t, f"{int((joins < 0).sum())} overlapping window(s); the first at {_s(h.start_ns[i + 1])}")
        )
    if h.hit_stamp_ns.size:
        outside = (h.hit_stamp_ns < h.start_ns[h.hit_window]) | (h.hit_stamp_ns >= h.end_ns[h.hit_window])
        if outside.any():
            problems.append(StreamProblem(t, f"{int(outside.sum())} hit(s) outside their window"))
        if not np.isfinite(h.hit_speed).all():
            problems.append(StreamProblem(t, "hit(s) with a non-finite speed"))
    return problems


def _check_audio(a: AudioStream) -> list[StreamProblem]:
    t = TOPIC_AUDIO
    problems = []
    if (a.sample_rates != a.sample_rate).any() or a.sample_rate <= 0:
        problems.append(StreamProblem(t, f"sample rate not one positive value: {sorted(set(a.sample_rates.tolist()))}"))
        return problems
    joins = a.first_sample[1:] - (a.first_sample[:-1] + a.length[:-1])
    if (joins > 0).any():
        i = int(np.argmax(joins > 0))
        problems.append(
            StreamProblem(
                t,
                f"{int((joins > 0).sum())} gap(s); the first of {int(joins[i])} samples "
                f"after sample {int(a.first_sample[i] + a.length[i])}",
            )
        )
    if (joins < 0).any():
        i = int(np.argmax(joins < 0))
        problems.append(
            StreamProblem(
                t, f"{int((joins < 0).sum())} overlapping chunk(s); the first at sample {int(a.first_sample[i + 1])}"
            )
        )
    if not np.isfinite(a.samples).all():
        problems.append(StreamProblem(t, f"{int((~np.isfinite(a.samples)).sum())} non-finite sample(s)"))
    # The header stamp is the time of the first sample; a recorder that confuses them shifts every onset.
    expected = a.first_sample * NS / a.sample_rate
    off = np.abs(a.stamp_ns - expected)
    if (off > NS / a.sample_rate + 1000).any():
        i = int(np.argmax(off))
        problems.append(
            StreamProblem(
                t,
                f"header stamp {_s(a.stamp_ns[i])} is not the time of first_sample "
                f"{int(a.first_sample[i])} ({_s(expected[i])})",
            )
        )
    return problems


def _check_trial(s: TrialStreams, require_trial_done: bool) -> list[StreamProblem]:
    problems = []
    td = s.trial_done
    if td is None:
        if require_trial_done:
            problems.append(StreamProblem(TOPIC_TRIAL_DONE, "no message: the trial did not finish recording"))
    elif not td.ok:
        problems.append(StreamProblem(TOPIC_TRIAL_DONE, f"trial cut short (ok false): {td.message!r}"))
    start, end = s.trial_interval_ns()
    if end <= start:
        problems.append(StreamProblem("trial", f"ends ({_s(end)}) before it starts ({_s(start)})"))
        return problems
    if s.score.beat_stamp_ns.size and (np.diff(s.score.beat_stamp_ns) < 0).any():
        problems.append(StreamProblem(TOPIC_SCORE, "beats not in time order"))
    problems += _check_coverage(s, start, end)
    return problems


def _check_coverage(s: TrialStreams, start: int, end: int) -> list[StreamProblem]:
    """Every stream spans the trial [start, end] (to within one of its own periods at either end)."""
    problems = []
    a = s.audio
    covered = {
        TOPIC_JOINT_STATES: (
            s.joint_states.stamp_ns[0],
            s.joint_states.stamp_ns[-1],
            _median_step(s.joint_states.stamp_ns),
        ),
        TOPIC_IMAGE: (s.images.stamp_ns[0], s.images.stamp_ns[-1], _median_step(s.images.stamp_ns)),
        TOPIC_HITS: (s.hits.start_ns[0], s.hits.end_ns[-1], 0),
        TOPIC_AUDIO: (math.floor(a.start_sample * NS / a.sample_rate), math.ceil(a.end_sample * NS / a.sample_rate), 0),
    }
    for topic, (first, last, slack) in covered.items():
        if first > start + slack or last < end - slack:
            problems.append(
                StreamProblem(topic, f"covers {_s(first)} to {_s(last)}, not the whole trial {_s(start)} to {_s(end)}")
            )
    return problems


def _median_step(stamps: np.ndarray) -> int:
    return int(np.median(np.diff(stamps))) if stamps.size > 1 else 0


def read_trial_bag(
    path: Path | str, arm_joints: Sequence[str] = ARM_JOINTS, require_trial_done: bool = True
) -> TrialStreams:
    """A bag's streams, or BagError listing every problem that makes it unusable as one whole trial."""
    streams = read_bag(path)
    problems = check_streams(streams, arm_joints, require_trial_done)
    if problems:
        text = [str(p) for p in problems]
        raise BagError(path, "; ".join(text), text)
    return streams
