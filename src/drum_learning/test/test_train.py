"""train: the loss goes down, outputs and checkpoints, exact resume, 2-process torchrun, config, evaluation hooks."""

import csv
import os
import socket
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
import yaml

from conftest import PACKAGE_SRC, TINY
from drum_learning import train
from drum_learning.config import ConfigError, build_config, flatten
from drum_learning.data.trials import Normalizer, load_trial, load_trials
from drum_learning.io.checkpoint import load_checkpoint
from drum_learning.nets import inference
from drum_learning.torchrun import std_from_str


def tiny_config(bags: Path, out: Path, **kw):
    return build_config(
        {
            **TINY,
            "bags": [str(bags)],
            "cache_dir": str(out.parent / "cache"),
            "out_dir": str(out),
            "threads": 1,
            "progress": False,
            "lr": 3e-3,
            **kw,
        }
    )


def rows(out: Path) -> list[dict[str, str]]:
    with open(out / train.LOG_CSV) as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def trained(bag_dir: Path, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("train") / "run"
    train.train(tiny_config(bag_dir, out, epochs=8, val_tabs=["Rock B"], test_tabs=["Fill C"]))
    return out


def test_short_training_lowers_the_loss(trained: Path) -> None:
    log = rows(trained)
    assert [int(r["epoch"]) for r in log] == list(range(1, 9))
    # The image decoder starts at the training-mean image, so the first epoch's loss is already near the mean
    # baseline: what falls from there is what the network learns.
    first, last = log[0], log[-1]
    assert float(last["train_loss"]) < 0.97 * float(first["train_loss"])
    assert float(last["train_joints"]) < 0.93 * float(first["train_joints"])
    assert float(last["val_loss"]) < float(first["val_loss"])
    assert {
        "train_image",
        "train_audio",
        "train_joints",
        "train_contractive",
        "val_loss",
        "val_audio_to_joints_rmse_rad",
        "step_seconds",
    } <= set(log[0])
    for name in ("loss_curve.png", "config.yaml", "split.json", train.LAST, train.BEST):
        assert (trained / name).is_file(), name
    assert (trained / "loss_curve.png").read_bytes()[:4] == b"\x89PNG"
    assert not list(trained.glob("*.partial"))
    split = yaml.safe_load((trained / "split.json").read_text())
    assert split["train"] == ["Fill D", "Rock A"] and split["val"] == ["Rock B"] and split["test"] == ["Fill C"]


def test_the_image_decoder_starts_from_the_training_mean_image(bag_dir: Path, tmp_path: Path) -> None:
    cfg = tiny_config(bag_dir, tmp_path / "run", epochs=1, lr=0.0, val_tabs=["Rock B"], test_tabs=["Fill C"])
    train.train(cfg)
    state, tree = load_checkpoint(tmp_path / "run" / train.LAST)
    normalizer = Normalizer.from_dict(tree["normalizer"])
    trials = load_trials([bag_dir], cfg.cache_dir, cfg.features).trials
    training = [t for t in trials if t.title in tree["split"]["train"]]
    pixels = np.concatenate([t.image for t in training]).astype(np.float64).mean(axis=0) / 255.0
    expected = (pixels.transpose(2, 0, 1) - np.array(normalizer.image_mean)[:, None, None]) / np.array(
        normalizer.image_std
    )[:, None, None]
    np.testing.assert_allclose(state["image_decoder.mean_image"].numpy(), expected, atol=1e-5)


def test_checkpoint_is_weights_only_and_plain(trained: Path) -> None:
    raw = torch.load(trained / train.LAST, weights_only=True)
    assert set(raw) == {"format", "model", "tensors", "tree_json"}
    state, tree = load_checkpoint(trained / train.LAST)
    assert tree["epoch"] == 8 and tree["config"]["model"]["lstm_hidden"] == 12
    assert set(tree["optimizer"]["state"]) == set(range(len(tree["optimizer"]["param_groups"][0]["params"])))
    assert len(tree["history"]) == 8 and tree["parameters"] == sum(v.numel() for k, v in state.items())


def test_evaluation_hooks(trained: Path, good_bags) -> None:
    loaded = inference.load_model(trained / train.BEST)
    trial = load_trial(good_bags["Fill C"], None, loaded.config.features)  # a held-out tab
    assert loaded.split.test == ["Fill C"]
    for inputs in (("audio",), ("image",), ("joints",), ("image", "audio"), ("image", "audio", "joints")):
        rec = inference.encode_trial(loaded, trial, inputs)
        assert rec.inputs == inputs
        assert rec.joints.shape == (trial.n_frames, 14) and rec.image.shape == (trial.n_frames, 16, 16, 3)
        assert rec.audio_logmel.shape == trial.audio_logmel.shape and rec.image.dtype == np.uint8
        assert rec.latent.shape == (trial.n_frames, 12) and rec.features.shape[0] == trial.n_frames
    plan = inference.joint_trajectory_from_audio(
        loaded, trial.audio_samples, trial.sample_rate, first_sample=int(trial.audio_sample_bound[0])
    )
    # the audio of the trial, cut into frames without the camera, lines up with the trial's own frames
    assert plan.positions.shape[1] == 14 and abs(len(plan.time_from_start_s) - trial.n_frames) <= 1
    assert plan.frame_stamp_ns[0] == trial.frame_bound_ns[0] and plan.joint_names == trial.joints
    assert np.isfinite(plan.velocities).all()
    assert inference.sequence_embedding(rec).shape == (12,)


def test_resume_continues_exactly(bag_dir: Path, tmp_path: Path) -> None:
    train.train(tiny_config(bag_dir, tmp_path / "straight", epochs=2))
    train.train(tiny_config(bag_dir, tmp_path / "resumed", epochs=1))
    summary = train.train(
        train.resolve_config(flatten({"out_dir": str(tmp_path / "resumed"), "resume": "auto", "epochs": 2}))
    )
    assert summary["step"] == load_checkpoint(tmp_path / "straight" / train.LAST)[1]["step"]
    a, _ = load_checkpoint(tmp_path / "straight" / train.LAST)
    b, tree = load_checkpoint(tmp_path / "resumed" / train.LAST)
    assert tree["epoch"] == 2 and len(rows(tmp_path / "resumed")) == 2
    for k in a:
        assert torch.equal(a[k], b[k]), k
    drop = ("seconds", "step_seconds")
    assert [{k: v for k, v in r.items() if k not in drop} for r in rows(tmp_path / "straight")] == [
        {k: v for k, v in r.items() if k not in drop} for r in rows(tmp_path / "resumed")
    ]
    with pytest.raises(ConfigError, match="model config differs"):
        train.resolve_config(flatten({"out_dir": str(tmp_path / "resumed"), "resume": "auto", "lstm_hidden": 7}))


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_torchrun_two_processes_match_one_with_twice_the_batch(bag_dir: Path, tmp_path: Path) -> None:
    """gloo on CPU: 2 processes of batch 4 take the same steps as 1 process of batch 8 (dropout off)."""
    flags = [
        "--bags",
        str(bag_dir),
        "--cache-dir",
        str(tmp_path / "cache"),
        "--epochs",
        "1",
        "--no-progress",
        "--modality-dropout",
        "0",
        "--threads",
        "1",
    ]
    for key, value in TINY.items():
        if key not in ("batch_size",):
            flags += [f"--{key.replace('_', '-')}"] + [str(v) for v in (value if isinstance(value, list) else [value])]
    env = {**os.environ, "PYTHONPATH": f"{PACKAGE_SRC}{os.pathsep}{os.environ.get('PYTHONPATH', '')}"}
    cmd = [
        sys.executable,
        "-m",
        "drum_learning.torchrun",
        "--nproc_per_node",
        "2",
        "--master_addr",
        "127.0.0.1",
        "--master_port",
        str(free_port()),
        "-m",
        "drum_learning.train",
        *flags,
        "--batch-size",
        "4",
        "--out-dir",
        str(tmp_path / "ddp"),
    ]
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "x2" in done.stderr  # the model line names 2 processes
    train.train(
        build_config(
            flatten(
                {
                    **TINY,
                    **{
                        "bags": [str(bag_dir)],
                        "cache_dir": str(tmp_path / "cache"),
                        "epochs": 1,
                        "progress": False,
                        "modality_dropout": 0.0,
                        "threads": 1,
                        "batch_size": 8,
                        "out_dir": str(tmp_path / "one"),
                    },
                }
            )
        )
    )
    ddp, ddp_tree = load_checkpoint(tmp_path / "ddp" / train.LAST)
    one, one_tree = load_checkpoint(tmp_path / "one" / train.LAST)
    assert ddp_tree["step"] == one_tree["step"]
    for k in one:
        torch.testing.assert_close(ddp[k], one[k], rtol=1e-4, atol=1e-5)


def test_torchrun_std_fix() -> None:
    from torch.distributed.elastic.multiprocessing.api import Std

    assert std_from_str("0") is Std.NONE and std_from_str("3") == Std.ALL
    assert std_from_str("0:3,1:0") == {0: Std.ALL, 1: Std.NONE}


def test_config_precedence(tmp_path: Path) -> None:
    (tmp_path / "c.yaml").write_text(
        "epochs: 4\nmodel: {lstm_hidden: 40, bidirectional: true}\nfeatures:\n  n_mels: 32\n"
    )
    parser, flat = train.parse_args(
        ["--config", str(tmp_path / "c.yaml"), "--epochs", "9", "b1.bag", "--image-channels", "8", "16"]
    )
    flat.pop("_print")
    cfg = train.resolve_config(flatten(flat))
    assert (cfg.epochs, cfg.model.lstm_hidden, cfg.model.bidirectional, cfg.features.n_mels) == (9, 40, True, 32)
    assert cfg.bags == ["b1.bag"] and cfg.model.image_channels == (8, 16)
    (tmp_path / "bad.yaml").write_text("model: {lstm_size: 3}\n")
    with pytest.raises(ConfigError, match="unknown field model.lstm_size"):
        train.parse_args(["--config", str(tmp_path / "bad.yaml")])
    with pytest.raises(ConfigError, match="n_mels 20 is not divisible"):
        build_config({"n_mels": 20})


def test_cli(tmp_path: Path, capsys, bag_dir: Path) -> None:
    with pytest.raises(SystemExit) as exit_:
        train.main(["--help"])
    assert exit_.value.code == 0 and "--lstm-hidden" in capsys.readouterr().out
    (tmp_path / "junk.bag").write_bytes(b"not a bag")
    assert (
        train.main(
            [
                str(tmp_path / "junk.bag"),
                "--out-dir",
                str(tmp_path / "o"),
                "--no-progress",
                "--cache-dir",
                str(tmp_path / "c"),
            ]
        )
        == 1
    )
    err = capsys.readouterr().err
    assert "junk.bag" in err and "train: error: no usable trial" in err
    assert train.main(["--print-config", "--epochs", "5"]) == 0
    assert yaml.safe_load(capsys.readouterr().out)["epochs"] == 5


def test_tactile_bilstm_trains_and_encodes(bag_dir: Path, tmp_path: Path, good_bags) -> None:
    cfg = tiny_config(
        bag_dir,
        tmp_path / "tactile",
        epochs=1,
        max_steps_per_epoch=2,
        tactile=True,
        bidirectional=True,
        dropout_site="features",
    )
    summary = train.train(cfg)
    assert summary["step"] == 2 and "train_tactile" in summary["history"][0]
    loaded = inference.load_model(tmp_path / "tactile" / train.LAST)
    assert loaded.modalities == ("image", "audio", "joints", "tactile")
    trial = load_trial(good_bags["Rock A"], None, loaded.config.features)
    rec = inference.encode_trial(loaded, trial, inputs=("tactile",))
    assert rec.tactile.shape == (trial.n_frames, 12) and rec.latent.shape == (trial.n_frames, 24)
