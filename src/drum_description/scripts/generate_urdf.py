#!/usr/bin/env python3
"""Write urdf/drummer.urdf: a Baxter-like drummer built from Baxter's published kinematics.

The arm joint origins, axes, limits, masses and inertias are those of Rethink Robotics'
baxter_description (baxter_base.urdf.xacro); the meshes are replaced by simple cylinders and
boxes, and each electric gripper holds a 0.40 m drumstick. The file is generated so that the
left and right arms come from one table instead of two hand-kept copies.

    rosrun drum_description generate_urdf.py [OUT]     (default: urdf/drummer.urdf)
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from pathlib import Path

HALF_PI = math.pi / 2
Vec = tuple[float, float, float]

# The base frame sits where Baxter's does: on top of the pedestal, this far above the floor.
BASE_HEIGHT = 0.93

STICK_LENGTH = 0.40  # a 16-inch stick
STICK_RADIUS = 0.007
STICK_MASS = 0.05
STICK_BUTT = 0.07  # stick length behind the grip point
TIP_RADIUS = 0.009  # the bead at the tip
GRIP_OFFSET = 0.09  # grip point along the hand's z axis, between the finger pads

# Head camera: pitched down so that the kit fills the view (Baxter's own is pitched ~10 deg).
CAMERA_PITCH = 0.85


@dataclass(frozen=True)
class Inertial:
    mass: float
    com: Vec
    inertia: tuple[float, float, float, float, float, float]  # ixx ixy ixz iyy iyz izz


@dataclass(frozen=True)
class ArmJoint:
    suffix: str  # s0, s1, ...
    child: str  # link name without the side prefix
    xyz: Vec
    rpy: Vec
    lower: float
    upper: float
    velocity: float
    effort: float
    inertial: Inertial
    cylinder: tuple[float, float, float]  # length, radius, z offset of the collision cylinder


# Baxter's arm, joint by joint (baxter_description, baxter_base.urdf.xacro).
ARM: list[ArmJoint] = [
    ArmJoint(
        "s0",
        "upper_shoulder",
        (0.055695, 0, 0.011038),
        (0, 0, 0),
        -1.70167993878,
        1.70167993878,
        1.5,
        50.0,
        Inertial(
            5.70044,
            (0.01783, 0.00086, 0.19127),
            (0.04709102262, 0.00012787556, 0.00614870039, 0.03766976455, 0.00078086899, 0.03595988478),
        ),
        (0.2722, 0.06, 0.1361),
    ),
    ArmJoint(
        "s1",
        "lower_shoulder",
        (0.069, 0, 0.27035),
        (-HALF_PI, 0, 0),
        -2.147,
        1.047,
        1.5,
        50.0,
        Inertial(
            3.22698,
            (0.06845, 0.00269, -0.00529),
            (0.01175209419, -0.00030096398, 0.00207675762, 0.0278859752, -0.00018821993, 0.02078749298),
        ),
        (0.12, 0.06, 0.0),
    ),
    ArmJoint(
        "e0",
        "upper_elbow",
        (0.102, 0, 0),
        (HALF_PI, 0, HALF_PI),
        -3.05417993878,
        3.05417993878,
        1.5,
        50.0,
        Inertial(
            4.31272,
            (-0.00276, 0.00132, 0.18086),
            (0.02661733557, 0.00029270634, 0.00392189887, 0.02844355207, 0.0010838933, 0.01248008322),
        ),
        (0.273, 0.06, 0.1365),
    ),
    ArmJoint(
        "e1",
        "lower_elbow",
        (0.069, 0, 0.26242),
        (-HALF_PI, -HALF_PI, 0),
        -0.05,
        2.618,
        1.5,
        50.0,
        Inertial(
            2.07206,
            (0.02611, 0.00159, -0.01117),
            (0.00711582686, 0.00036036173, 0.0007459496, 0.01318227876, -0.00019663418, 0.00926852064),
        ),
        (0.10, 0.06, 0.0),
    ),
    ArmJoint(
        "w0",
        "upper_forearm",
        (0.10359, 0, 0),
        (HALF_PI, 0, HALF_PI),
        -3.059,
        3.059,
        4.0,
        15.0,
        Inertial(
            2.24665,
            (-0.00168, 0.0046, 0.13952),
            (0.01667742825, 0.00018403705, 0.00018657629, 0.01675457264, -0.00064732352, 0.0037463115),
        ),
        (0.272, 0.06, 0.136),
    ),
    ArmJoint(
        "w1",
        "lower_forearm",
        (0.01, 0, 0.2707),
        (-HALF_PI, -HALF_PI, 0),
        -1.57079632679,
        2.094,
        4.0,
        15.0,
        Inertial(
            1.60979,
            (0.06041, 0.00697, 0.006),
            (0.00387607152, -0.00044384784, -0.00021115038, 0.00700537914, 0.00015348067, 0.0055275524),
        ),
        (0.10, 0.06, 0.0),
    ),
    ArmJoint(
        "w2",
        "wrist",
        (0.115975, 0, 0),
        (HALF_PI, 0, HALF_PI),
        -3.059,
        3.059,
        4.0,
        15.0,
        Inertial(
            0.35093,
            (0.00198, 0.00125, 0.01855),
            (0.00025289155, 0.00000575311, -0.00000159345, 0.0002688601, -0.00000519818, 0.0003074118),
        ),
        (0.165, 0.06, 0.0),
    ),
]

ARM_MOUNT_XYZ = (0.024645, 0.219645, 0.118588)  # y mirrored for the right arm
ARM_MOUNT_YAW = 0.7854


def fmt(values) -> str:
    return " ".join(f"{v:.10g}" for v in values)


def origin(xyz: Vec = (0, 0, 0), rpy: Vec = (0, 0, 0)) -> str:
    return f'<origin xyz="{fmt(xyz)}" rpy="{fmt(rpy)}"/>'


def inertial_xml(i: Inertial) -> str:
    ixx, ixy, ixz, iyy, iyz, izz = i.inertia
    return (
        f'    <inertial>{origin(i.com)}<mass value="{i.mass:.10g}"/>'
        f'<inertia ixx="{ixx:.10g}" ixy="{ixy:.10g}" ixz="{ixz:.10g}" '
        f'iyy="{iyy:.10g}" iyz="{iyz:.10g}" izz="{izz:.10g}"/></inertial>\n'
    )


def shape_xml(geometry: str, at: str, material: str | None) -> str:
    """The same simple shape as visual and collision geometry."""
    mat = f'<material name="{material}"/>' if material else ""
    return (
        f"    <visual>{at}<geometry>{geometry}</geometry>{mat}</visual>\n"
        f"    <collision>{at}<geometry>{geometry}</geometry></collision>\n"
    )


def cylinder(length: float, radius: float) -> str:
    return f'<cylinder length="{length:.10g}" radius="{radius:.10g}"/>'


def box(size: Vec) -> str:
    return f'<box size="{fmt(size)}"/>'


def link(name: str, body: str = "") -> str:
    return f'  <link name="{name}">\n{body}  </link>\n' if body else f'  <link name="{name}"/>\n'


def fixed(name: str, parent: str, child: str, xyz: Vec = (0, 0, 0), rpy: Vec = (0, 0, 0)) -> str:
    return (
        f'  <joint name="{name}" type="fixed"><parent link="{parent}"/><child link="{child}"/>'
        f"{origin(xyz, rpy)}</joint>\n"
    )


def revolute(
    name: str, parent: str, child: str, xyz: Vec, rpy: Vec, lower: float, upper: float, velocity: float, effort: float
) -> str:
    return (
        f'  <joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
        f'{origin(xyz, rpy)}<axis xyz="0 0 1"/>'
        f'<limit lower="{lower:.12g}" upper="{upper:.12g}" velocity="{velocity:.10g}" effort="{effort:.10g}"/>'
        f'<dynamics damping="0.7" friction="0.0"/></joint>\n'
    )


def cylinder_inertia(mass: float, length: float, radius: float) -> tuple[float, float]:
    """(about the axis, about a diameter through the centre)."""
    return 0.5 * mass * radius**2, mass * (3 * radius**2 + length**2) / 12.0


def arm(side: str) -> str:
    sign = 1.0 if side == "left" else -1.0
    mx, my, mz = ARM_MOUNT_XYZ
    out = [
        link(f"{side}_arm_mount"),
        fixed(
            f"{side}_torso_arm_mount", "torso", f"{side}_arm_mount", (mx, sign * my, mz), (0, 0, sign * ARM_MOUNT_YAW)
        ),
    ]
    parent = f"{side}_arm_mount"
    for j in ARM:
        child = f"{side}_{j.child}"
        length, radius, z = j.cylinder
        body = inertial_xml(j.inertial) + shape_xml(cylinder(length, radius), origin((0, 0, z)), "arm_red")
        out.append(link(child, body))
        out.append(revolute(f"{side}_{j.suffix}", parent, child, j.xyz, j.rpy, j.lower, j.upper, j.velocity, j.effort))
        parent = child
    out.append(hand_and_stick(side))
    return "".join(out)


def hand_and_stick(side: str) -> str:
    hand = inertial_xml(
        Inertial(
            0.19125,
            (0.01093, 0.00042, -0.01532),
            (0.00017588, 0.00000147073, 0.0000243633, 0.00021166377, 0.00000172689, 0.00023745397),
        )
    ) + shape_xml(cylinder(0.0464, 0.04), origin((0, 0, -0.0232)), "gripper_grey")
    gripper = (
        inertial_xml(Inertial(0.30, (0, 0, 0.05), (6e-4, 0, 0, 5e-4, 0, 3e-4)))
        + shape_xml(box((0.05, 0.12, 0.04)), origin((0, 0, 0.02)), "gripper_grey")
        + shape_xml(box((0.015, 0.02, 0.10)), origin((0, 0.02, 0.09)), "gripper_grey")
        + shape_xml(box((0.015, 0.02, 0.10)), origin((0, -0.02, 0.09)), "gripper_grey")
    )
    axial, diametral = cylinder_inertia(STICK_MASS, STICK_LENGTH, STICK_RADIUS)
    centre = STICK_LENGTH / 2 - STICK_BUTT
    tip = STICK_LENGTH - STICK_BUTT
    stick = (
        f'    <inertial>{origin((centre, 0, 0))}<mass value="{STICK_MASS}"/>'
        f'<inertia ixx="{axial:.6g}" ixy="0" ixz="0" iyy="{diametral:.6g}" iyz="0" izz="{diametral:.6g}"/>'
        f"</inertial>\n"
        + shape_xml(cylinder(STICK_LENGTH, STICK_RADIUS), origin((centre, 0, 0), (0, HALF_PI, 0)), "stick_wood")
        + shape_xml(f'<sphere radius="{TIP_RADIUS}"/>', origin((tip, 0, 0)), "stick_wood")
    )
    return (
        link(f"{side}_hand", hand)
        + fixed(f"{side}_hand", f"{side}_wrist", f"{side}_hand", (0, 0, 0.11355))
        + link(f"{side}_gripper_base", gripper)
        + fixed(f"{side}_gripper_base", f"{side}_hand", f"{side}_gripper_base")
        # The stick lies across the fingers, along the hand's x axis; its frame has x toward the tip.
        + link(f"{side}_stick", stick)
        + fixed(f"{side}_stick_grip", f"{side}_gripper_base", f"{side}_stick", (0, 0, GRIP_OFFSET))
        + link(f"{side}_stick_tip")
        + fixed(f"{side}_stick_tip", f"{side}_stick", f"{side}_stick_tip", (tip, 0, 0))
    )


def body() -> str:
    pedestal_length = BASE_HEIGHT - 0.05
    pedestal = (
        inertial_xml(Inertial(60.0, (0, 0, -0.6), (5.0, 0, 0, 5.0, 0, 1.0)))
        + shape_xml(
            cylinder(pedestal_length, 0.12),
            origin((-0.05, 0, -BASE_HEIGHT + 0.05 + pedestal_length / 2)),
            "pedestal_black",
        )
        + shape_xml(box((0.7, 0.6, 0.05)), origin((-0.05, 0, -BASE_HEIGHT + 0.025)), "pedestal_black")
    )
    torso = inertial_xml(
        Inertial(35.336455, (0, 0, 0), (1.849155, -0.000354, -0.154188, 1.662671, 0.003292, 0.802239))
    ) + shape_xml(box((0.26, 0.30, 0.62)), origin((-0.09, 0, 0.26)), "torso_grey")
    head = inertial_xml(
        Inertial(0.547767, (0, 0, 0), (0.004641, 0.000159, 0.000242, 0.003295, -0.001324, 0.003415))
    ) + shape_xml(box((0.04, 0.24, 0.16)), origin((0.10, 0, 0.02), (0, -0.18, 0)), "screen_red")
    return (
        link("base")
        + link("pedestal", pedestal)
        + fixed("pedestal_fixed", "base", "pedestal")
        + link("torso", torso)
        + fixed("torso_t0", "base", "torso")
        + link("head", head)
        + revolute("head_pan", "torso", "head", (0.06, 0, 0.686), (0, 0, 0), -1.3963, 1.3963, 1.0, 10.0)
        + link("head_camera")
        + fixed("head_camera", "head", "head_camera", (0.12839, 0, 0.06368), (0, CAMERA_PITCH, 0))
        # REP 103 optical frame: z forward, x right, y down.
        + link("head_camera_optical")
        + fixed("head_camera_optical", "head_camera", "head_camera_optical", (0, 0, 0), (-HALF_PI, 0, -HALF_PI))
    )


MATERIALS = {
    "arm_red": (0.5, 0.1, 0.1),
    "gripper_grey": (0.35, 0.35, 0.38),
    "stick_wood": (0.85, 0.72, 0.50),
    "pedestal_black": (0.12, 0.12, 0.12),
    "torso_grey": (0.25, 0.25, 0.27),
    "screen_red": (0.6, 0.12, 0.12),
}


def urdf() -> str:
    materials = "".join(f'  <material name="{n}"><color rgba="{fmt(c)} 1"/></material>\n' for n, c in MATERIALS.items())
    return (
        '<?xml version="1.0"?>\n'
        "<!-- Generated by drum_description/scripts/generate_urdf.py; edit that, not this. -->\n"
        '<robot name="drummer">\n' + materials + body() + arm("left") + arm("right") + "</robot>\n"
    )


def main(argv: list[str]) -> int:
    out = Path(argv[1]) if len(argv) > 1 else Path(__file__).resolve().parent.parent / "urdf" / "drummer.urdf"
    tmp = out.with_suffix(".urdf.partial")
    tmp.write_text(urdf())
    tmp.replace(out)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
