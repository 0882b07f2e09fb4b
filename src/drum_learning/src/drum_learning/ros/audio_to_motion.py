"""The online node: the drumming motion for a desired audio file, sent to a running simulator.

    rosrun drum_learning audio_to_motion _wav:=FILE _checkpoint:=results/demo/event_net_audio.pt
        [_library:=results/demo/stroke_library.npz] [_threshold:=0.35] [_offset:=0.0] [_noise:=0.003]
        [_wait:=true] [_timeout:=120] [_save:=trajectory.npz]
    rosrun drum_learning audio_to_motion _wav:=FILE _checkpoint:=F _method:=network [_shift:=0.04] [_smoothing:=0.02]
    rosrun drum_learning audio_to_motion _wav:=FILE _checkpoint:=F _method:=planner_tactile [_threshold:=0.3]

Reads the WAV (mono or mixed down; sample 0 = the start of the motion). By default (_method:=stroke_library) it
plays learned motion: the contacts an audio event network (train_events) or a tactile autoencoder reads off the
audio are decoded to beats (_threshold, _offset: closed_loop.calibration.events or .tactile in metrics.json) and
played by the stroke library learned from the training recordings (_library, by default stroke_library.npz beside
the checkpoint); nothing of the planner runs. With _method:=network it runs the autoencoder on the audio alone
(nets.inference.joint_trajectory_from_audio) and sends the generated joint angles. Either way the motion becomes a
trajectory within the limits the running system uses (robot_description, joint_limits and ready_pose from the
parameter server, or drum_description's files when they are not set), published on /drum_sim/joint_trajectory once
the simulator subscribes. With _wait (default true) it waits for /drum_sim/trial_done and logs the trial. `_shift`
(s) plays the motion earlier by the network's lag: evaluate.sh reports the calibrated value as
closed_loop.calibration.lag_ms. `_noise` (RMS) is white noise added under the audio, the floor the training
recordings had (drum_synth's noise_level, 0.003 by default; evaluate.sh reports the dataset's as
closed_loop.calibration.noise_floor_rms): a noise-free WAV would otherwise be far from anything trained on.
With _method:=planner_tactile it reads the beats off the network's tactile output instead (threshold and offset:
closed_loop.calibration.tactile in metrics.json) and has drum_planner play them (/drum_planner/play).
"""

from __future__ import annotations

import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..motion.kinematics import Description, JointLimits, Robot, joint_limits_from
from ..motion.trajectory import Trajectory, TrajectoryOptions, check_trajectory, make_trajectory
from ..nets import inference

METHODS = ("stroke_library", "network", "planner_tactile")  # the first is the default


@dataclass
class MotionRequest:
    wav: Path
    checkpoint: Path
    options: TrajectoryOptions


def trajectory_for_audio(
    loaded: inference.LoadedModel,
    samples: np.ndarray,
    sample_rate: int,
    limits: JointLimits,
    options: TrajectoryOptions | None = None,
    noise_rms: float = 0.0,
    seed: int = 0,
) -> Trajectory:
    """Desired audio (with white noise of noise_rms added, the training recordings' floor) -> the network's joint
    angles -> a trajectory the simulator accepts (limits, ready pose, strictly increasing times, the model's
    joint names); options default to TrajectoryOptions()."""
    from ..evaluation.closed_loop import with_noise_floor

    if samples.size < 2 * sample_rate / loaded.config.features.frame_rate:
        raise ValueError(f"{samples.size} samples: too short for two frames")
    plan = inference.joint_trajectory_from_audio(loaded, with_noise_floor(samples, noise_rms, seed), sample_rate)
    return make_trajectory(plan.time_from_start_s, plan.positions, limits, options, plan.joint_names)


def learned_motion_for_audio(
    model: Any,
    library: Any,
    samples: np.ndarray,
    sample_rate: int,
    limits: JointLimits,
    params: Any,
    noise_rms: float = 0.0,
    seed: int = 0,
) -> tuple[Any, Trajectory]:
    """(decoded beats, trajectory): desired audio -> contacts (an event network or a tactile autoencoder) -> beats
    -> the stroke library's motion through the conversion (evaluation.closed_loop.library_motion)."""
    from ..evaluation.closed_loop import library_motion, tactile_for_audio

    duration = samples.size / sample_rate
    tactile, t = tactile_for_audio(model, samples, sample_rate, duration, noise_rms, seed)
    drums = model.drums if hasattr(model, "drums") else model.config.features.drums
    beats, traj = library_motion(tactile, t, drums, library, params, limits.subset(library.joint_names), duration)
    if not len(beats):
        raise ValueError(f"no contact level reaches the threshold {params.threshold}: no beat decoded")
    return beats, traj


def load_any_model(checkpoint: Path) -> Any:
    """An event network (nets.event_net) or an autoencoder, whichever the checkpoint holds."""
    from ..nets.event_net import is_event_checkpoint, load_event_model

    return load_event_model(checkpoint) if is_event_checkpoint(checkpoint) else inference.load_model(checkpoint)


def tab_for_audio(
    loaded: inference.LoadedModel,
    samples: np.ndarray,
    sample_rate: int,
    threshold: float,
    offset_s: float = 0.0,
    noise_rms: float = 0.0,
    seed: int = 0,
    min_interval_s: float = 0.1,
) -> str:
    """ "The planner as a decoder": the beats read off the network's tactile output for the desired audio, as a tab
    for drum_planner (5 ms cells; beats of one stick at least min_interval_s apart)."""
    from ..evaluation.closed_loop import with_noise_floor
    from ..evaluation.decoders import DecoderParams, beats_from_tactile
    from ..evaluation.tabs import Beats, prune_beats, tab_from_beats
    from ..motion.kinematics import load_kit

    if "tactile" not in loaded.modalities:
        raise ValueError("this network was trained without the tactile modality: use _method:=network")
    frames = inference.audio_frames(with_noise_floor(samples, noise_rms, seed), sample_rate, loaded.config.features)
    rec = inference.encode(loaded, audio_logmel=frames.logmel)
    t = (frames.frame_stamp_ns - frames.frame_stamp_ns[0]) / inference.NS
    from ..motion.kinematics import description_path

    kit = load_kit(description_path() / "config" / "kit.yaml")
    beats: Beats = beats_from_tactile(
        rec.tactile,
        t,
        loaded.config.features.drums,
        {d.code: d.stick for d in kit.drums},
        DecoderParams(threshold, offset_s),
    )
    if not len(beats):
        raise ValueError(f"no contact level of the network reaches the threshold {threshold}: no beat decoded")
    return tab_from_beats(prune_beats(beats, min_interval_s), "audio_to_motion", float(t[-1]))


def limits_from_parameters(get_param: Any, names: Sequence[str]) -> JointLimits | None:
    """The joint limits of a running system from its parameter server (get_param(name, default)); None when it
    does not hold a robot_description."""
    urdf = get_param("/robot_description", None)
    if not urdf:
        return None
    ready = get_param("/ready_pose", {}) or {}
    acc = get_param("/joint_limits", {}) or {}
    return joint_limits_from(Robot.from_urdf_text(urdf, "/robot_description"), acc, ready, names, "/ready_pose")


def main(argv: Sequence[str] | None = None) -> int:
    import rospy
    from trajectory_msgs.msg import JointTrajectory

    from drum_msgs.msg import TrialDone

    from ..evaluation.tabs import read_wav
    from ..motion.trajectory import to_joint_trajectory_msg

    rospy.init_node("audio_to_motion", argv=list(argv) if argv is not None else sys.argv)
    wav, checkpoint = rospy.get_param("~wav", ""), rospy.get_param("~checkpoint", "")
    if not wav or not checkpoint:
        rospy.logfatal("audio_to_motion: set _wav:=FILE.wav and _checkpoint:=CHECKPOINT.pt")
        return 2
    method = rospy.get_param("~method", "stroke_library")
    if method not in METHODS:
        rospy.logfatal(f"audio_to_motion: _method:={method} is not one of {', '.join(METHODS)}")
        return 2
    options = TrajectoryOptions(
        shift_s=float(rospy.get_param("~shift", 0.0)),
        smoothing_s=float(rospy.get_param("~smoothing", 0.02)),
        rate_hz=float(rospy.get_param("~rate", 100.0)),
    )
    noise = float(rospy.get_param("~noise", 0.003))
    done: list = []
    rospy.Subscriber("/drum_sim/trial_done", TrialDone, done.append, queue_size=1)
    try:
        samples, rate = read_wav(Path(wav))
        if method == "stroke_library":
            from ..evaluation.decoders import DecoderParams
            from ..motion.stroke_library import StrokeLibrary

            model = load_any_model(Path(checkpoint))
            library = StrokeLibrary.load(
                Path(rospy.get_param("~library", str(Path(checkpoint).parent / "stroke_library.npz")))
            )
            names = tuple(library.joint_names)
            limits = limits_from_parameters(rospy.get_param, names) or Description.find(names).limits
            params = DecoderParams(float(rospy.get_param("~threshold", 0.35)), float(rospy.get_param("~offset", 0.0)))
            beats, traj = learned_motion_for_audio(model, library, samples, rate, limits, params, noise)
            rospy.loginfo("audio_to_motion: %d beat(s) decoded; the stroke library plays them", len(beats))
        elif method == "planner_tactile":
            loaded = inference.load_model(checkpoint)
            text = tab_for_audio(
                loaded,
                samples,
                rate,
                float(rospy.get_param("~threshold", 0.3)),
                float(rospy.get_param("~offset", 0.0)),
                noise,
            )
        else:
            loaded = inference.load_model(checkpoint)
            names = tuple(loaded.config.features.joints)
            limits = limits_from_parameters(rospy.get_param, names) or Description.find(names).limits
            traj = trajectory_for_audio(loaded, samples, rate, limits, options, noise)
    except Exception as err:  # every failure is reported with the file it is about, and nothing is sent
        rospy.logfatal(f"audio_to_motion: {err}")
        return 1
    if method == "planner_tactile":
        from drum_msgs.srv import PlayTab

        try:
            rospy.wait_for_service("/drum_planner/play", timeout=float(rospy.get_param("~subscriber_timeout", 30.0)))
            reply = rospy.ServiceProxy("/drum_planner/play", PlayTab)(tab_text=text, source=f"audio_to_motion {wav}")
        except (rospy.ROSException, rospy.ServiceException) as err:
            rospy.logfatal(f"audio_to_motion: /drum_planner/play: {err}")
            return 1
        if not reply.ok:
            rospy.logfatal(f"audio_to_motion: the planner refused the decoded tab: {reply.message}")
            return 1
        rospy.loginfo(
            "audio_to_motion: the planner plays %d decoded beat(s) for %s",
            sum(c in "gxX" for line in text.splitlines() if "|" in line for c in line.split("|", 1)[1]),
            wav,
        )
        return _wait_for_trial(done)
    problems = check_trajectory(traj, limits)
    if problems:
        rospy.logwarn("audio_to_motion: the trajectory bends a limit: %s", "; ".join(problems))
    save = rospy.get_param("~save", "")
    if save:
        np.savez(
            save,
            joint_names=np.array(traj.joint_names),
            time_from_start_s=traj.time_from_start_s,
            positions=traj.positions,
            velocities=traj.velocities,
            accelerations=traj.accelerations,
        )
    pub = rospy.Publisher("/drum_sim/joint_trajectory", JointTrajectory, queue_size=1, latch=True)
    deadline = time.monotonic() + float(rospy.get_param("~subscriber_timeout", 30.0))
    while pub.get_num_connections() == 0 and not rospy.is_shutdown():
        if time.monotonic() > deadline:
            rospy.logfatal("audio_to_motion: nothing subscribes to /drum_sim/joint_trajectory (is drum_sim running?)")
            return 1
        time.sleep(0.05)
    pub.publish(to_joint_trajectory_msg(traj))
    rospy.loginfo(
        "audio_to_motion: sent %d points over %.2f s for %s (%d samples at %d Hz, shift %.0f ms)",
        len(traj.time_from_start_s),
        traj.duration_s,
        wav,
        samples.size,
        rate,
        options.shift_s * 1e3,
    )
    if not rospy.get_param("~wait", True):
        time.sleep(0.5)  # let the latched message reach its subscribers
        return 0
    return _wait_for_trial(done)


def _wait_for_trial(done: list) -> int:
    import rospy

    if not rospy.get_param("~wait", True):
        return 0
    deadline = time.monotonic() + float(rospy.get_param("~timeout", 120.0))
    while not done and not rospy.is_shutdown():
        if time.monotonic() > deadline:
            rospy.logerr("audio_to_motion: no /drum_sim/trial_done; was the trajectory rejected? (see drum_sim's log)")
            return 1
        time.sleep(0.05)
    if done:
        d = done[0]
        rospy.loginfo(
            "audio_to_motion: trial %d done, %.3f to %.3f s of sim time, %d hit(s)%s",
            d.trial,
            d.start.to_sec(),
            d.end.to_sec(),
            d.hits,
            "" if d.ok else f", not ok: {d.message}",
        )
        return 0 if d.ok else 1
    return 1
