"""roslaunch drum_description view.launch bag:=BAG, for real: a trial recorded by scripts/record.sh, replayed by rosbag
play --clock into rviz with the saved config (rviz/drummer.rviz) on an Xvfb display; a screenshot of the display
(ffmpeg's x11grab) must show every drum of kit.yaml in its colour in the 3D view (the kit markers) and the head
camera's image beside it, so that a broken config, launch file or marker node fails.

DRUMSIM_VIEW_SCREENSHOT=PATH keeps the screenshot (docs/rviz_view.png is made so)."""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[2]
KIT = HERE.parent / "config" / "kit.yaml"
WIDTH, HEIGHT = 1280, 720
BACKGROUND = (40, 44, 52)  # the 3D view's background colour in rviz/drummer.rviz

pytestmark = pytest.mark.skipif(
    not all(shutil.which(t) for t in ("rosrun", "roslaunch", "rviz", "Xvfb", "ffmpeg")),
    reason="needs the built workspace, rviz, Xvfb and ffmpeg (scripts/setup.sh)",
)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def stop(proc: subprocess.Popen, sig=signal.SIGINT, wait: float = 15.0) -> None:
    if proc.poll() is None:
        try:
            os.killpg(proc.pid, sig)
            proc.wait(timeout=wait)
        except (ProcessLookupError, subprocess.TimeoutExpired):
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            proc.wait()


@pytest.fixture(scope="module")
def recorded(tmp_path_factory) -> Path:
    bag = tmp_path_factory.mktemp("view") / "view.bag"
    # Paced at real time: rosbag record drops messages when a busy machine starves it of the 4x that record.sh
    # paces by default (a gap in /joint_states fails the bag), and this test is about the bag, not the recorder.
    done = subprocess.run(
        [
            "scripts/record.sh",
            str(HERE / "fixtures" / "view.tab"),
            str(bag),
            "--seed",
            "2",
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
def display(tmp_path_factory):
    """An Xvfb display of its own (the server picks a free number)."""
    read, write = os.pipe()
    log = open(tmp_path_factory.mktemp("xvfb") / "xvfb.log", "w")
    proc = subprocess.Popen(
        ["Xvfb", "-displayfd", str(write), "-screen", "0", f"{WIDTH}x{HEIGHT}x24", "-nolisten", "tcp"],
        pass_fds=(write,),
        stdout=log,
        stderr=log,
        start_new_session=True,
    )
    os.close(write)
    number = b""
    with os.fdopen(read, "rb") as f:
        while not number.endswith(b"\n"):
            c = f.read(1)
            if not c:
                break
            number += c
    assert number.strip().isdigit(), "Xvfb did not start"
    yield f":{number.strip().decode()}"
    stop(proc, signal.SIGTERM)
    log.close()


def screenshot(display: str) -> np.ndarray:
    done = subprocess.run(
        [
            "ffmpeg",
            "-hide_banner",
            "-loglevel",
            "error",
            "-f",
            "x11grab",
            "-video_size",
            f"{WIDTH}x{HEIGHT}",
            "-i",
            f"{display}+0,0",
            "-frames:v",
            "1",
            "-f",
            "rawvideo",
            "-pix_fmt",
            "rgb24",
            "-",
        ],
        capture_output=True,
        timeout=60,
    )
    assert done.returncode == 0, done.stderr.decode()
    return np.frombuffer(done.stdout, np.uint8).reshape(HEIGHT, WIDTH, 3)


def colour_masks(img: np.ndarray, kit: dict) -> dict[str, np.ndarray]:
    """Per drum, the pixels of its colour as rviz shades it: the same chromaticity (the residual of the best scaled
    kit colour under 12% of the pixel) at 40-130% of the kit colour's brightness. The arms' dark red (0.5 0.1 0.1)
    is too desaturated for the snare's (0.95 0.05 0.05)."""
    p = img.reshape(-1, 3).astype(np.float64)
    norm = np.linalg.norm(p, axis=1) + 1e-9
    out = {}
    for d in kit["drums"]:
        c = np.asarray(d["colour"], np.float64) * 255.0
        scale = p @ c / (c @ c)
        residual = np.linalg.norm(p - scale[:, None] * c[None, :], axis=1) / norm
        out[d["code"]] = ((residual < 0.12) & (scale > 0.4) & (scale < 1.3) & (p.max(axis=1) > 70)).reshape(
            img.shape[:2]
        )
    return out


def render_view_box(img: np.ndarray) -> tuple[int, int, int, int]:
    """The 3D view: the bounding box of the pixels of its background colour (rows y0:y1, columns x0:x1)."""
    ys, xs = np.nonzero(np.all(img == np.array(BACKGROUND, np.uint8), axis=2))
    if len(ys) < 1000:
        return (0, 0, 0, 0)
    return int(ys.min()), int(ys.max()) + 1, int(xs.min()), int(xs.max()) + 1


def counts(img: np.ndarray, kit: dict) -> tuple[dict[str, int], dict[str, int], tuple[int, int, int, int]]:
    box = render_view_box(img)
    y0, y1, x0, x1 = box
    inside = np.zeros(img.shape[:2], bool)
    inside[y0:y1, x0:x1] = True
    masks = colour_masks(img, kit)
    return (
        {k: int((m & inside).sum()) for k, m in masks.items()},
        {k: int((m & ~inside).sum()) for k, m in masks.items()},
        box,
    )


def test_rviz_shows_the_kit_and_the_head_camera_of_a_replayed_bag(
    recorded: Path, display: str, tmp_path: Path, figures
) -> None:
    kit = yaml.safe_load(KIT.read_text())
    port = free_port()
    env = {
        **os.environ,
        "DISPLAY": display,
        "ROS_MASTER_URI": f"http://127.0.0.1:{port}",
        "ROS_IP": "127.0.0.1",
        "ROS_LOG_DIR": str(tmp_path / "log"),
        "LIBGL_ALWAYS_SOFTWARE": "1",
    }
    log = open(tmp_path / "roslaunch.log", "w")
    launch = subprocess.Popen(
        ["roslaunch", "-p", str(port), "drum_description", "view.launch", f"bag:={recorded}", "rate:=0.5"],
        cwd=ROOT,
        env=env,
        stdout=log,
        stderr=subprocess.STDOUT,
        start_new_session=True,
    )
    MIN_3D, MIN_CAMERA = 150, 20
    try:
        deadline = time.monotonic() + 150
        best = None
        while time.monotonic() < deadline:
            assert launch.poll() is None, "view.launch ended:\n" + (tmp_path / "roslaunch.log").read_text()[-3000:]
            time.sleep(3)
            img = screenshot(display)
            in_view, beside, box = counts(img, kit)
            score = min(in_view.values()) + min(min(beside.values()), MIN_CAMERA)
            if best is None or score > best[0]:
                best = (score, img, in_view, beside, box)
            # the camera shows the drums it sees (the crash may be behind an arm): any four of them will do
            if min(in_view.values()) >= MIN_3D and sorted(beside.values())[-4] >= MIN_CAMERA:
                break
    finally:
        stop(launch)
        log.close()
    _, img, in_view, beside, box = best
    keep = os.environ.get("DRUMSIM_VIEW_SCREENSHOT")
    shot = Path(keep) if keep else tmp_path / "rviz.png"
    subprocess.run(
        [
            "ffmpeg",
            "-hide_banner",
            "-loglevel",
            "error",
            "-y",
            "-f",
            "rawvideo",
            "-pix_fmt",
            "rgb24",
            "-video_size",
            f"{WIDTH}x{HEIGHT}",
            "-i",
            "-",
            "-frames:v",
            "1",
            str(shot),
        ],
        input=img.tobytes(),
        check=True,
        timeout=60,
    )
    figures.setdefault("rviz screenshot: pixels of each drum's colour", []).extend(
        [
            f"3D view {box}: " + ", ".join(f"{k} {v}" for k, v in in_view.items()),
            "beside it (the head camera): " + ", ".join(f"{k} {v}" for k, v in beside.items()),
            f"screenshot: {shot}",
        ]
    )
    assert box[1] - box[0] > 200 and box[3] - box[2] > 300, f"no 3D view in the screenshot ({shot})"
    for code, n in in_view.items():
        assert n >= MIN_3D, f"{code}: {n} pixels of its colour in rviz's 3D view ({in_view}); screenshot {shot}"
    assert sorted(beside.values())[-4] >= MIN_CAMERA, f"no head-camera image beside the 3D view ({beside}); {shot}"
