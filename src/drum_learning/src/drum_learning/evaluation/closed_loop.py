"""The closed loop: desired audio (or video) -> the network -> a motion -> the simulator -> hits -> a score.

For a tab, its desired audio is `rosrun drum_audio synth_score TAB OUT.wav --noise 0` (sim time 0 = the trial
start) and its reference beats `rosrun drum_motion drum_tab beats TAB` (times from the trial start). A motion
comes from one of the methods below; the simulator plays it (DrumWorker.play_trajectory for joint angles,
DrumWorker.play for a tab) and its hits, taken relative to TrialDone.start, are scored by metrics.score_onsets.

Methods (`METHODS`):
- network:    the joint angles the network generates, smoothed, shifted earlier by its lag (estimated on
              training trials) and kept inside the joint limits (motion.trajectory.make_trajectory);
- retrieval:  the recorded joint angles of the training windows nearest in the learned space (mean LSTM output
              of the same input modality), overlap-added;
- planner_tactile:    "the planner as a decoder": beats read off the network's tactile output (contact per drum,
              impact speed), written as a tab that the KDL planner plays;
- planner_kinematics: the same with beats read off the stick-tip heights that the generated joints imply (FK);
- stroke_library: the beats read off the network's tactile output (as planner_tactile) played by the stroke library
              learned from the training recordings (motion.stroke_library), not by the planner.
The decoders' thresholds and time offsets are calibrated on training trials (no simulator needed).

By role (evaluate reports them side by side, never as a "best of"): LEARNED_METHODS make the motion with models
learned from the recorded bags only (nothing of drum_motion runs; their motion reaches the simulator through
CONVERSION or, for the paper's network, the same steps with its lag and smoothing); PERCEPTION_PLANNER methods
give the network's decoded beats to drum_motion's planner.

The parts it is made of sit beside it in evaluation: beats, tabs and the workspace tools (tabs), the decoders and
their calibration (decoders), retrieval (retrieval) and the simulator's worker pool (sim_pool).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..config import FeatureConfig
from ..data.trials import Trial
from ..io.bagreader import NS
from ..motion.kinematics import Description, JointLimits
from ..motion.trajectory import Trajectory, TrajectoryOptions, make_trajectory
from ..nets import inference
from . import metrics
from .decoders import DecoderParams, beats_from_tactile
from .tabs import Beats

METHODS = ("network", "retrieval", "stroke_library", "planner_tactile", "planner_kinematics")
LEARNED_METHODS = ("network", "retrieval", "stroke_library")
PERCEPTION_PLANNER = ("planner_tactile", "planner_kinematics")
# The fixed conversion of a learned motion (joint angles every 5 ms from the trial start) into the simulator's
# JointTrajectory: no smoothing, no resampling, no blend (the limiter starts at rest at the ready pose anyway),
# 10 mrad inside the position limits, the velocity and acceleration limits enforced by the braking limiter of
# motion.trajectory.limit_rates. A recorded command passes unchanged (conversion_replay measures it in the
# simulator).
CONVERSION = TrajectoryOptions(smoothing_s=0.0, rate_hz=200.0, blend_s=0.0, limit_factor=1.0)


# ---------------------------------------------------------------- motions from the network


@dataclass
class Query:
    """What the network is given for one trial: one modality, in physical units, at frame times from its start."""

    name: str  # the tab
    modality: str  # audio | image
    signal: np.ndarray  # (N, M, C) log-mel dB, or (N, S, S, 3) uint8
    time_s: np.ndarray  # (N,)
    duration_s: float  # the trial to play: at least the tab's length


def noise_floor_rms(trials: Sequence[Trial], quantile: float = 0.1) -> float:
    """The background noise of recorded trials: the median over trials of the RMS of their quietest frames
    (drum_synth mixes white noise under the drums; synth_score --noise 0 renders none)."""
    levels = []
    for t in trials:
        rms = [float(np.sqrt(np.mean(t.audio_of_frame(k) ** 2))) for k in range(t.n_frames) if t.audio_of_frame(k).size]
        if rms:
            levels.append(float(np.quantile(rms, quantile)))
    return float(np.median(levels)) if levels else 0.0


def with_noise_floor(samples: np.ndarray, rms: float, seed: int = 0) -> np.ndarray:
    """White noise of the training recordings' level under noise-free desired audio, so that the network hears
    what it was trained on between the hits (its log-mel input would be far below anything seen otherwise)."""
    if rms <= 0:
        return samples
    noise = np.random.default_rng(seed).standard_normal(samples.size).astype(np.float32) * np.float32(rms)
    return np.clip(samples + noise, -1.0, 1.0).astype(np.float32)


def query_from_audio(
    name: str,
    samples: np.ndarray,
    rate: int,
    features: FeatureConfig,
    duration_s: float,
    noise_rms: float = 0.0,
    seed: int = 0,
) -> Query:
    """Frames of desired audio from sample 0 (the trial start), as `features` cut them (a network's), with the
    training noise floor added."""
    frames = inference.audio_frames(with_noise_floor(samples, noise_rms, seed), rate, features)
    t = (frames.frame_stamp_ns - frames.frame_stamp_ns[0]) / NS
    keep = t <= duration_s + 1e-9
    return Query(name, "audio", frames.logmel[keep], t[keep], duration_s)


def tactile_for_audio(
    model: Any, samples: np.ndarray, rate: int, duration_s: float, noise_rms: float = 0.0, seed: int = 0
) -> tuple[np.ndarray, np.ndarray]:
    """(tactile (N, 2D), frame times) for desired audio, from an audio event network (nets.event_net.EventModel)
    or from an autoencoder trained with the tactile modality (nets.inference.LoadedModel)."""
    from ..nets.event_net import EventModel

    if isinstance(model, EventModel):
        if model.modality != "audio":
            raise ValueError(f"an event network of {model.modality}, not of audio")
        q = query_from_audio("audio", samples, rate, model.features, duration_s, noise_rms, seed)
        return model.tactile(q.signal), q.time_s
    if "tactile" not in model.modalities:
        raise ValueError("this network was trained without the tactile modality: no contacts to decode")
    q = query_from_audio("audio", samples, rate, model.config.features, duration_s, noise_rms, seed)
    return generate(model, q).tactile, q.time_s


def query_from_trial(name: str, trial: Trial, modality: str) -> Query:
    t = (trial.frame_stamp_ns - trial.trial_start_ns) / NS
    signal = trial.image if modality == "image" else trial.audio_logmel
    return Query(name, modality, signal, t, (trial.trial_end_ns - trial.trial_start_ns) / NS)


def generate(loaded: inference.LoadedModel, q: Query) -> inference.Reconstruction:
    kw = {"image": q.signal} if q.modality == "image" else {"audio_logmel": q.signal}
    return inference.encode(loaded, **kw)


def network_lag(loaded: inference.LoadedModel, trials: Sequence[Trial], modality: str) -> float:
    """Median over trials of how late the joints generated from one modality come (s, metrics.best_lag)."""
    lags = []
    for trial in trials:
        rec = inference.encode_trial(loaded, trial, inputs=(modality,))
        dt = float(np.median(np.diff(trial.frame_stamp_ns))) / NS
        lags.append(metrics.best_lag(trial.joint_position, rec.joints, dt))
    return float(np.median(lags)) if lags else 0.0


def limits_ok(traj: Trajectory, desc: Description) -> list[str]:
    from ..motion.trajectory import check_trajectory

    return check_trajectory(traj, desc.limits)


def events_of(beats: Beats) -> list[Any]:
    """Decoded beats as the stroke library's events (the decoder's confidence decides between two too close)."""
    from ..motion.stroke_library import Event

    return [
        Event(float(t), str(d), float(v), float(c))
        for t, d, v, c in zip(beats.time_s, beats.drum, beats.velocity, beats.priority())
    ]


def learned_trajectory(
    time_s: np.ndarray, joints: np.ndarray, joint_names: Sequence[str], limits: JointLimits, duration_s: float
) -> Trajectory:
    """A learned motion through CONVERSION, resampled at its rate when it comes at another."""
    return _lasting(joints, time_s, joint_names, limits, CONVERSION, duration_s)


def library_motion(
    tactile: np.ndarray,
    time_s: np.ndarray,
    drums: Sequence[str],
    library: Any,
    params: DecoderParams,
    limits: JointLimits,
    duration_s: float,
) -> tuple[Beats, Trajectory]:
    """Learned motion from a tactile output (N, 2D) at frame times: library_command put through CONVERSION."""
    decoded, t, q = library_command(tactile, time_s, drums, library, params, duration_s)
    return decoded, learned_trajectory(t, q, library.joint_names, limits, duration_s)


def library_command(
    tactile: np.ndarray,
    time_s: np.ndarray,
    drums: Sequence[str],
    library: Any,
    params: DecoderParams,
    duration_s: float,
) -> tuple[Beats, np.ndarray, np.ndarray]:
    """(decoded beats, times, joint angles): a tactile output's beats played by the stroke library
    (motion.stroke_library); nothing of the planner runs."""
    decoded = beats_from_tactile(tactile, time_s, drums, library.stick_of, params)
    t, q = library.generate(events_of(decoded), duration_s)
    return decoded, t, q


def motion_to_trajectory(
    joints: np.ndarray,
    t: np.ndarray,
    joint_names: Sequence[str],
    desc: Description,
    options: TrajectoryOptions,
    duration_s: float,
) -> Trajectory:
    """Generated joint angles into a trajectory that lasts the trial (the last pose is held to duration_s)."""
    return _lasting(joints, t, joint_names, desc.limits, options, duration_s)


def _lasting(
    joints: np.ndarray,
    t: np.ndarray,
    joint_names: Sequence[str],
    limits: JointLimits,
    options: TrajectoryOptions,
    duration_s: float,
) -> Trajectory:
    if t[-1] < duration_s - 1e-9:  # the last pose is held to the end of the trial
        extra = np.arange(t[-1] + (t[1] - t[0]), duration_s + 1e-9, t[1] - t[0])
        t = np.concatenate([t, extra])
        joints = np.concatenate([joints, np.repeat(joints[-1:], extra.size, axis=0)])
    return make_trajectory(t, joints, limits, options, joint_names)
