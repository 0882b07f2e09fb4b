"""The committed configurations that tools generate are what those tools write today: config/primitives.yaml
and drum_description's config/ready_pose.yaml (make_primitives), so that a change to the URDF, the kit, the joint
limits or the primitives' code cannot leave a stale pose behind. (joint_limits.yaml: test_joint_limits;
stroke_limits.yaml: test_stroke_limits.)"""

import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from tool_paths import DESCRIPTION, PACKAGE, WORKSPACE

MAKE_PRIMITIVES = WORKSPACE / "devel" / "lib" / "drum_motion" / "make_primitives"
READY_POSE = DESCRIPTION / "config" / "ready_pose.yaml"


def test_primitives_and_ready_pose_regenerate_byte_identical(tmp_path: Path) -> None:
    assert MAKE_PRIMITIVES.exists(), f"{MAKE_PRIMITIVES} is not built"
    primitives, ready = tmp_path / "primitives.yaml", tmp_path / "ready_pose.yaml"
    done = subprocess.run(
        [str(MAKE_PRIMITIVES), "--out", str(primitives), "--ready-out", str(ready)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    assert primitives.read_text() == (PACKAGE / "config" / "primitives.yaml").read_text(), (
        "config/primitives.yaml is stale: rosrun drum_motion make_primitives --ready-out ..."
    )
    assert ready.read_text() == READY_POSE.read_text(), (
        "drum_description/config/ready_pose.yaml is stale: rosrun drum_motion make_primitives --ready-out FILE"
    )
