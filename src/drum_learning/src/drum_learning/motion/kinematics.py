"""The drummer's kinematics and kit in numpy, from the same files the C++ nodes read (ROS-free, no KDL).

    robot = Robot.from_urdf(path)                     # the URDF's joints: origins, axes, limits
    tips = robot.stick_tips(joints, joint_names)      # (N, 2, 3) left and right stick tips in `base`, metres
    kit = load_kit(path)                              # drums: centre, orientation, radius, stick
    heights = kit.tip_heights(tips)                   # (N, D) tip above each drum's playing surface

Used by the closed loop to turn generated joint angles into the strikes they imply, and by the trajectory
conversion for the joint limits. Forward kinematics is vectorised over frames: (N, 4, 4) products per joint.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

STICK_TIPS = {"left": "left_stick_tip", "right": "right_stick_tip"}


class DescriptionError(ValueError):
    """A URDF, kit or limits file that cannot be used; the message names the file."""


@dataclass(frozen=True)
class Joint:
    name: str
    kind: str  # revolute | continuous | prismatic | fixed
    parent: str
    child: str
    origin: np.ndarray  # (4, 4) parent link -> joint frame
    axis: np.ndarray  # (3,) unit axis in the joint frame
    lower: float = -math.inf
    upper: float = math.inf
    velocity: float = math.inf  # rad/s


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """URDF's fixed-axis roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr, cp, sp, cy, sy = (
        math.cos(roll),
        math.sin(roll),
        math.cos(pitch),
        math.sin(pitch),
        math.cos(yaw),
        math.sin(yaw),
    )
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def transform(xyz: Sequence[float], rpy: Sequence[float]) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = rpy_matrix(*rpy)
    t[:3, 3] = xyz
    return t


def axis_rotations(axis: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """(N, 4, 4) rotations by each angle about a unit axis (Rodrigues)."""
    x, y, z = axis
    k = np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]])
    s, c = np.sin(angles)[:, None, None], np.cos(angles)[:, None, None]
    out = np.tile(np.eye(4), (angles.size, 1, 1))
    out[:, :3, :3] = np.eye(3) + s * k + (1 - c) * (k @ k)
    return out


def _floats(text: str | None, n: int, where: str) -> list[float]:
    if text is None:
        return [0.0] * n
    values = [float(v) for v in text.split()]
    if len(values) != n:
        raise DescriptionError(f"{where}: expected {n} numbers, got {text!r}")
    return values


@dataclass
class Robot:
    source: str
    joints: dict[str, Joint]  # by name
    by_child: dict[str, Joint]  # the joint whose child is each link

    @classmethod
    def from_urdf(cls, path: Path | str) -> Robot:
        path = Path(path)
        try:
            text = path.read_text()
        except OSError as err:
            raise DescriptionError(f"{path}: cannot read the URDF ({err.strerror})") from None
        return cls.from_urdf_text(text, str(path))

    @classmethod
    def from_urdf_text(cls, text: str, source: str = "robot_description") -> Robot:
        """From URDF XML text (e.g. the robot_description parameter); `source` names it in errors."""
        path = source
        try:
            root = ET.fromstring(text)
        except ET.ParseError as err:
            raise DescriptionError(f"{path}: cannot read the URDF ({err})") from None
        joints: dict[str, Joint] = {}
        for j in root.iter("joint"):
            name, where = j.get("name", ""), f"{path}: joint {j.get('name')!r}"
            origin = j.find("origin")
            xyz = _floats(origin.get("xyz") if origin is not None else None, 3, where)
            rpy = _floats(origin.get("rpy") if origin is not None else None, 3, where)
            axis_el = j.find("axis")
            axis = np.array(_floats(axis_el.get("xyz") if axis_el is not None else "1 0 0", 3, where))
            limit = j.find("limit")
            lim = {k: float(limit.get(k)) for k in ("lower", "upper", "velocity") if limit is not None and limit.get(k)}
            parent, child = j.find("parent"), j.find("child")
            if parent is None or child is None:
                raise DescriptionError(f"{where}: no parent or child link")
            joints[name] = Joint(
                name,
                j.get("type", "fixed"),
                parent.get("link", ""),
                child.get("link", ""),
                transform(xyz, rpy),
                axis / (np.linalg.norm(axis) or 1.0),
                lim.get("lower", -math.inf),
                lim.get("upper", math.inf),
                lim.get("velocity", math.inf),
            )
        if not joints:
            raise DescriptionError(f"{path}: no joints")
        return cls(str(path), joints, {j.child: j for j in joints.values()})

    def chain(self, tip_link: str) -> list[Joint]:
        """The joints from the root link to tip_link, root first."""
        out: list[Joint] = []
        link = tip_link
        while link in self.by_child:
            joint = self.by_child[link]
            out.append(joint)
            link = joint.parent
        if not out:
            raise DescriptionError(f"{self.source}: no link {tip_link!r}")
        return out[::-1]

    def link_poses(self, tip_link: str, joints: np.ndarray, joint_names: Sequence[str]) -> np.ndarray:
        """(N, 4, 4) pose of tip_link in the root link for each row of joints (N, J) rad."""
        joints = np.atleast_2d(np.asarray(joints, dtype=np.float64))
        column = {n: i for i, n in enumerate(joint_names)}
        pose = np.tile(np.eye(4), (joints.shape[0], 1, 1))
        for joint in self.chain(tip_link):
            pose = pose @ joint.origin
            if joint.kind in ("revolute", "continuous"):
                if joint.name not in column:
                    raise DescriptionError(f"{self.source}: joint {joint.name} moves {tip_link} but is not given")
                pose = pose @ axis_rotations(joint.axis, joints[:, column[joint.name]])
            elif joint.kind == "prismatic":
                raise DescriptionError(f"{self.source}: prismatic joint {joint.name} is not supported")
        return pose

    def stick_tips(self, joints: np.ndarray, joint_names: Sequence[str]) -> np.ndarray:
        """(N, 2, 3): the left and right stick tips in the root link (`base`), metres."""
        return np.stack(
            [self.link_poses(STICK_TIPS[s], joints, joint_names)[:, :3, 3] for s in ("left", "right")], axis=1
        )

    def limits(self, joint_names: Sequence[str]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(lower, upper, max velocity) per named joint."""
        missing = [n for n in joint_names if n not in self.joints]
        if missing:
            raise DescriptionError(f"{self.source}: no joint(s) {missing}")
        js = [self.joints[n] for n in joint_names]
        return (np.array([j.lower for j in js]), np.array([j.upper for j in js]), np.array([j.velocity for j in js]))


# ---------------------------------------------------------------- the kit


@dataclass(frozen=True)
class Drum:
    code: str
    stick: str  # left | right
    centre: np.ndarray  # (3,) playing-surface centre in `base`
    rotation: np.ndarray  # (3, 3) drum frame -> base; the surface normal is its z axis
    radius: float


@dataclass
class Kit:
    source: str
    drums: list[Drum]

    @property
    def codes(self) -> tuple[str, ...]:
        return tuple(d.code for d in self.drums)

    def drum(self, code: str) -> Drum:
        for d in self.drums:
            if d.code == code:
                return d
        raise KeyError(f"{self.source}: no drum {code!r}")

    def in_drum_frames(self, tips: np.ndarray) -> np.ndarray:
        """(N, D, 3): each drum's own stick tip (N, 2, 3 in base) in that drum's frame."""
        out = np.empty((tips.shape[0], len(self.drums), 3))
        for i, d in enumerate(self.drums):
            p = tips[:, 0 if d.stick == "left" else 1]
            out[:, i] = (p - d.centre) @ d.rotation  # R^T (p - c), row vectors
        return out

    def tip_heights(self, tips: np.ndarray) -> np.ndarray:
        """(N, D): height of each drum's stick tip above its playing surface, metres (negative: through it)."""
        return self.in_drum_frames(tips)[..., 2]

    def tip_radial(self, tips: np.ndarray) -> np.ndarray:
        """(N, D): distance of the tip from each drum's axis, metres."""
        return np.linalg.norm(self.in_drum_frames(tips)[..., :2], axis=-1)


def load_kit(path: Path | str) -> Kit:
    path = Path(path)
    try:
        tree = yaml.safe_load(path.read_text()) or {}
    except (OSError, yaml.YAMLError) as err:
        raise DescriptionError(f"{path}: cannot read the kit ({err})") from None
    drums = []
    for i, d in enumerate(tree.get("drums") or []):
        try:
            drums.append(
                Drum(
                    str(d["code"]),
                    str(d["stick"]),
                    np.array(d["position"], dtype=np.float64),
                    rpy_matrix(*[float(v) for v in d.get("rpy", (0.0, 0.0, 0.0))]),
                    float(d["radius"]),
                )
            )
        except (KeyError, TypeError, ValueError) as err:
            raise DescriptionError(f"{path}: drum {i + 1}: {err!r}") from None
    if not drums:
        raise DescriptionError(f"{path}: no drums")
    bad = [d.code for d in drums if d.stick not in STICK_TIPS]
    if bad:
        raise DescriptionError(f"{path}: drum(s) {bad} have a stick that is not left or right")
    return Kit(str(path), drums)


# ---------------------------------------------------------------- limits and the ready pose


@dataclass
class JointLimits:
    names: tuple[str, ...]
    lower: np.ndarray  # rad
    upper: np.ndarray
    velocity: np.ndarray  # rad/s
    acceleration: np.ndarray  # rad/s^2
    ready: np.ndarray  # the ready pose, rad

    def subset(self, names: Sequence[str]) -> JointLimits:
        idx = [self.names.index(n) for n in names]
        return JointLimits(
            tuple(names), self.lower[idx], self.upper[idx], self.velocity[idx], self.acceleration[idx], self.ready[idx]
        )


def load_joint_limits(
    urdf: Path | str, joint_limits_yaml: Path | str, ready_pose_yaml: Path | str, names: Sequence[str]
) -> JointLimits:
    """Position and velocity limits from the URDF, accelerations from joint_limits.yaml (MoveIt layout), and the
    ready pose from ready_pose.yaml, for the named joints."""
    try:
        acc_tree = (yaml.safe_load(Path(joint_limits_yaml).read_text()) or {}).get("joint_limits", {})
        ready_tree = yaml.safe_load(Path(ready_pose_yaml).read_text()) or {}
    except (OSError, yaml.YAMLError) as err:
        raise DescriptionError(f"cannot read the limits ({err})") from None
    return joint_limits_from(Robot.from_urdf(urdf), acc_tree, ready_tree, names, str(ready_pose_yaml))


def joint_limits_from(
    robot: Robot, acc_tree: Mapping, ready_tree: Mapping, names: Sequence[str], ready_source: str = "ready_pose"
) -> JointLimits:
    """The limits of the named joints from a robot, a `joint_limits` mapping (MoveIt layout) and a ready pose
    mapping (joint -> rad): as loaded from the files, or from a running master's parameters."""
    lower, upper, velocity = robot.limits(names)
    missing = [n for n in names if n not in ready_tree]
    if missing:
        raise DescriptionError(f"{ready_source}: no ready angle for {missing}")
    acc = np.array(
        [
            float(acc_tree.get(n, {}).get("max_acceleration", math.inf))
            if acc_tree.get(n, {}).get("has_acceleration_limits", False)
            else math.inf
            for n in names
        ]
    )
    return JointLimits(tuple(names), lower, upper, velocity, acc, np.array([float(ready_tree[n]) for n in names]))


@dataclass
class Description:
    """The drummer and kit as the C++ nodes see them (drum_description's files)."""

    robot: Robot
    kit: Kit
    limits: JointLimits

    @classmethod
    def from_package(cls, root: Path | str, names: Sequence[str]) -> Description:
        root = Path(root)
        urdf = root / "urdf" / "drummer.urdf"
        return cls(
            Robot.from_urdf(urdf),
            load_kit(root / "config" / "kit.yaml"),
            load_joint_limits(urdf, root / "config" / "joint_limits.yaml", root / "config" / "ready_pose.yaml", names),
        )

    @classmethod
    def find(cls, names: Sequence[str]) -> Description:
        """drum_description from `rospack find`, or the source tree beside this package."""
        return cls.from_package(description_path(), names)


def description_path() -> Path:
    import subprocess

    try:
        found = subprocess.run(["rospack", "find", "drum_description"], capture_output=True, text=True, timeout=30)
        if found.returncode == 0 and found.stdout.strip():
            return Path(found.stdout.strip())
    except (OSError, subprocess.TimeoutExpired):
        pass
    here = Path(__file__).resolve()
    for parent in here.parents:
        candidate = parent / "drum_description"
        if (candidate / "urdf" / "drummer.urdf").is_file():
            return candidate
        candidate = parent / "src" / "drum_description"
        if (candidate / "urdf" / "drummer.urdf").is_file():
            return candidate
    raise DescriptionError("drum_description not found (rospack find drum_description, or the source tree)")


def ready_pose_map(limits: JointLimits) -> Mapping[str, float]:
    return dict(zip(limits.names, limits.ready.tolist()))
