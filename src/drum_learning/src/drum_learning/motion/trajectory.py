"""Generated joint angles (one row per camera frame) into a trajectory the simulator accepts and can follow.

    limits = kinematics.Description.find(ARM_JOINTS).limits
    traj = make_trajectory(plan.time_from_start_s, plan.positions, limits, TrajectoryOptions(shift_s=0.04))
    msg = to_joint_trajectory_msg(traj)      # trajectory_msgs/JointTrajectory, header.stamp 0 = now

The steps, in order: move the motion `shift_s` earlier (the network's lag: a causal LSTM hears a hit only
after the stroke that made it); smooth it (Gaussian, `smoothing_s`); resample it at `rate_hz` (a cubic spline,
none when it comes at that rate); blend it in from
the ready pose (and back to it at the end) with a smoothstep; keep it `margin_rad` inside the position limits;
then bound velocity and acceleration (a forward and a backward limiter averaged, so no lag, then one forward
pass from rest at the ready pose that guarantees the bounds; each limiter brakes in time for a position limit
and closes a gap to its target no faster than it can stop there, so an infeasible input does not ring).
Velocities and accelerations per point are the central differences of the positions, as the
simulator's quintic Hermite interpolation wants them.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .kinematics import JointLimits


@dataclass
class TrajectoryOptions:
    shift_s: float = 0.0  # the motion is played this much earlier than it was generated (may be < 0)
    smoothing_s: float = 0.02  # standard deviation of the Gaussian smoothing in time; 0: none
    rate_hz: float = 100.0  # points per second
    blend_s: float = 0.3  # from the ready pose into the motion, and back at the end
    margin_rad: float = 0.01  # kept inside each position limit
    limit_factor: float = 0.95  # share of the velocity and acceleration limits used


@dataclass
class Trajectory:
    joint_names: tuple[str, ...]
    time_from_start_s: np.ndarray  # (P,) strictly increasing, from 0
    positions: np.ndarray  # (P, J) rad
    velocities: np.ndarray  # (P, J) rad/s
    accelerations: np.ndarray  # (P, J) rad/s^2

    @property
    def duration_s(self) -> float:
        return float(self.time_from_start_s[-1])


def gaussian_smooth(x: np.ndarray, sigma_samples: float) -> np.ndarray:
    """Along axis 0, edges held (the signal continues at its end values)."""
    if sigma_samples <= 0:
        return x.copy()
    radius = int(np.ceil(4 * sigma_samples))
    k = np.exp(-0.5 * (np.arange(-radius, radius + 1) / sigma_samples) ** 2)
    k /= k.sum()
    padded = np.concatenate([np.repeat(x[:1], radius, 0), x, np.repeat(x[-1:], radius, 0)])
    return np.stack([np.convolve(padded[:, j], k, mode="valid") for j in range(x.shape[1])], axis=1)


def smoothstep(u: np.ndarray) -> np.ndarray:
    """0 to 1 with zero first and second derivatives at both ends (quintic)."""
    u = np.clip(u, 0.0, 1.0)
    return u**3 * (10 - 15 * u + 6 * u**2)


def braking_step(room: np.ndarray, dv: np.ndarray) -> np.ndarray:
    """The largest step towards a bound `room` away that can still stop before it with step changes of dv:
    s + (s - dv) + ... ~ s^2 / (2 dv) + s / 2 <= room."""
    room = np.maximum(room, 0.0)
    return dv * (-0.5 + np.sqrt(0.25 + 2.0 * room / dv))


def limit_forward(
    x: np.ndarray,
    dt: float,
    v_max: np.ndarray,
    a_max: np.ndarray,
    y0: np.ndarray | None = None,
    v0: np.ndarray | None = None,
    lower: np.ndarray | None = None,
    upper: np.ndarray | None = None,
) -> np.ndarray:
    """Follows x (P, J) as closely as each step allows: |step| <= v_max dt, |change of step| <= a_max dt^2, and
    (with lower/upper) never so fast towards a bound that it could not stop before it. Starts at y0 (default
    x[0]) moving at v0 (default 0). Where it has fallen behind, it closes the gap no faster than it can brake
    to the target's own pace by the time it gets there, so it never overshoots and rings; a target within the
    bounds that it has caught up with is followed exactly. Always within the rate bounds; lags behind fast
    changes."""
    y = np.empty_like(x)
    y[0] = x[0] if y0 is None else y0
    step = np.zeros(x.shape[1]) if v0 is None else v0 * dt
    dv, vm = a_max * dt * dt, v_max * dt
    bounded = lower is not None and upper is not None
    for k in range(1, x.shape[0]):
        lo, hi = np.maximum(step - dv, -vm), np.minimum(step + dv, vm)
        if bounded:
            hi = np.maximum(np.minimum(hi, braking_step(upper - y[k - 1], dv)), lo)
            lo = np.minimum(np.maximum(lo, -braking_step(y[k - 1] - lower, dv)), hi)
        gap = x[k] - y[k - 1]
        pace = x[k] - x[k - 1]
        closing = gap - pace  # what is left to close once the step has kept the target's pace
        wanted = pace + np.sign(closing) * np.minimum(np.abs(closing), braking_step(np.abs(closing), dv))
        step = np.clip(wanted, lo, hi)
        y[k] = y[k - 1] + step
    return y


def limit_rates(
    x: np.ndarray,
    dt: float,
    v_max: np.ndarray,
    a_max: np.ndarray,
    start: np.ndarray,
    lower: np.ndarray | None = None,
    upper: np.ndarray | None = None,
) -> np.ndarray:
    """x within the velocity and acceleration bounds (and the position bounds), starting at rest at `start`: the
    mean of a forward and a backward limiter (each feasible, so is their mean: the bounds are convex), then a
    forward pass from rest."""
    forward = limit_forward(x, dt, v_max, a_max, lower=lower, upper=upper)
    backward = limit_forward(x[::-1], dt, v_max, a_max, lower=lower, upper=upper)[::-1]
    return limit_forward(0.5 * (forward + backward), dt, v_max, a_max, y0=start, lower=lower, upper=upper)


def derivatives(t: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    if len(t) < 2:
        return np.zeros_like(q), np.zeros_like(q)
    v = np.gradient(q, t, axis=0)
    return v, np.gradient(v, t, axis=0)


def resample(grid: np.ndarray, t: np.ndarray, q: np.ndarray) -> np.ndarray:
    """q (N, J) at times t onto grid: unchanged where t is the grid, else a cubic spline with zero end slopes
    (linear interpolation would put a corner, an acceleration spike, at every input frame); outside t the first
    and last poses are held."""
    if t.size == grid.size and np.allclose(t, grid, atol=1e-9):
        return q.copy()
    if t.size < 4:
        return np.stack([np.interp(grid, t, q[:, j]) for j in range(q.shape[1])], axis=1)
    from scipy.interpolate import CubicSpline

    return CubicSpline(t, q, axis=0, bc_type="clamped")(np.clip(grid, t[0], t[-1]))


def make_trajectory(
    time_s: np.ndarray,
    positions: np.ndarray,
    limits: JointLimits,
    options: TrajectoryOptions | None = None,
    joint_names: Sequence[str] | None = None,
) -> Trajectory:
    """A trajectory for the simulator from joint angles `positions` (N, J) at times `time_s` (N,) from the start
    of the desired audio. joint_names (default limits.names) name the columns; the result has limits' joints.
    options: the conversion's (default TrajectoryOptions())."""
    options = options or TrajectoryOptions()
    names = tuple(joint_names) if joint_names is not None else limits.names
    lim = limits.subset(names)
    t = np.asarray(time_s, dtype=np.float64) - options.shift_s
    q = np.asarray(positions, dtype=np.float64)
    if q.ndim != 2 or q.shape != (t.size, len(names)):
        raise ValueError(f"positions of shape {q.shape} for {t.size} times and {len(names)} joints")
    if t.size < 2 or (np.diff(t) <= 0).any():
        raise ValueError("the generated motion needs at least 2 frames at increasing times")
    if not np.isfinite(q).all():
        raise ValueError("the generated motion has non-finite joint angles")
    dt = 1.0 / options.rate_hz
    end = float(t[-1])
    grid = np.arange(0.0, end + 0.5 * dt, dt)
    frame_dt = float(np.median(np.diff(t)))
    q = gaussian_smooth(q, options.smoothing_s / frame_dt)
    q = resample(grid, t, q)
    if options.blend_s > 0:
        w_in = smoothstep(grid / options.blend_s)
        w_out = smoothstep((grid[-1] - grid) / options.blend_s)
        w = np.minimum(w_in, w_out)[:, None]
        q = lim.ready + w * (q - lim.ready)
    lo, hi = lim.lower + options.margin_rad, lim.upper - options.margin_rad
    q = np.clip(q, lo, hi)
    q = limit_rates(
        q,
        dt,
        options.limit_factor * lim.velocity,
        options.limit_factor * lim.acceleration,
        lim.ready,
        lower=lo,
        upper=hi,
    )  # within the margin: the braking is exact only to a step
    v, a = derivatives(grid, q)
    v[0], a[0] = 0.0, 0.0  # it starts at rest (the limiter's first step is within a_max dt^2 of that)
    return Trajectory(names, grid, q, v, a)


def check_trajectory(traj: Trajectory, limits: JointLimits, tolerance: float = 1e-6) -> list:
    """What breaks the simulator's contract (empty when nothing does): limits, times, names, finite values,
    the start at rest at the ready pose. Velocities and accelerations are checked by finite differences."""
    lim = limits.subset(traj.joint_names)
    problems = []
    t, q = traj.time_from_start_s, traj.positions
    if len(set(traj.joint_names)) != len(traj.joint_names):
        problems.append("repeated joint names")
    if t[0] < 0 or (np.diff(t) <= 0).any():
        problems.append("times are negative or not strictly increasing")
    for name, arr in (("positions", q), ("velocities", traj.velocities), ("accelerations", traj.accelerations)):
        if not np.isfinite(arr).all():
            problems.append(f"non-finite {name}")
    if (q < lim.lower - tolerance).any() or (q > lim.upper + tolerance).any():
        problems.append("positions outside the joint limits")
    steps = np.diff(q, axis=0) / np.diff(t)[:, None]
    if (np.abs(steps) > lim.velocity * (1 + 1e-6) + tolerance).any():
        j = int(np.argmax((np.abs(steps) / lim.velocity).max(axis=0)))
        problems.append(f"{traj.joint_names[j]} moves faster than {lim.velocity[j]} rad/s")
    if len(t) > 2:
        acc = np.diff(steps, axis=0) / np.diff(t)[1:, None]
        if (np.abs(acc) > lim.acceleration * (1 + 1e-6) + tolerance).any():
            j = int(np.argmax((np.abs(acc) / lim.acceleration).max(axis=0)))
            problems.append(f"{traj.joint_names[j]} accelerates faster than {lim.acceleration[j]} rad/s^2")
    if np.abs(q[0] - lim.ready).max() > 1e-6:
        problems.append("does not start at the ready pose")
    return problems


def to_joint_trajectory_msg(traj: Trajectory, stamp_s: float = 0.0) -> Any:
    """trajectory_msgs/JointTrajectory (genpy): header.stamp = absolute sim start time, 0 = now."""
    import rospy
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    msg = JointTrajectory(joint_names=list(traj.joint_names))
    msg.header.stamp = rospy.Time.from_sec(stamp_s)
    for k in range(len(traj.time_from_start_s)):
        ns = int(round(traj.time_from_start_s[k] * 1e9))
        msg.points.append(
            JointTrajectoryPoint(
                positions=traj.positions[k].tolist(),
                velocities=traj.velocities[k].tolist(),
                accelerations=traj.accelerations[k].tolist(),
                time_from_start=rospy.Duration(ns // 10**9, ns % 10**9),
            )
        )
    return msg


def trajectory_from_msg(msg: Any) -> Trajectory:
    """The inverse of to_joint_trajectory_msg (for tests and for logging what was sent)."""
    t = np.array([p.time_from_start.to_sec() for p in msg.points])
    return Trajectory(
        tuple(msg.joint_names),
        t,
        np.array([p.positions for p in msg.points]),
        np.array([p.velocities for p in msg.points]),
        np.array([p.accelerations for p in msg.points]),
    )
