"""ros.audio_to_motion: desired audio -> a trajectory the simulator accepts (limits, monotone times, joint names), with
the limits of a running system's parameters; the node script is runnable by rosrun."""

import os
from pathlib import Path

import numpy as np
import pytest
import yaml
from bagfactory import SyntheticTrial, audio_signal

from conftest import TINY
from drum_learning import train
from drum_learning.config import build_config
from drum_learning.io.bagreader import ARM_JOINTS
from drum_learning.motion.kinematics import Description, description_path
from drum_learning.motion.trajectory import TrajectoryOptions, check_trajectory
from drum_learning.nets import inference
from drum_learning.ros.audio_to_motion import limits_from_parameters, tab_for_audio, trajectory_for_audio

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "audio_to_motion"


@pytest.fixture(scope="module")
def loaded(bag_dir: Path, tmp_path_factory) -> inference.LoadedModel:
    out = tmp_path_factory.mktemp("a2m") / "run"
    train.train(
        build_config(
            {
                **TINY,
                "bags": [str(bag_dir)],
                "cache_dir": str(out.parent / "cache"),
                "out_dir": str(out),
                "threads": 1,
                "progress": False,
                "epochs": 1,
                "tactile": True,
            }
        )
    )
    return inference.load_model(out / train.LAST)


def test_desired_audio_becomes_a_valid_trajectory(loaded) -> None:
    synth = SyntheticTrial(duration_s=2.0, hits=((0.3, "SD", 2.0), (0.8, "HH", 1.5), (1.3, "T1", 2.5)))
    samples = audio_signal(synth, int(2.5 * 44100))
    limits = Description.find(ARM_JOINTS).limits
    traj = trajectory_for_audio(loaded, samples, 44100, limits, TrajectoryOptions(shift_s=0.04))
    assert traj.joint_names == ARM_JOINTS
    assert check_trajectory(traj, limits) == []
    t = traj.time_from_start_s
    assert t[0] == 0.0 and (np.diff(t) > 0).all() and t[-1] == pytest.approx(2.5 - 0.04, abs=0.03)
    np.testing.assert_allclose(traj.positions[0], limits.ready)
    assert (traj.positions >= limits.lower).all() and (traj.positions <= limits.upper).all()
    with pytest.raises(ValueError, match="too short"):
        trajectory_for_audio(loaded, samples[:100], 44100, limits)


def test_limits_from_a_running_systems_parameters() -> None:
    root = description_path()
    params = {
        "/robot_description": (root / "urdf" / "drummer.urdf").read_text(),
        "/ready_pose": yaml.safe_load((root / "config" / "ready_pose.yaml").read_text()),
        **{"/" + k: v for k, v in yaml.safe_load((root / "config" / "joint_limits.yaml").read_text()).items()},
    }
    got = limits_from_parameters(lambda name, default=None: params.get(name, default), ARM_JOINTS)
    want = Description.find(ARM_JOINTS).limits
    for field in ("lower", "upper", "velocity", "acceleration", "ready"):
        np.testing.assert_array_equal(getattr(got, field), getattr(want, field))
    assert limits_from_parameters(lambda name, default=None: default, ARM_JOINTS) is None


def test_the_node_script_is_runnable_by_rosrun() -> None:
    assert SCRIPT.is_file() and os.access(SCRIPT, os.X_OK)
    assert SCRIPT.read_text().splitlines()[0] == "#!/usr/bin/python3"  # Debian's python: rospy and torch
    assert "from drum_learning.ros.audio_to_motion import main" in SCRIPT.read_text()


def test_planner_method_writes_a_tab_of_the_decoded_beats(loaded) -> None:
    synth = SyntheticTrial(duration_s=2.0)
    samples = audio_signal(synth, int(2.5 * 44100))
    text = tab_for_audio(loaded, samples, 44100, threshold=-1.0)  # every local maximum: many beats, thinned
    rows = [line for line in text.splitlines() if "|" in line]
    assert "tempo: 400" in text and "grid: 30" in text and rows
    assert len({len(r) for r in rows}) == 1
    with pytest.raises(ValueError, match="no beat decoded"):
        tab_for_audio(loaded, samples, 44100, threshold=1e9)


def test_desired_audio_becomes_learned_motion_by_the_stroke_library(loaded) -> None:
    from test_stroke_library import TRAINING

    from drum_learning.evaluation.decoders import DecoderParams
    from drum_learning.motion.stroke_library import StrokeLibrary
    from drum_learning.ros.audio_to_motion import METHODS, learned_motion_for_audio

    assert METHODS[0] == "stroke_library"  # the node's default
    library = StrokeLibrary.fit(TRAINING, 0.005)
    synth = SyntheticTrial(duration_s=2.0, hits=((0.5, "SD", 2.0), (1.2, "HH", 1.5)))
    samples = audio_signal(synth, int(2.5 * 44100))
    limits = Description.find(library.joint_names).limits
    beats, traj = learned_motion_for_audio(loaded, library, samples, 44100, limits, DecoderParams(0.0))
    assert len(beats) > 0 and set(beats.drum) <= {"SD", "HH"}  # only drums the library saw struck
    assert traj.joint_names == tuple(library.joint_names) and check_trajectory(traj, limits) == []
    assert traj.time_from_start_s[-1] == pytest.approx(2.5, abs=0.01)
    with pytest.raises(ValueError, match="no beat decoded"):
        learned_motion_for_audio(loaded, library, samples, 44100, limits, DecoderParams(1e9))
