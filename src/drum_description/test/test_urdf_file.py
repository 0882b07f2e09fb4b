"""The committed URDF is what the generator writes, check_urdf accepts it, and it has Baxter's joints."""

import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

PKG = Path(__file__).resolve().parents[1]
URDF = PKG / "urdf" / "drummer.urdf"
ARM = ["s0", "s1", "e0", "e1", "w0", "w1", "w2"]


def test_committed_urdf_is_generated(tmp_path: Path) -> None:
    out = tmp_path / "drummer.urdf"
    subprocess.run(
        [sys.executable, str(PKG / "scripts" / "generate_urdf.py"), str(out)], check=True, capture_output=True
    )
    assert out.read_text() == URDF.read_text(), "run scripts/generate_urdf.py and commit urdf/drummer.urdf"


def test_check_urdf_accepts_it() -> None:
    result = subprocess.run(["check_urdf", str(URDF)], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "Successfully Parsed XML" in result.stdout


def test_joints_limits_and_links() -> None:
    robot = ET.parse(URDF).getroot()
    revolute = {j.get("name"): j for j in robot.iter("joint") if j.get("type") == "revolute"}
    assert set(revolute) == {f"{s}_{j}" for s in ("left", "right") for j in ARM} | {"head_pan"}
    for name, joint in revolute.items():
        limit = joint.find("limit")
        assert float(limit.get("lower")) < float(limit.get("upper")), name
        assert float(limit.get("velocity")) > 0 and float(limit.get("effort")) > 0, name
    # Baxter's wrist joints are the fast ones.
    assert float(revolute["right_w1"].find("limit").get("velocity")) == 4.0
    assert float(revolute["left_s0"].find("limit").get("velocity")) == 1.5
    links = {link.get("name"): link for link in robot.iter("link")}
    for required in (
        "pedestal",
        "torso",
        "head",
        "head_camera",
        "head_camera_optical",
        "left_stick_tip",
        "right_stick_tip",
    ):
        assert required in links
    for name, link in links.items():
        inertial = link.find("inertial")
        if inertial is not None:
            assert float(inertial.find("mass").get("value")) > 0, name
