"""What evaluation and the closed loop call: a trained network on any subset of input modalities.

    loaded = load_model("results/train/run1/checkpoint_best.pt")
    rec = encode_trial(loaded, trial, inputs=("audio",))        # reconstructions of every modality
    rec.joints, rec.image, rec.audio_logmel, rec.latent           # in physical units; latent for retrieval
    plan = joint_trajectory_from_audio(loaded, samples, 44100)   # motion for desired audio, for the simulator

All arrays are per frame (N frames); reconstructions are de-normalised: joints in rad, images uint8 RGB,
log-mel in dB, tactile as contact (about 0..1) and impact speed (m/s) per drum.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from ..config import TrainConfig, from_dict
from ..data import features as feat
from ..data.trials import Normalizer, Split, Trial, frame_bounds, ns_to_sample, resize_frames
from ..io.checkpoint import load_checkpoint
from .autoencoder import ModalityShapes, MultimodalAutoencoder

NS = 1_000_000_000


@dataclass
class LoadedModel:
    model: MultimodalAutoencoder  # in eval mode
    config: TrainConfig
    normalizer: Normalizer
    split: Split  # the tabs it was trained / validated / tested on
    epoch: int
    device: torch.device

    @property
    def modalities(self) -> tuple[str, ...]:
        return self.model.modalities


def load_model(checkpoint: Path | str, device: str = "cpu") -> LoadedModel:
    state, tree = load_checkpoint(Path(checkpoint))
    cfg = from_dict(TrainConfig, tree["config"])
    model = MultimodalAutoencoder(cfg.model, ModalityShapes.from_features(cfg.features), cfg.modality_dropout)
    model.load_state_dict(state)
    dev = torch.device(device)
    return LoadedModel(
        model.to(dev).eval(),
        cfg,
        Normalizer.from_dict(tree["normalizer"]),
        Split(**tree["split"]),
        int(tree["epoch"]),
        dev,
    )


@dataclass
class Reconstruction:
    inputs: tuple[str, ...]  # the modalities the network was given
    frame_stamp_ns: np.ndarray | None  # (N,) when known
    joint_names: tuple[str, ...]
    joints: np.ndarray  # (N, J) rad
    image: np.ndarray  # (N, S, S, 3) uint8
    audio_logmel: np.ndarray  # (N, M, C) dB
    tactile: np.ndarray | None  # (N, 2D): contact per drum, then impact speed m/s per drum
    features: np.ndarray  # (N, D) multimodal feature vector (zeros where a modality was absent)
    reconstructed_features: np.ndarray  # (N, D)
    code: np.ndarray  # (N, H) contractive layer
    latent: np.ndarray  # (N, L) LSTM output: the fused representation, for retrieval


@torch.no_grad()
def encode(
    loaded: LoadedModel,
    image: np.ndarray | None = None,
    audio_logmel: np.ndarray | None = None,
    joints: np.ndarray | None = None,
    tactile: np.ndarray | None = None,
    frame_stamp_ns: np.ndarray | None = None,
) -> Reconstruction:
    """Runs the network over one sequence of N frames given in physical units (any non-empty subset):
    image (N,H,W,3) uint8 (resized to the model's size), audio_logmel (N,M,C) dB, joints (N,J) rad,
    tactile (N,2D). The whole sequence is one LSTM pass, however long."""
    norm, shapes = loaded.normalizer, loaded.model.shapes
    given: dict[str, np.ndarray] = {}
    if image is not None:
        img = resize_frames(np.asarray(image, np.uint8), shapes.image_size)
        given["image"] = norm.normalize("image", img.transpose(0, 3, 1, 2) / 255.0)
    if audio_logmel is not None:
        given["audio"] = norm.normalize("audio", np.asarray(audio_logmel, np.float32)[:, None])
    if joints is not None:
        given["joints"] = norm.normalize("joints", np.asarray(joints))
    if tactile is not None:
        if "tactile" not in loaded.modalities:
            raise ValueError("this model was trained without the tactile modality")
        given["tactile"] = norm.normalize("tactile", np.asarray(tactile, np.float32))
    if not given:
        raise ValueError("encode needs at least one input modality")
    lengths = {m: x.shape[0] for m, x in given.items()}
    if len(set(lengths.values())) != 1:
        raise ValueError(f"inputs of different lengths: {lengths}")
    inputs = {m: torch.from_numpy(x).unsqueeze(0).to(loaded.device) for m, x in given.items()}
    out = loaded.model(inputs)
    rec = {m: y[0].cpu().numpy() for m, y in out.reconstructions.items()}
    image_out = norm.denormalize("image", rec["image"]).transpose(0, 2, 3, 1)
    return Reconstruction(
        inputs=tuple(m for m in loaded.modalities if m in given),
        frame_stamp_ns=frame_stamp_ns,
        joint_names=tuple(loaded.config.features.joints),
        joints=norm.denormalize("joints", rec["joints"]).astype(np.float64),
        image=np.clip(np.round(image_out * 255.0), 0, 255).astype(np.uint8),
        audio_logmel=norm.denormalize("audio", rec["audio"])[:, 0],
        tactile=norm.denormalize("tactile", rec["tactile"]) if "tactile" in rec else None,
        features=out.features[0].cpu().numpy(),
        reconstructed_features=out.reconstructed_features[0].cpu().numpy(),
        code=out.code[0].cpu().numpy(),
        latent=out.latent[0].cpu().numpy(),
    )


def encode_trial(
    loaded: LoadedModel, trial: Trial, inputs: Iterable[str] = ("image", "audio", "joints")
) -> Reconstruction:
    """A cached trial through the network with only the named input modalities."""
    inputs = set(inputs)
    unknown = inputs - set(loaded.modalities)
    if unknown:
        raise ValueError(f"unknown or untrained modalities {sorted(unknown)}; the model has {loaded.modalities}")
    if (
        trial.features.n_mels != loaded.config.features.n_mels
        or trial.features.columns_per_frame != loaded.config.features.columns_per_frame
    ):
        raise ValueError(f"{trial.bag}: cached with other audio features than the model was trained on")
    return encode(
        loaded,
        image=trial.image if "image" in inputs else None,
        audio_logmel=trial.audio_logmel if "audio" in inputs else None,
        joints=trial.joint_position if "joints" in inputs else None,
        tactile=trial.tactile() if "tactile" in inputs else None,
        frame_stamp_ns=trial.frame_stamp_ns,
    )


@dataclass
class AudioFrames:
    frame_stamp_ns: np.ndarray  # (N,) sim time of each frame
    frame_bound_ns: np.ndarray  # (N+1,)
    sample_bound: np.ndarray  # (N+1,) sample indices since sim time 0
    logmel: np.ndarray  # (N, M, C) dB


def audio_frames(samples: np.ndarray, sample_rate: int, fc, first_sample: int = 0) -> AudioFrames:
    """Frames at fc.frame_rate over audio that has no camera (e.g. a WAV from synth_score), cut exactly as the
    dataset cuts a trial: frame k at first_sample / rate + k / frame_rate, owning the instants nearest to it."""
    t0 = -((-first_sample * NS) // sample_rate)
    duration = len(samples) * NS // sample_rate
    period = NS / fc.frame_rate
    n = int(duration // period) + 1
    stamps = t0 + np.round(np.arange(n) * period).astype(np.int64)
    end = (first_sample + len(samples)) * NS // sample_rate
    bounds = frame_bounds(stamps, t0, end)
    sample_bound = ns_to_sample(bounds, sample_rate)
    logmel = feat.log_mel_frames(
        np.asarray(samples, np.float32),
        first_sample,
        sample_rate,
        sample_bound,
        fc.n_mels,
        fc.columns_per_frame,
        fc.n_fft,
        fc.f_min,
        fc.f_max,
    )
    return AudioFrames(stamps, bounds, sample_bound, logmel)


@dataclass
class JointTrajectoryPlan:
    """Joint positions per frame, ready to become a trajectory_msgs/JointTrajectory for the simulator."""

    joint_names: tuple[str, ...]
    time_from_start_s: np.ndarray  # (N,) from the first frame
    positions: np.ndarray  # (N, J) rad
    velocities: np.ndarray  # (N, J) rad/s, central differences of the positions
    frame_stamp_ns: np.ndarray  # (N,) sim time each point was generated for


def joint_trajectory_from_audio(
    loaded: LoadedModel, samples: np.ndarray, sample_rate: int, first_sample: int = 0
) -> JointTrajectoryPlan:
    """The drumming motion the network generates from desired audio alone (the paper's main cross-modal use)."""
    frames = audio_frames(samples, sample_rate, loaded.config.features, first_sample)
    rec = encode(loaded, audio_logmel=frames.logmel, frame_stamp_ns=frames.frame_stamp_ns)
    return plan_from_reconstruction(rec, frames.frame_stamp_ns)


def plan_from_reconstruction(rec: Reconstruction, frame_stamp_ns: np.ndarray) -> JointTrajectoryPlan:
    t = (frame_stamp_ns - frame_stamp_ns[0]) / NS
    velocities = np.gradient(rec.joints, t, axis=0) if len(t) > 1 else np.zeros_like(rec.joints)
    return JointTrajectoryPlan(rec.joint_names, t, rec.joints, velocities, frame_stamp_ns)


def sequence_embedding(rec: Reconstruction) -> np.ndarray:
    """One vector per sequence (mean LSTM output over frames), a simple key for cross-modal retrieval."""
    return rec.latent.mean(axis=0)
