"""Synthesises small trial bags that follow the bag contract of docs/contract.md, with Debian's python rosbag and genpy
messages, so that drum_learning can be tested before the simulator, planner and synth exist.

Every signal is known in closed form so tests can check alignment exactly:
- joint j follows `joint_angle(t)[j]` (smooth sines), sampled at `joint_hz`;
- frame k's pixel (0, 0) holds (k % 256, k // 256, 7) and a bright square moves with the left wrist;
- audio is low noise plus, at sample round(hit time * rate) of each hit, a decaying tone of the drum's pitch;
- DrumHits windows tile sim time from 0; the Score's stamp is the trial start.
Receive times are deliberately not the header stamps (offset and jittered), as in a real recording.
`Defects` break a bag in the ways a recorder can.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

DRUM_PITCH = {"SD": 185.0, "HH": 410.0, "CC": 320.0, "RC": 520.0, "T1": 160.0, "T2": 120.0}
STICK = {"SD": "right", "HH": "left", "CC": "left", "RC": "right", "T1": "left", "T2": "right"}
JOINTS = [f"{s}_{j}" for s in ("left", "right") for j in ("s0", "s1", "e0", "e1", "w0", "w1", "w2")] + ["head_pan"]


@dataclass
class Defects:
    drop_audio_chunk: int = -1  # index of an audio chunk left out (a gap)
    drop_hits_window: int = -1  # index of a DrumHits window left out
    drop_frames: Sequence[int] = ()  # camera frames left out
    omit_topics: Sequence[str] = ()  # topics not recorded at all
    no_trial_done: bool = False
    truncate_to: float = 0.0  # keep only this fraction of the bag's bytes (a recorder killed)


@dataclass
class SyntheticTrial:
    title: str = "Test beat"
    start_s: float = 0.5  # the Score's stamp: beats at start + tab time
    duration_s: float = 1.0  # the trial ends at start + duration (TrialDone.end)
    record_s: float = 0.1  # streams run this long past the end
    hits: Sequence[tuple[float, str, float]] = (
        (0.2, "SD", 2.0),
        (0.45, "HH", 1.5),
        (0.7, "T1", 2.5),
    )  # (tab time, drum, speed)
    camera_hz: float = 50.0
    camera_offset_s: float = 0.0073  # frame k at offset + k / camera_hz: between joint samples
    joint_hz: float = 200.0
    image_size: int = 64
    sample_rate: int = 44100
    audio_chunk: int = 441
    hits_window_s: float = 0.01
    seed: int = 0
    motion: float = 1.0  # scales the joint motion, so trials of different tabs differ
    defects: Defects = field(default_factory=Defects)

    @property
    def end_s(self) -> float:
        return self.start_s + self.duration_s

    def hit_times(self) -> list[float]:
        return [self.start_s + t for t, _, _ in self.hits]


def frame_time(trial: SyntheticTrial, k: int) -> float:
    return trial.camera_offset_s + k / trial.camera_hz


def joint_angle(t: np.ndarray | float, motion: float = 1.0) -> np.ndarray:
    """(len(t), 15) positions of JOINTS at sim times t."""
    t = np.atleast_1d(np.asarray(t, dtype=np.float64))
    j = np.arange(len(JOINTS))
    return 0.1 * j + 0.3 * motion * np.sin(2 * np.pi * (0.5 + 0.25 * j) * t[:, None] + 0.4 * j)


def frame_image(k: int, t: float, size: int, motion: float = 1.0) -> np.ndarray:
    img = np.full((size, size, 3), 40, np.uint8)
    q = joint_angle(t, motion)[0]
    cx = int((0.5 + 0.35 * np.sin(q[4])) * (size - 8))
    cy = int((0.5 + 0.35 * np.cos(q[11])) * (size - 8))
    img[cy : cy + 8, cx : cx + 8] = (250, 200, 30)
    img[0, 0] = (k % 256, k // 256, 7)
    return img


def audio_signal(trial: SyntheticTrial, n_samples: int) -> np.ndarray:
    rng = np.random.default_rng(trial.seed)
    audio = (1e-3 * rng.standard_normal(n_samples)).astype(np.float64)
    tail = np.arange(int(0.08 * trial.sample_rate)) / trial.sample_rate
    for (_, drum, speed), ht in zip(trial.hits, trial.hit_times()):
        onset = round(ht * trial.sample_rate)
        tone = min(1.0, speed / 3.0) * np.exp(-tail / 0.02) * np.sin(2 * np.pi * DRUM_PITCH[drum] * tail)
        end = min(n_samples, onset + tail.size)
        audio[onset:end] += tone[: end - onset]
    return np.clip(audio, -1, 1).astype(np.float32)


def write_trial_bag(path: Path, trial: SyntheticTrial | None = None) -> Path:
    """Writes the trial (default SyntheticTrial()) to path (a ROS 1 bag) and returns path."""
    trial = trial or SyntheticTrial()
    import rosbag
    import rospy
    from geometry_msgs.msg import Point
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import CameraInfo, Image, JointState
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    from drum_msgs.msg import AudioChunk, Beat, DrumHit, DrumHits, Score, TrialDone

    d = trial.defects
    rng = np.random.default_rng(trial.seed + 1)
    stop_s = trial.end_s + trial.record_s
    out: list[tuple[float, str, object]] = []  # (receive time, topic, message)

    def put(stamp_s: float, topic: str, msg: object) -> None:
        if topic not in d.omit_topics:
            out.append((100.0 + stamp_s + rng.uniform(0, 0.003), topic, msg))

    def rtime(t_s: float) -> rospy.Time:
        ns = int(round(t_s * 1e9))
        return rospy.Time(ns // 10**9, ns % 10**9)

    score = Score(
        title=trial.title,
        beats=[
            Beat(stamp=rtime(ht), drum=drum, stick=STICK[drum], velocity=min(1.0, speed / 3.0))
            for (_, drum, speed), ht in zip(trial.hits, trial.hit_times())
        ],
    )
    score.header.stamp = rtime(trial.start_s)
    put(0.0, "/drum/score", score)
    traj = JointTrajectory(joint_names=JOINTS[:14])
    traj.header.stamp = rtime(trial.start_s)
    for tp in np.arange(0.0, trial.duration_s + 1e-9, 0.1):
        traj.points.append(
            JointTrajectoryPoint(
                positions=list(joint_angle(trial.start_s + tp, trial.motion)[0, :14]),
                time_from_start=rospy.Duration.from_sec(tp),
            )
        )
    put(0.0, "/drum_sim/joint_trajectory", traj)

    for t in np.arange(0.0, stop_s, 0.01):
        put(t, "/clock", Clock(clock=rtime(t)))
    n_js = int(np.floor(stop_s * trial.joint_hz)) + 1
    for i in range(n_js):
        t = i / trial.joint_hz
        q = joint_angle(t, trial.motion)[0]
        js = JointState(name=JOINTS, position=list(q), velocity=[0.0] * len(JOINTS), effort=[0.0] * len(JOINTS))
        js.header.stamp = rtime(t)
        put(t, "/joint_states", js)
    n_frames = int(np.floor((stop_s - trial.camera_offset_s) * trial.camera_hz)) + 1
    for k in range(n_frames):
        if k in d.drop_frames:
            continue
        t = frame_time(trial, k)
        img = frame_image(k, t, trial.image_size, trial.motion)
        msg = Image(
            height=trial.image_size,
            width=trial.image_size,
            encoding="rgb8",
            step=3 * trial.image_size,
            data=img.tobytes(),
        )
        msg.header.stamp = rtime(t)
        msg.header.frame_id = "head_camera_optical"
        put(t, "/head_camera/image_raw", msg)
        if k % 25 == 0:
            info = CameraInfo(width=trial.image_size, height=trial.image_size, K=[50.0, 0, 32, 0, 50.0, 32, 0, 0, 1])
            info.header.stamp = rtime(t)
            put(t, "/head_camera/camera_info", info)

    windows = int(round(stop_s / trial.hits_window_s))
    hits_ns = [(int(round(ht * 1e9)), drum, speed) for (_, drum, speed), ht in zip(trial.hits, trial.hit_times())]
    for w in range(windows):
        ws, we = w * trial.hits_window_s, (w + 1) * trial.hits_window_s
        ws_ns, we_ns = int(round(ws * 1e9)), int(round(we * 1e9))
        msg = DrumHits(window_start=rtime(ws), window_end=rtime(we))
        msg.header.stamp = rtime(we)
        for h_ns, drum, speed in hits_ns:
            if ws_ns <= h_ns < we_ns:
                msg.hits.append(
                    DrumHit(
                        stamp=rospy.Time(h_ns // 10**9, h_ns % 10**9),
                        drum=drum,
                        stick=STICK[drum],
                        speed=speed,
                        position=Point(0.01, -0.02, 0.0),
                    )
                )
        if w != d.drop_hits_window:
            put(we, "/drum/hits", msg)

    n_samples = int(np.ceil(stop_s * trial.sample_rate / trial.audio_chunk)) * trial.audio_chunk
    audio = audio_signal(trial, n_samples)
    for c, first in enumerate(range(0, n_samples, trial.audio_chunk)):
        msg = AudioChunk(
            sample_rate=trial.sample_rate, first_sample=first, samples=audio[first : first + trial.audio_chunk].tolist()
        )
        msg.header.stamp = rospy.Time(
            first // trial.sample_rate, (first % trial.sample_rate) * 10**9 // trial.sample_rate
        )
        if c != d.drop_audio_chunk:
            put((first + trial.audio_chunk) / trial.sample_rate, "/drum/audio", msg)

    if not d.no_trial_done:
        done = TrialDone(
            trial=0, start=rtime(trial.start_s), end=rtime(trial.end_s), hits=len(trial.hits), ok=True, message=""
        )
        done.header.stamp = rtime(trial.end_s)
        put(trial.end_s, "/drum_sim/trial_done", done)

    out.sort(key=lambda x: x[0])
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with rosbag.Bag(str(path), "w") as bag:
        for receive, topic, msg in out:
            bag.write(topic, msg, rospy.Time.from_sec(receive))
    if d.truncate_to:
        size = path.stat().st_size
        with open(path, "r+b") as f:
            f.truncate(int(size * d.truncate_to))
            os.fsync(f.fileno())
    return path
