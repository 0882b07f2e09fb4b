"""rosrun drum_audio bag_to_video on a trial recorded by scripts/record.sh (real nodes, real rosbag record) and checked
with Debian's ffprobe and ffmpeg: the duration, frame count, frame size and rate of the video, an AAC stream at
44.1 kHz, the audio decoded back from the MP4 against bag_to_wav's at a lag of at most one frame, a frame decoded at a
hit's time showing that moment of the bag (the stick at the drum, the drum's label lit); the closed-loop side by side
(desired audio left, recorded right); and bad input (no images, no audio, truncated) with no output left behind.

DRUMSIM_VIDEO_FRAME=PATH keeps the decoded hit frame as a PNG (docs/bag_to_video_frame.png is made so)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import warnings
from pathlib import Path

import numpy as np
import pytest
import rospy
import soundfile
import tf2_ros
import yaml

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[2]
FIXTURES = HERE / "fixtures"
KIT = ROOT / "src" / "drum_description" / "config" / "kit.yaml"
RATE = 44100
SCALE = 8
STRIP = 32  # the label strip under a frame upscaled 8x

pytestmark = pytest.mark.skipif(
    not all(shutil.which(t) for t in ("rosrun", "ffmpeg", "ffprobe")),
    reason="needs the built workspace and ffmpeg (scripts/setup.sh)",
)


def tool(*args, timeout=300) -> subprocess.CompletedProcess:
    return subprocess.run(["rosrun", "drum_audio", *map(str, args)], capture_output=True, text=True, timeout=timeout)


def ffprobe(path: Path) -> dict:
    done = subprocess.run(
        ["ffprobe", "-v", "error", "-count_frames", "-show_streams", "-show_format", "-of", "json", str(path)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


def decode_audio(path: Path, channels: int) -> np.ndarray:
    done = subprocess.run(
        [
            "ffmpeg",
            "-v",
            "error",
            "-i",
            str(path),
            "-map",
            "0:a:0",
            "-f",
            "f32le",
            "-ac",
            str(channels),
            "-ar",
            str(RATE),
            "-",
        ],
        capture_output=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr.decode()
    return np.frombuffer(done.stdout, np.float32).reshape(-1, channels)


def decode_frames(path: Path, width: int, height: int) -> np.ndarray:
    done = subprocess.run(
        [
            "ffmpeg",
            "-v",
            "error",
            "-i",
            str(path),
            "-map",
            "0:v:0",
            "-f",
            "rawvideo",
            "-pix_fmt",
            "rgb24",
            "-vsync",
            "passthrough",
            "-",
        ],
        capture_output=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr.decode()
    return np.frombuffer(done.stdout, np.uint8).reshape(-1, height, width, 3)


def best_lag(x: np.ndarray, y: np.ndarray, max_lag: int) -> tuple[int, float]:
    """The lag L (samples) maximising the normalised correlation of x[n] with y[n + L], and that correlation."""
    n = min(len(x), len(y)) - 2 * max_lag
    assert n > RATE // 2
    a = x[max_lag : max_lag + n].astype(np.float64)
    best = (0, -2.0)
    for lag in range(-max_lag, max_lag + 1):
        b = y[max_lag + lag : max_lag + lag + n].astype(np.float64)
        c = float(a @ b / (np.linalg.norm(a) * np.linalg.norm(b) + 1e-12))
        if c > best[1]:
            best = (lag, c)
    return best


class Recording:
    """What the bag holds, read with the rosbag Python API (the test's own oracle)."""

    def __init__(self, bag: Path):
        import rosbag

        self.frames: dict[int, np.ndarray] = {}
        self.hits: list[tuple[int, str]] = []
        self.hit_position: dict[int, np.ndarray] = {}
        self.first_sample = None
        self.trial_start_ns = None
        self.tf = tf2_ros.BufferCore(rospy.Duration(1000.0))
        with rosbag.Bag(str(bag)) as b, warnings.catch_warnings():
            warnings.simplefilter("ignore")  # tf2 warns about the bag's own message classes
            for topic, m, _ in b.read_messages(
                topics=[
                    "/head_camera/image_raw",
                    "/drum/hits",
                    "/drum/audio",
                    "/drum_sim/trial_done",
                    "/tf",
                    "/tf_static",
                    "/head_camera/camera_info",
                ]
            ):
                if topic in ("/tf", "/tf_static"):
                    for t in m.transforms:
                        (self.tf.set_transform_static if topic == "/tf_static" else self.tf.set_transform)(t, "bag")
                elif topic == "/head_camera/camera_info":
                    self.K = np.array(m.K).reshape(3, 3)
                    self.camera_frame = m.header.frame_id
                elif topic == "/head_camera/image_raw":
                    self.size = (m.width, m.height)
                    self.frames[m.header.stamp.to_nsec()] = np.frombuffer(m.data, np.uint8).reshape(
                        m.height, m.width, 3
                    )
                elif topic == "/drum/hits":
                    self.hits += [(h.stamp.to_nsec(), h.drum) for h in m.hits]
                    self.hit_position.update(
                        {h.stamp.to_nsec(): np.array([h.position.x, h.position.y, h.position.z]) for h in m.hits}
                    )
                elif topic == "/drum/audio" and self.first_sample is None:
                    self.first_sample = m.first_sample
                elif topic == "/drum_sim/trial_done" and m.ok:
                    self.trial_start_ns = m.start.to_nsec()
        self.stamps = sorted(self.frames)
        self.period_ns = int(np.median(np.diff(self.stamps)))

    def project(self, point: np.ndarray, stamp_ns: int) -> tuple[float, float]:
        """A point of the base frame in the camera's image (pixels, camera_info's K and the bag's tf)."""
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            t = self.tf.lookup_transform_core(self.camera_frame, "base", rospy.Time(0, stamp_ns)).transform
        x, y, z, w = t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w
        R = np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
            ]
        )
        c = R @ point + np.array([t.translation.x, t.translation.y, t.translation.z])
        uvw = self.K @ c
        return uvw[0] / uvw[2], uvw[1] / uvw[2]


@pytest.fixture(scope="module")
def recorded(tmp_path_factory) -> Path:
    bag = tmp_path_factory.mktemp("video") / "groove.bag"
    # Paced at real time: rosbag record drops messages when a busy machine starves it of the 4x that record.sh
    # paces by default (a gap in /joint_states fails the bag), and this test is about the bag, not the recorder.
    done = subprocess.run(
        [
            "scripts/record.sh",
            str(FIXTURES / "played.tab"),
            str(bag),
            "--seed",
            "4",
            "--param",
            "drum_sim/real_time_factor=1",
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=240,
        start_new_session=True,
    )
    assert done.returncode == 0 and bag.is_file(), done.stdout + done.stderr
    return bag


@pytest.fixture(scope="module")
def video(recorded: Path) -> tuple[Path, subprocess.CompletedProcess]:
    out = recorded.with_suffix(".mp4")
    done = tool("bag_to_video", recorded, out)
    assert done.returncode == 0, done.stderr
    return out, done


def test_help():
    done = tool("bag_to_video", "--help")
    assert done.returncode == 0 and done.stdout.startswith("usage: bag_to_video")


def test_the_video_has_the_frames_at_their_rate_and_the_audio_at_44k1(recorded: Path, video, figures) -> None:
    out, done = video
    assert not Path(str(out) + ".partial").exists()
    rec = Recording(recorded)
    info = ffprobe(out)
    v = next(s for s in info["streams"] if s["codec_type"] == "video")
    a = next(s for s in info["streams"] if s["codec_type"] == "audio")
    frame_s = rec.period_ns / 1e9
    n_frames = (rec.stamps[-1] - rec.stamps[0]) // rec.period_ns + 1  # the camera's grid, first to last frame
    assert len(rec.stamps) == n_frames  # record.sh's bags are gap-free: one video frame per camera frame
    assert (v["codec_name"], v["pix_fmt"], v["profile"]) == ("h264", "yuv420p", "High")
    assert (v["width"], v["height"]) == (rec.size[0] * SCALE, rec.size[1] * SCALE + STRIP)
    assert v["r_frame_rate"] == "50/1" and rec.period_ns == 20_000_000
    assert int(v["nb_read_frames"]) == n_frames
    assert (a["codec_name"], int(a["sample_rate"]), a["channels"]) == ("aac", RATE, 1)
    duration = float(info["format"]["duration"])
    assert abs(duration - n_frames * frame_s) <= frame_s, (duration, n_frames * frame_s)
    assert abs(float(v["duration"]) - n_frames * frame_s) <= frame_s
    assert abs(float(a["duration"]) - n_frames * frame_s) <= frame_s
    assert info["format"]["format_name"].startswith("mov,mp4")
    figures.setdefault("bag_to_video on a recorded trial", []).extend(
        [
            f"ffprobe: {v['nb_read_frames']} frames at {v['r_frame_rate']} ({n_frames} camera frames), "
            f"{v['width']}x{v['height']}, duration {duration:.3f} s (frames {n_frames * frame_s:.3f} s; video "
            f"{float(v['duration']):.3f} s, audio {float(a['duration']):.3f} s), "
            f"{a['codec_name']} {a['sample_rate']} Hz",
            "bag_to_video: " + done.stderr.strip().splitlines()[-1],
        ]
    )


def late_start(recorded: Path, path: Path, first_frame_s: float, first_audio_s: float) -> Path:
    """The bag without the camera frames before first_frame_s and the audio chunks before first_audio_s: a video
    whose first frame is not at sample 0, and whose audio starts before it."""
    import rosbag

    with rosbag.Bag(str(recorded)) as src, rosbag.Bag(str(path), "w") as dst:
        for t, m, stamp in src.read_messages():
            if t == "/head_camera/image_raw" and m.header.stamp.to_sec() < first_frame_s - 1e-6:
                continue
            if t == "/drum/audio" and m.first_sample < first_audio_s * RATE:
                continue
            dst.write(t, m, stamp)
    return path


@pytest.mark.parametrize("start", ["as recorded", "late"])
def test_the_audio_lines_up_with_the_first_frame(recorded: Path, video, tmp_path: Path, figures, start: str) -> None:
    out, _ = video
    if start == "late":
        recorded = late_start(recorded, tmp_path / "late.bag", 0.7, 0.25)
        out = tmp_path / "late.mp4"
        done = tool("bag_to_video", recorded, out)
        assert done.returncode == 0, done.stderr
    rec = Recording(recorded)
    wav = tmp_path / "ref.wav"
    done = tool("bag_to_wav", recorded, wav, "--from-zero")
    assert done.returncode == 0, done.stderr
    ref, rate = soundfile.read(wav, dtype="float32")  # ref[i] = stream sample i
    assert rate == RATE
    s0 = (rec.stamps[0] * RATE + 500_000_000) // 1_000_000_000  # the stream's sample at the first frame's stamp
    mp4 = decode_audio(out, 1)[:, 0]
    expected = np.zeros(len(mp4), np.float32)
    part = ref[s0 : s0 + len(mp4)]
    expected[: len(part)] = part
    frame = rec.period_ns * RATE // 1_000_000_000  # samples per frame: 882
    lag, corr = best_lag(expected, mp4, 2 * frame)
    # mp4[n] matches ref[s0 + n + lag]: lag 0 is the first frame's stamp exactly
    assert abs(lag) <= frame, (lag, corr)
    assert corr > 0.9
    # ffmpeg decodes whole AAC frames of 1024 samples: the decoded tail may run up to one of them past the frames
    # (the container's and the stream's durations, checked above, are the frames')
    assert 0 <= len(mp4) - round(len(rec.stamps) * rec.period_ns * RATE / 1e9) <= 1024
    if start == "late":
        assert s0 == 30870 and rec.first_sample >= 11025
    figures.setdefault("bag_to_video on a recorded trial", []).append(
        f"sync ({start}): first frame at {rec.stamps[0] / 1e9:.3f} s = stream sample {s0} "
        f"(the recorded audio starts at sample {rec.first_sample}); "
        f"the MP4's decoded audio against bag_to_wav's: best lag {lag} samples "
        f"({lag / RATE * 1e3:+.2f} ms), correlation {corr:.4f}"
    )


def test_a_frame_at_a_hit_shows_that_moment(recorded: Path, video, figures) -> None:
    out, _ = video
    rec = Recording(recorded)
    kit = {d["code"]: d for d in yaml.safe_load(KIT.read_text())["drums"]}
    codes = list(kit)
    w, h = rec.size[0] * SCALE, rec.size[1] * SCALE
    frames = decode_frames(out, w, h + STRIP)
    assert len(frames) == len(rec.stamps)
    checked = 0
    for stamp, drum in rec.hits:
        k = -(-(stamp - rec.stamps[0]) // rec.period_ns)  # the first frame at or after the hit
        if k + 10 >= len(frames) or k < 10:
            continue
        picture = frames[k][:h].reshape(rec.size[1], SCALE, rec.size[0], SCALE, 3).mean(axis=(1, 3))
        # The decoded frame is the bag's frame of that slot, not its neighbours (each pixel an 8x8 block)...
        errors = {j: float(np.abs(picture - rec.frames[rec.stamps[j]]).mean()) for j in range(k - 3, k + 4)}
        assert min(errors, key=errors.get) == k, (drum, errors)
        assert errors[k] < 8.0
        # ... which shows the stick at the drum: where the hit's point (kit.yaml's drum centre plus the hit's position
        # on its flat surface) projects into the camera, the decoded picture has the stick's wood colour, amid the
        # drum's own colour
        u, v = rec.project(np.array(kit[drum]["position"]) + rec.hit_position[stamp], stamp)
        assert stick_at(picture, u, v, kit[drum]["colour"]), (drum, u, v)
        # ... and the drum's label under the picture is lit in its colour, the others not (unless hit too)
        lit = {c: box_colour(frames[k], h, codes.index(c), len(codes)) for c in codes}
        colour = np.array(kit[drum]["colour"]) * 255
        assert np.abs(lit[drum] - colour).max() < 40, (drum, lit[drum])
        checked += 1
        if checked == 1 and os.environ.get("DRUMSIM_VIDEO_FRAME"):
            subprocess.run(
                [
                    "ffmpeg",
                    "-v",
                    "error",
                    "-y",
                    "-f",
                    "rawvideo",
                    "-pix_fmt",
                    "rgb24",
                    "-video_size",
                    f"{w}x{h + STRIP}",
                    "-i",
                    "-",
                    "-frames:v",
                    "1",
                    os.environ["DRUMSIM_VIDEO_FRAME"],
                ],
                input=frames[k].tobytes(),
                check=True,
                timeout=60,
            )
    assert checked >= 3
    figures.setdefault("bag_to_video on a recorded trial", []).append(
        f"{checked} hits: the frame decoded at each is the bag's frame of that slot, its drum's label lit"
    )


def box_colour(frame: np.ndarray, top: int, i: int, n: int) -> np.ndarray:
    width = frame.shape[1]
    x0 = i * width // n
    return frame[top + 3 : top + 6, x0 + 3 : x0 + 6].reshape(-1, 3).mean(axis=0)


def like(pixels: np.ndarray, colour, tolerance: float = 0.1) -> np.ndarray:
    """Pixels of this colour at any brightness from 40% (the renderer's shading)."""
    p = pixels.reshape(-1, 3).astype(np.float64)
    c = np.asarray(colour, np.float64) * 255.0
    scale = p @ c / (c @ c)
    residual = np.linalg.norm(p - scale[:, None] * c[None, :], axis=1) / (np.linalg.norm(p, axis=1) + 1e-9)
    return ((residual < tolerance) & (scale > 0.4)).reshape(pixels.shape[:-1])


def stick_at(picture: np.ndarray, u: float, v: float, drum_colour) -> bool:
    """The stick's wood (drummer.urdf's stick_wood, 0.85 0.72 0.5) within a pixel of (u, v), and the drum's colour
    around it (at least 8 of the 5x5 pixels)."""
    i, j = int(round(v)), int(round(u))
    near = picture[i - 1 : i + 2, j - 1 : j + 2]
    around = picture[i - 2 : i + 3, j - 2 : j + 3]
    return bool(like(near, (0.85, 0.72, 0.5), 0.12).any()) and int(like(around, drum_colour).sum()) >= 8


def test_side_by_side_puts_the_desired_audio_left_and_the_recording_right(recorded: Path, tmp_path: Path) -> None:
    rec = Recording(recorded)
    desired = tmp_path / "desired.wav"
    assert tool("synth_score", FIXTURES / "played.tab", desired, "--noise", "0").returncode == 0
    played = tmp_path / "played.wav"
    assert tool("bag_to_wav", recorded, played, "--from-zero").returncode == 0
    out = tmp_path / "side.mp4"
    done = tool("bag_to_video", recorded, out, "--side-by-side", desired, "--no-labels")
    assert done.returncode == 0, done.stderr
    info = ffprobe(out)
    a = next(s for s in info["streams"] if s["codec_type"] == "audio")
    v = next(s for s in info["streams"] if s["codec_type"] == "video")
    assert (a["channels"], int(a["sample_rate"])) == (2, RATE)
    assert (v["width"], v["height"]) == (rec.size[0] * SCALE, rec.size[1] * SCALE)  # no label strip
    stereo = decode_audio(out, 2)
    s0 = (rec.stamps[0] * RATE + 500_000_000) // 1_000_000_000
    want, _ = soundfile.read(desired, dtype="float32")
    got, _ = soundfile.read(played, dtype="float32")
    # The desired audio's sample 0 is the trial's start (TrialDone.start) in sim time
    start = (rec.trial_start_ns * RATE + 500_000_000) // 1_000_000_000
    left = np.zeros(len(stereo), np.float32)
    seg = want[max(0, s0 - start) : max(0, s0 - start) + len(stereo)]
    left[max(0, start - s0) : max(0, start - s0) + len(seg)] = seg[: len(stereo) - max(0, start - s0)]
    right = np.zeros(len(stereo), np.float32)
    seg = got[s0 : s0 + len(stereo)]
    right[: len(seg)] = seg
    lag_l, corr_l = best_lag(left, stereo[:, 0], 882)
    lag_r, corr_r = best_lag(right, stereo[:, 1], 882)
    assert abs(lag_l) <= 882 and corr_l > 0.9, (lag_l, corr_l)
    assert abs(lag_r) <= 882 and corr_r > 0.9, (lag_r, corr_r)


def test_bad_input_names_the_bag_and_leaves_no_output(recorded: Path, tmp_path: Path) -> None:
    import rosbag

    out = tmp_path / "out.mp4"

    def no_output():
        return not out.exists() and not Path(str(out) + ".partial").exists()

    def without(topic: str, name: str) -> Path:
        path = tmp_path / name
        with rosbag.Bag(str(recorded)) as src, rosbag.Bag(str(path), "w") as dst:
            for t, m, stamp in src.read_messages(raw=True):
                if t != topic:
                    dst.write(t, m, stamp, raw=True)
        return path

    no_images = tool("bag_to_video", without("/head_camera/image_raw", "no_images.bag"), out)
    assert no_images.returncode != 0 and no_output()
    assert "no_images.bag: no camera frames: " in no_images.stderr and "/head_camera/image_raw" in no_images.stderr

    no_audio = tool("bag_to_video", without("/drum/audio", "no_audio.bag"), out)
    assert no_audio.returncode != 0 and no_output()
    assert "no_audio.bag: no audio: " in no_audio.stderr and "/drum/audio" in no_audio.stderr

    data = recorded.read_bytes()
    (tmp_path / "cut.bag").write_bytes(data[: len(data) * 2 // 3])
    cut = tool("bag_to_video", tmp_path / "cut.bag", out)
    assert cut.returncode != 0 and no_output()
    assert "cut.bag" in cut.stderr and ("truncated" in cut.stderr or "index" in cut.stderr)

    missing = tool("bag_to_video", tmp_path / "missing.bag", out)
    assert missing.returncode != 0 and "missing.bag" in missing.stderr and no_output()

    # An existing OUT.mp4 stays as it was when the new one fails
    out.write_bytes(b"previous")
    again = tool("bag_to_video", tmp_path / "no_audio.bag", out)
    assert again.returncode != 0 and out.read_bytes() == b"previous"
    assert not Path(str(out) + ".partial").exists()
    assert not list(tmp_path.glob("*.partial")) and not list(tmp_path.glob("*.ffmpeg.log"))

    usage = tool("bag_to_video", recorded, out, "--scale", "0")
    assert usage.returncode == 2 and "--scale" in usage.stderr
