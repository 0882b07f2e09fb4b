"""The event network: its targets and inputs, what it learns, its checkpoint, and its trainer's command line."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import torch

from conftest import TINY
from drum_learning import train, train_events
from drum_learning.config import FeatureConfig, build_config
from drum_learning.data.trials import FULL_STRIKE_SPEED, Split
from drum_learning.evaluation import decoders
from drum_learning.nets.event_net import (
    EventModel,
    EventNet,
    EventNetConfig,
    EventNetError,
    InputScale,
    event_targets,
    frame_inputs,
    load_event_model,
)

DRUMS = ("SD", "HH")
SMALL = EventNetConfig(channels=(4, 8), features=8, hidden=8, window=24, stride=12, batch_size=4)


def test_targets_mark_the_frames_that_own_a_hit_with_its_speed() -> None:
    trial = SimpleNamespace(
        n_frames=10,
        drums=DRUMS,
        hit_frame=np.array([2, 2, 7]),
        hit_drum=np.array([0, 0, 1]),
        hit_speed=np.array([0.2, 0.4, 0.1]),
    )
    contact, speed = event_targets(trial)
    assert contact.shape == (10, 2) and contact.sum() == 2 and contact[2, 0] == contact[7, 1] == 1.0
    assert speed[2, 0] == pytest.approx(0.4 / FULL_STRIKE_SPEED)  # the louder of the frame's two hits
    assert speed[7, 1] == pytest.approx(0.1 / FULL_STRIKE_SPEED)


def test_video_input_is_the_frame_beside_its_difference_from_the_one_before() -> None:
    images = np.zeros((3, 4, 4, 3), np.uint8)
    images[1, 0, 0] = 255
    x = frame_inputs(images, "image", InputScale(np.zeros((4, 4, 3), np.float32), 1.0))
    assert x.shape == (3, 6, 4, 4)
    assert np.all(x[0, 3:] == 0.0)  # no frame before the first
    assert x[1, 0, 0, 0] == 1.0 and x[1, 3, 0, 0] > 0 and x[2, 3, 0, 0] < 0


def synthetic_video(n: int, hits: dict, rng: np.random.Generator) -> np.ndarray:
    """16x16 frames of noise where a stick (a bright bar) comes down on the left (SD) or right (HH) half over the
    three frames up to each hit and goes back up after."""
    frames = rng.integers(0, 40, (n, 16, 16, 3)).astype(np.uint8)
    for k, drum in hits.items():
        cols = slice(2, 6) if drum == 0 else slice(10, 14)
        for dk, row in ((-2, 4), (-1, 8), (0, 12), (1, 8), (2, 4)):
            if 0 <= k + dk < n:
                frames[k + dk, row : row + 2, cols] = 255
    return frames


def test_it_learns_where_and_when_a_stick_strikes() -> None:
    torch.manual_seed(0)
    rng = np.random.default_rng(0)
    features = FeatureConfig(image_size=16, drums=DRUMS)

    def trial(seed: int):
        r = np.random.default_rng(seed)
        frames = sorted(r.choice(np.arange(4, 56, 8), 5, replace=False) + r.integers(0, 3, 5))
        hits = {int(k): int(r.integers(0, 2)) for k in frames}
        return synthetic_video(60, hits, rng), hits

    scale = InputScale(np.full((16, 16, 3), 0.1, np.float32), 1.0)
    net = EventNet(SMALL, (6, 16, 16), 2)
    opt = torch.optim.Adam(net.parameters(), 1e-2)
    for step in range(120):
        video, hits = trial(step % 24)
        contact = np.zeros((60, 2), np.float32)
        for k, d in hits.items():
            contact[k, d] = 1.0
        x = torch.from_numpy(frame_inputs(video, "image", scale))[None]
        loss = train_events.event_loss(net(x), torch.from_numpy(contact)[None], torch.zeros(1, 60, 2), 10.0)
        opt.zero_grad()
        loss.backward()
        opt.step()
    model = EventModel(net.eval(), SMALL, features, scale, Split([], [], []), 1)
    video, hits = trial(1000)  # never trained on
    t = np.arange(60) * 0.02
    beats = decoders.beats_from_tactile(
        model.tactile(video), t, DRUMS, {"SD": "right", "HH": "left"}, decoders.DecoderParams(0.5)
    )
    want = sorted((k * 0.02, DRUMS[d]) for k, d in hits.items())
    assert len(beats) == len(want)
    assert np.abs(np.sort(beats.time_s) - np.array([w[0] for w in want])).max() <= 0.021
    assert [d for _, d in sorted(zip(beats.time_s, beats.drum))] == [d for _, d in want]


def test_a_checkpoint_gives_back_the_same_network(tmp_path: Path) -> None:
    torch.manual_seed(1)
    features = FeatureConfig(n_mels=16, columns_per_frame=2, drums=DRUMS)
    cfg = EventNetConfig(modality="audio", channels=(4,), features=6, hidden=5)
    scale = InputScale(np.zeros((16, 2), np.float32), 3.0)
    model = EventModel(EventNet(cfg, (1, 16, 2), 2).eval(), cfg, features, scale, Split(["a"], ["b"], ["c"]), 3)
    model.save(tmp_path / "ev.pt")
    back = load_event_model(tmp_path / "ev.pt")
    mels = np.random.default_rng(2).normal(-40, 10, (20, 16, 2)).astype(np.float32)
    np.testing.assert_array_equal(back.tactile(mels), model.tactile(mels))
    assert back.split == model.split and back.epoch == 3 and back.modality == "audio"
    assert model.tactile(mels).shape == (20, 4) and np.all(model.tactile(mels)[:, 2:] >= 0)
    with pytest.raises(EventNetError, match="frames of shape"):
        model.tactile(np.zeros((20, 8, 2), np.float32))


def test_an_autoencoder_checkpoint_is_not_taken_for_an_event_network(bag_dir: Path, tmp_path: Path) -> None:
    cfg = build_config(
        {
            **TINY,
            "bags": [str(bag_dir)],
            "cache_dir": str(tmp_path / "cache"),
            "epochs": 1,
            "out_dir": str(tmp_path / "ae"),
            "threads": 1,
            "progress": False,
            "test_tabs": ["Fill C"],
        }
    )
    train.train(cfg)
    with pytest.raises(EventNetError, match="not an event network"):
        load_event_model(tmp_path / "ae" / train.LAST)


def test_the_trainer_keeps_the_autoencoders_split_and_writes_its_best_epoch(
    bag_dir: Path, tmp_path: Path, capsys
) -> None:
    cfg = build_config(
        {
            **TINY,
            "bags": [str(bag_dir)],
            "cache_dir": str(tmp_path / "cache"),
            "epochs": 1,
            "out_dir": str(tmp_path / "ae"),
            "threads": 1,
            "progress": False,
            "test_tabs": ["Fill C"],
            "val_tabs": ["Rock B"],
        }
    )
    train.train(cfg)
    out = tmp_path / "ev.pt"
    argv = [
        "--bags",
        str(bag_dir),
        "--modality",
        "image",
        "--split-of",
        str(tmp_path / "ae" / train.LAST),
        "--cache-dir",
        str(tmp_path / "cache"),
        "--out",
        str(out),
        "--image-size",
        "16",
        "--epochs",
        "2",
        "--window",
        "8",
        "--stride",
        "4",
        "--threads",
        "1",
        "--no-progress",
    ]
    assert train_events.main(argv) == 0
    model = load_event_model(out)
    assert model.split.test == ["Fill C"] and model.split.val == ["Rock B"]
    assert model.features.image_size == 16 and model.features.n_mels == TINY["n_mels"]
    assert model.epoch in (1, 2) and not list(tmp_path.glob("*.partial"))
    with pytest.raises(SystemExit) as exit_:
        train_events.main(["--help"])
    assert exit_.value.code == 0 and "--split-of" in capsys.readouterr().out
    bad = argv.copy()
    bad[bad.index("--split-of") + 1] = str(tmp_path / "none.pt")
    assert train_events.main(bad) == 1
    assert "none.pt" in capsys.readouterr().err
