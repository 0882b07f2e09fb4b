"""An event network: one sensory stream (the head camera's video, or the audio) to per-frame drum events.

Per frame, a convolutional encoder reads the input (a video frame beside its difference from the frame before, so
that the moving sticks stand out; or the frame's log-mel columns); a bidirectional GRU over the whole sequence
gives every frame the context of what comes before and after it (a stroke is seen before and after its contact).
Two heads per drum: the contact logit of the frame, and the impact speed of a contact in it.

Trained on the recorded trials alone: the targets are the frames that own a recorded hit and that hit's speed. Its
output has the layout of the autoencoder's tactile modality (contact level 0..1 per drum, then impact speed m/s per
drum), so that the same decoder (evaluation.decoders.beats_from_tactile) turns either into events.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import Tensor, nn

from ..config import FeatureConfig, from_dict, to_dict
from ..data.trials import FULL_STRIKE_SPEED, Split, Trial
from ..io.checkpoint import load_checkpoint, save_checkpoint

EVENT_MODALITIES = ("image", "audio")
DEFAULT_CHANNELS = {  # per modality: the video's sticks need convolutions (8-16-32-32 decoded held-out recordings
    "image": (8, 16, 32, 32),  # as well as 16-32-32-32, at 60% of the cost); the audio's toms differ in pitch, which
    "audio": (),  # convolutions striding over the mel axis blurred (T1 heard as T2 and back: held-out
}  # F1@50ms 0.73-0.89 against 0.98 for a linear layer over the whole frame)
KIND = "event_net"  # the checkpoint's "kind", so that it is never taken for an autoencoder's
DIFF_GAIN = 4.0  # frame differences are small next to the frame: scaled up to a similar range


class EventNetError(Exception):
    """A problem with an event network's checkpoint or input; the message names it."""


@dataclass
class EventNetConfig:
    """The network and its training (every field documented once, here)."""

    modality: str = "image"  # image | audio
    channels: tuple[int, ...] = (16, 32, 32, 32)  # one stride-2 4x4 convolution per entry (image: both axes,
    # audio: the mel axis); none: a linear layer over the frame
    features: int = 64  # per-frame feature vector
    hidden: int = 64  # GRU units per direction
    window: int = 64  # frames per training sequence
    stride: int = 32  # frames between the starts of training windows
    batch_size: int = 8
    epochs: int = 4
    lr: float = 2e-3
    contact_weight: float = 30.0  # BCE weight of a contact frame (about 1 frame in 30 is one)
    seed: int = 0


class FrameEncoder(nn.Module):
    """(B, C, H, W) -> (B, F): stride-2 convolutions, then a linear layer. An image is halved along both axes (4x4
    kernels); an audio frame along the mel axis only (4x3 kernels: its width is a few columns). With no channels,
    the linear layer alone."""

    def __init__(
        self, in_channels: int, height: int, width: int, channels: Sequence[int], features: int, both: bool = True
    ):
        super().__init__()
        layers: list[nn.Module] = []
        c_in, h, w = in_channels, height, width
        for c in channels:
            stride = (2, 2) if both else (2, 1)
            layers += [nn.Conv2d(c_in, c, (4, 4 if both else 3), stride=stride, padding=(1, 1)), nn.ReLU()]
            c_in, h, w = c, h // 2, (w // 2 if both else w)
        self.conv = nn.Sequential(*layers)
        self.fc = nn.Sequential(nn.Linear(c_in * h * w, features), nn.ReLU())

    def forward(self, x: Tensor) -> Tensor:
        return self.fc(self.conv(x).flatten(1))


class EventNet(nn.Module):
    """(B, T, C, H, W) frames -> (B, T, 2D): contact logits, then impact speeds over FULL_STRIKE_SPEED."""

    def __init__(self, cfg: EventNetConfig, frame_shape: tuple[int, int, int], drums: int):
        super().__init__()
        self.cfg, self.frame_shape, self.drums = cfg, tuple(frame_shape), drums
        self.encoder = FrameEncoder(*frame_shape, cfg.channels, cfg.features, both=cfg.modality == "image")
        self.gru = nn.GRU(cfg.features, cfg.hidden, batch_first=True, bidirectional=True)
        self.head = nn.Linear(2 * cfg.hidden, 2 * drums)

    def forward(self, frames: Tensor) -> Tensor:
        b, t = frames.shape[:2]
        f = self.encoder(frames.flatten(0, 1)).view(b, t, -1)
        h, _ = self.gru(f)
        return self.head(h)


# ---------------------------------------------------------------- inputs and targets


@dataclass
class InputScale:
    """How a modality's raw frames become network input (fitted on training trials)."""

    mean: np.ndarray  # image: (S, S, 3) in 0..1; audio: (M, C) dB
    std: float  # audio: the dB spread; image: 1

    @classmethod
    def fit(cls, trials: Sequence[Trial], modality: str) -> InputScale:
        if modality == "image":
            return cls(np.mean([t.image.mean(0) for t in trials], axis=0).astype(np.float32) / 255.0, 1.0)
        mels = np.concatenate([t.audio_logmel for t in trials])
        return cls(mels.mean(0).astype(np.float32), float(mels.std()) or 1.0)


def frame_inputs(signal: np.ndarray, modality: str, scale: InputScale) -> np.ndarray:
    """(N, C, H, W) float32 network input of a trial's frames: images (N, S, S, 3) uint8 as the frame and its
    difference from the one before; log-mel (N, M, C) dB standardised."""
    if modality == "image":
        x = signal.astype(np.float32) / 255.0
        diff = np.concatenate([np.zeros_like(x[:1]), np.diff(x, axis=0)]) * DIFF_GAIN
        return np.concatenate([x - scale.mean, diff], axis=-1).transpose(0, 3, 1, 2).copy()
    return ((signal.astype(np.float32) - scale.mean) / scale.std)[:, None]


def signal_of(trial: Trial, modality: str) -> np.ndarray:
    if modality not in EVENT_MODALITIES:
        raise EventNetError(f"unknown event modality {modality!r} (known: {', '.join(EVENT_MODALITIES)})")
    return trial.image if modality == "image" else trial.audio_logmel


def event_targets(trial: Trial) -> tuple[np.ndarray, np.ndarray]:
    """(contact (N, D), speed (N, D)): 1 in a frame that owns a recorded hit of that drum, and its impact speed
    over FULL_STRIKE_SPEED (the loudest of the frame's hits)."""
    contact = np.zeros((trial.n_frames, len(trial.drums)), np.float32)
    speed = np.zeros_like(contact)
    frames, drums = trial.hit_frame.astype(int), trial.hit_drum.astype(int)
    contact[frames, drums] = 1.0
    np.maximum.at(speed, (frames, drums), (trial.hit_speed / FULL_STRIKE_SPEED).astype(np.float32))
    return contact, speed


def frame_shape_of(features: FeatureConfig, modality: str) -> tuple[int, int, int]:
    return (
        (6, features.image_size, features.image_size)
        if modality == "image"
        else (1, features.n_mels, features.columns_per_frame)
    )


# ---------------------------------------------------------------- a trained network


@dataclass
class EventModel:
    """A trained event network, ready for inference (eval mode, CPU unless told)."""

    net: EventNet
    config: EventNetConfig
    features: FeatureConfig  # the frames it reads (its image size, mel bands)
    scale: InputScale
    split: Split  # the tabs it was trained / validated / tested on
    epoch: int
    device: torch.device = torch.device("cpu")

    @property
    def modality(self) -> str:
        return self.config.modality

    @property
    def drums(self) -> tuple[str, ...]:
        return tuple(self.features.drums)

    def tactile(self, signal: np.ndarray) -> np.ndarray:
        """(N, 2D) for a whole sequence of frames: contact probability per drum, then impact speed (m/s)."""
        f = self.features
        expected = (f.image_size, f.image_size, 3) if self.modality == "image" else (f.n_mels, f.columns_per_frame)
        if tuple(signal.shape[1:]) != expected:
            raise EventNetError(
                f"frames of shape {tuple(signal.shape[1:])} for an event network that reads "
                f"{self.modality} frames of {expected}"
            )
        x = frame_inputs(signal, self.modality, self.scale)
        with torch.no_grad():
            out = self.net(torch.from_numpy(x).to(self.device)[None])[0].cpu().numpy().astype(np.float64)
        d = len(self.drums)
        contact = 1.0 / (1.0 + np.exp(-out[:, :d]))
        return np.concatenate([contact, np.maximum(out[:, d:], 0.0) * FULL_STRIKE_SPEED], axis=1)

    def tactile_of_trial(self, trial: Trial) -> np.ndarray:
        return self.tactile(signal_of(trial, self.modality))

    def save(self, path: Path, extra: dict[str, Any] | None = None) -> None:
        tree = {
            "kind": KIND,
            "config": to_dict(self.config),
            "features": to_dict(self.features),
            "scale_mean": torch.from_numpy(np.ascontiguousarray(self.scale.mean)),
            "scale_std": self.scale.std,
            "split": {k: list(getattr(self.split, k)) for k in ("train", "val", "test")},
            "epoch": self.epoch,
            **(extra or {}),
        }
        save_checkpoint(path, self.net.state_dict(), tree)


def is_event_checkpoint(path: Path) -> bool:
    _, tree = load_checkpoint(path)
    return tree.get("kind") == KIND


def load_event_model(path: Path | str, device: str = "cpu") -> EventModel:
    state, tree = load_checkpoint(Path(path))
    if tree.get("kind") != KIND:
        raise EventNetError(f"{path}: not an event network's checkpoint (kind {tree.get('kind')!r})")
    cfg = from_dict(EventNetConfig, tree["config"])
    features = from_dict(FeatureConfig, tree["features"])
    net = EventNet(cfg, frame_shape_of(features, cfg.modality), len(features.drums))
    net.load_state_dict(state)
    dev = torch.device(device)
    return EventModel(
        net.to(dev).eval(),
        cfg,
        features,
        InputScale(tree["scale_mean"].numpy(), tree["scale_std"]),
        Split(**tree["split"]),
        int(tree["epoch"]),
        dev,
    )
