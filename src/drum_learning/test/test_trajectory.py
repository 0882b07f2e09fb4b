"""motion.kinematics and motion.trajectory: FK of the real URDF and kit, and generated joint angles into a
trajectory that keeps the simulator's contract (limits, strictly increasing times, joint names, the start at rest at
the ready pose)."""

import subprocess
from pathlib import Path

import numpy as np
import pytest
import yaml

from drum_learning.io.bagreader import ARM_JOINTS
from drum_learning.motion import trajectory as T
from drum_learning.motion.kinematics import Description, DescriptionError, JointLimits, Robot, rpy_matrix


@pytest.fixture(scope="module")
def desc() -> Description:
    return Description.find(ARM_JOINTS)


def test_ready_pose_holds_each_tip_15cm_above_the_middle_of_its_drums(desc: Description) -> None:
    tips = desc.robot.stick_tips(desc.limits.ready[None], ARM_JOINTS)[0]
    for i, side in enumerate(("left", "right")):
        middle = np.mean([d.centre for d in desc.kit.drums if d.stick == side], axis=0)
        np.testing.assert_allclose(
            tips[i], middle + [0, 0, 0.15], atol=1.2e-2
        )  # make_primitives places it to within a tip radius


def test_rpy_is_urdf_fixed_axis_order() -> None:
    r = rpy_matrix(0.3, -0.2, 1.1)
    rx = np.array([[1, 0, 0], [0, np.cos(0.3), -np.sin(0.3)], [0, np.sin(0.3), np.cos(0.3)]])
    ry = np.array([[np.cos(-0.2), 0, np.sin(-0.2)], [0, 1, 0], [-np.sin(-0.2), 0, np.cos(-0.2)]])
    rz = np.array([[np.cos(1.1), -np.sin(1.1), 0], [np.sin(1.1), np.cos(1.1), 0], [0, 0, 1]])
    np.testing.assert_allclose(r, rz @ ry @ rx, atol=1e-12)


def test_limits_come_from_the_urdf_and_yaml(desc: Description) -> None:
    lim = desc.limits
    assert lim.names == ARM_JOINTS
    i = ARM_JOINTS.index("left_e1")
    package = Path(
        subprocess.run(
            ["rospack", "find", "drum_description"], check=True, capture_output=True, text=True
        ).stdout.strip()
    )
    yaml_limits = yaml.safe_load((package / "config" / "joint_limits.yaml").read_text())["joint_limits"]
    assert (lim.lower[i], lim.upper[i], lim.velocity[i]) == (-0.05, 2.618, 1.5)
    assert lim.acceleration[i] == yaml_limits["left_e1"]["max_acceleration"]
    w1 = ARM_JOINTS.index("right_w1")
    assert lim.velocity[w1] == 4.0 and lim.acceleration[w1] == yaml_limits["right_w1"]["max_acceleration"]


def test_a_broken_urdf_is_named(tmp_path) -> None:
    (tmp_path / "bad.urdf").write_text("<robot><joint")
    with pytest.raises(DescriptionError, match="bad.urdf"):
        Robot.from_urdf(tmp_path / "bad.urdf")


def generated(desc: Description, seconds: float = 3.0, amplitude: float = 0.4, noise: float = 0.05, seed: int = 0):
    """A noisy, too-fast motion around the ready pose, some of it past the joint limits: what a network may give."""
    rng = np.random.default_rng(seed)
    t = np.arange(int(seconds * 50)) / 50
    q = desc.limits.ready + amplitude * np.sin(2 * np.pi * 2.5 * t)[:, None] + noise * rng.standard_normal((t.size, 14))
    q[60:70, ARM_JOINTS.index("left_e1")] = -0.5  # below its lower limit of -0.05
    return t, q


def test_trajectory_keeps_the_simulators_contract(desc: Description) -> None:
    t, q = generated(desc)
    traj = T.make_trajectory(t, q, desc.limits, T.TrajectoryOptions(shift_s=0.04))
    assert T.check_trajectory(traj, desc.limits) == []
    assert traj.joint_names == ARM_JOINTS
    assert traj.time_from_start_s[0] == 0.0 and (np.diff(traj.time_from_start_s) > 0).all()
    assert traj.duration_s == pytest.approx(t[-1] - 0.04, abs=0.011)
    np.testing.assert_allclose(traj.positions[0], desc.limits.ready)
    np.testing.assert_allclose(traj.velocities[0], 0.0, atol=1e-9)
    assert (traj.positions >= desc.limits.lower).all() and (traj.positions <= desc.limits.upper).all()


def test_a_feasible_motion_is_kept_and_shifted(desc: Description) -> None:
    t = np.arange(150) / 50
    bump = 0.2 * np.exp(-0.5 * ((t - 1.5) / 0.3) ** 2)  # slow enough for every joint (2.2 rad/s^2)
    q = desc.limits.ready + bump[:, None]
    traj = T.make_trajectory(t, q, desc.limits, T.TrajectoryOptions(shift_s=0.1, smoothing_s=0.0))
    assert T.check_trajectory(traj, desc.limits) == []
    peak = traj.time_from_start_s[np.argmax(traj.positions[:, 0])]
    assert peak == pytest.approx(1.4, abs=0.011)  # 0.1 s earlier
    expected = desc.limits.ready[0] + 0.2 * np.exp(-0.5 * ((traj.time_from_start_s + 0.1 - 1.5) / 0.3) ** 2)
    assert np.abs(traj.positions[:, 0] - expected).max() < 0.01


def test_columns_in_another_order_are_named(desc: Description) -> None:
    t, q = generated(desc, amplitude=0.0, noise=0.0)
    names = ARM_JOINTS[7:] + ARM_JOINTS[:7]
    traj = T.make_trajectory(t, np.concatenate([q[:, 7:], q[:, :7]], axis=1), desc.limits, joint_names=names)
    assert traj.joint_names == names
    np.testing.assert_allclose(traj.positions[0], desc.limits.subset(names).ready)


def test_bad_input_is_refused(desc: Description) -> None:
    t, q = generated(desc)
    with pytest.raises(ValueError, match="increasing"):
        T.make_trajectory(t[::-1], q, desc.limits)
    q[3, 2] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        T.make_trajectory(t, q, desc.limits)
    with pytest.raises(ValueError, match="shape"):
        T.make_trajectory(t, q[:, :5], desc.limits)


def test_check_trajectory_finds_what_is_wrong(desc: Description) -> None:
    lim: JointLimits = desc.limits
    t = np.arange(5) * 0.01
    q = np.tile(lim.ready, (5, 1))
    q[2:, 0] += 0.1  # a 10 rad/s jump
    v, a = T.derivatives(t, q)
    problems = T.check_trajectory(T.Trajectory(ARM_JOINTS, t, q, v, a), lim)
    assert any("faster than 1.5 rad/s" in p for p in problems)


def test_message_round_trip(desc: Description) -> None:
    pytest.importorskip("trajectory_msgs")
    t, q = generated(desc)
    traj = T.make_trajectory(t, q, desc.limits)
    msg = T.to_joint_trajectory_msg(traj)
    assert msg.header.stamp.to_sec() == 0.0 and list(msg.joint_names) == list(ARM_JOINTS)
    assert len(msg.points[5].positions) == len(msg.points[5].velocities) == len(msg.points[5].accelerations) == 14
    back = T.trajectory_from_msg(msg)
    np.testing.assert_allclose(back.time_from_start_s, traj.time_from_start_s, atol=1e-9)
    np.testing.assert_allclose(back.positions, traj.positions)


def test_the_conversion_passes_a_feasible_motion_at_its_rate_unchanged(desc: Description) -> None:
    from drum_learning.evaluation.closed_loop import CONVERSION

    t = np.arange(0, 3.0, 1.0 / CONVERSION.rate_hz)
    w1 = ARM_JOINTS.index("right_w1")
    q = np.tile(desc.limits.ready, (t.size, 1))
    # strokes of the right wrist at 4 per second, from rest: within its velocity and acceleration limits
    q[:, w1] += 0.08 * np.sin(np.pi * 4 * t) ** 2 * np.minimum(t / 0.5, 1.0) ** 3
    traj = T.make_trajectory(t, q, desc.limits, CONVERSION)
    assert T.check_trajectory(traj, desc.limits) == []
    assert np.abs(traj.positions - q).max() < 1e-9


def test_an_infeasible_bump_is_followed_without_ringing(desc: Description) -> None:
    """A 0.1 rad step up and back on right_s1, far faster than its acceleration limit allows: the limiter lags, but
    overshoots neither the bump nor the rest pose by more than 1% of the bump, and is back on the input, at rest,
    soon after it (the clipping limiter it replaced rang at +-0.3 rad for the whole trial)."""
    t = np.arange(0, 6.0, 0.01)
    s1 = ARM_JOINTS.index("right_s1")
    q = np.tile(desc.limits.ready, (t.size, 1))
    q[(t > 1.0) & (t < 1.3), s1] += 0.1
    traj = T.make_trajectory(t, q, desc.limits, T.TrajectoryOptions(smoothing_s=0.0, blend_s=0.0))
    y = traj.positions[:, s1] - desc.limits.ready[s1]
    assert y.max() <= 0.1 + 1e-3 and y.min() >= -1e-3
    settled = traj.time_from_start_s > 2.5
    assert np.abs(y[settled]).max() < 1e-9
