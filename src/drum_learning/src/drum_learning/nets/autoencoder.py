"""The sensory integration network of the paper (its Fig. 2, left), following Noda et al. 2014 and Ngiam et al. 2011.

Per frame, a convolutional encoder turns the image and the audio spectrogram columns into unimodal features;
these are concatenated with the joint angles (and, optionally, the tactile vector) into the multimodal feature
vector x. A contractive autoencoder whose central layer is an LSTM (optionally bidirectional, the paper's future
work) reconstructs the sequence of x; the reconstruction is split and decoded back into every signal. In
training, random modalities are zeroed at the input (ModalityDropout) while all of them must be reconstructed.

The contractive penalty is the squared Frobenius norm of the Jacobian dh/dx of the sigmoid layer
h = sigmoid(W x + b) that feeds the LSTM (Rifai et al. 2011): sum_j (h_j (1 - h_j))^2 sum_i W_ji^2, averaged over
frames. It is exact for that layer; the LSTM's own Jacobian through time has no closed form and is not penalised.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import torch
from torch import Tensor, nn

from ..config import FeatureConfig, ModelConfig


@dataclass(frozen=True)
class ModalityShapes:
    """Per-frame sizes of the signals the network reads and writes."""

    image_size: int
    n_mels: int
    audio_columns: int
    n_joints: int
    tactile_dim: int

    @classmethod
    def from_features(cls, fc: FeatureConfig) -> ModalityShapes:
        return cls(fc.image_size, fc.n_mels, fc.columns_per_frame, len(fc.joints), 2 * len(fc.drums))

    def frame_shape(self, modality: str) -> tuple[int, ...]:
        return {
            "image": (3, self.image_size, self.image_size),
            "audio": (1, self.n_mels, self.audio_columns),
            "joints": (self.n_joints,),
            "tactile": (self.tactile_dim,),
        }[modality]


# ---------------------------------------------------------------- unimodal encoders and decoders


class ImageEncoder(nn.Module):
    """(B,3,S,S) -> (B,F): stride-2 4x4 convolutions, each halving the image, then a linear layer."""

    def __init__(self, size: int, channels: Sequence[int], features: int):
        super().__init__()
        layers: list[nn.Module] = []
        c_in = 3
        for c in channels:
            layers += [nn.Conv2d(c_in, c, 4, stride=2, padding=1), nn.ReLU()]
            c_in = c
        self.conv = nn.Sequential(*layers)
        self.out_shape = (c_in, size >> len(channels), size >> len(channels))
        self.fc = nn.Linear(c_in * self.out_shape[1] * self.out_shape[2], features)

    def forward(self, x: Tensor) -> Tensor:
        return self.fc(self.conv(x).flatten(1))


class ImageDecoder(nn.Module):
    """(B,F) -> (B,3,S,S), the mirror of ImageEncoder; linear output (the targets are standardised).

    Each step doubles the size by nearest-neighbour upsampling and a 3x3 convolution ("resize-convolution"):
    no checkerboard artefacts, and on this CPU torch build about 4x faster to train than ConvTranspose2d.
    The convolutions draw the deviation from `mean_image` (the training mean, set by the trainer): most of the
    head camera's view (the kit, the torso) never moves, and a few epochs were not enough to learn it through
    the convolutions. (Starting the last convolution at zero as well left every unit before it dead in a BiLSTM.)
    """

    def __init__(self, size: int, channels: Sequence[int], features: int):
        super().__init__()
        c = list(channels)[::-1]
        self.in_shape = (c[0], size >> len(c), size >> len(c))
        self.fc = nn.Sequential(nn.Linear(features, c[0] * self.in_shape[1] * self.in_shape[2]), nn.ReLU())
        layers: list[nn.Module] = []
        for c_in, c_out in zip(c, c[1:] + [3]):
            layers += [nn.Upsample(scale_factor=2, mode="nearest"), nn.Conv2d(c_in, c_out, 3, padding=1), nn.ReLU()]
        self.deconv = nn.Sequential(*layers[:-1])  # no ReLU after the last layer
        self.mean_image = nn.Parameter(torch.zeros(3, size, size))

    def forward(self, z: Tensor) -> Tensor:
        return self.deconv(self.fc(z).view(-1, *self.in_shape)) + self.mean_image


class AudioEncoder(nn.Module):
    """(B,1,M,C) -> (B,F): convolutions that halve the mel axis and keep the C time columns, then linear."""

    def __init__(self, n_mels: int, columns: int, channels: Sequence[int], features: int):
        super().__init__()
        layers: list[nn.Module] = []
        c_in = 1
        for c in channels:
            layers += [nn.Conv2d(c_in, c, (4, 3), stride=(2, 1), padding=(1, 1)), nn.ReLU()]
            c_in = c
        self.conv = nn.Sequential(*layers)
        self.out_shape = (c_in, n_mels >> len(channels), columns)
        self.fc = nn.Linear(c_in * self.out_shape[1] * columns, features)

    def forward(self, x: Tensor) -> Tensor:
        return self.fc(self.conv(x).flatten(1))


class AudioDecoder(nn.Module):
    """(B,F) -> (B,1,M,C), the mirror of AudioEncoder (resize-convolutions along the mel axis)."""

    def __init__(self, n_mels: int, columns: int, channels: Sequence[int], features: int):
        super().__init__()
        c = list(channels)[::-1]
        self.in_shape = (c[0], n_mels >> len(c), columns)
        self.fc = nn.Sequential(nn.Linear(features, c[0] * self.in_shape[1] * columns), nn.ReLU())
        layers: list[nn.Module] = []
        for c_in, c_out in zip(c, c[1:] + [1]):
            layers += [
                nn.Upsample(scale_factor=(2, 1), mode="nearest"),
                nn.Conv2d(c_in, c_out, 3, padding=1),
                nn.ReLU(),
            ]
        self.deconv = nn.Sequential(*layers[:-1])

    def forward(self, z: Tensor) -> Tensor:
        return self.deconv(self.fc(z).view(-1, *self.in_shape))


# ---------------------------------------------------------------- fusion


def contractive_penalty(code: Tensor, weight: Tensor) -> Tensor:
    """||dh/dx||_F^2 of h = sigmoid(W x + b), from the layer's output `code` (...,H) and W (H,D); mean over frames."""
    slope = (code * (1 - code)) ** 2  # (..., H): sigmoid'(a)^2 = (h (1 - h))^2
    return (slope @ weight.pow(2).sum(dim=1)).mean()


class ContractiveLSTMAutoencoder(nn.Module):
    """(B,T,D) -> (B,T,D) through a sigmoid contractive layer, an LSTM central layer and a mirror decoder."""

    def __init__(self, dim: int, hidden: int, lstm_hidden: int, lstm_layers: int = 1, bidirectional: bool = False):
        super().__init__()
        self.encoder = nn.Linear(dim, hidden)
        self.lstm = nn.LSTM(hidden, lstm_hidden, lstm_layers, batch_first=True, bidirectional=bidirectional)
        self.latent_dim = lstm_hidden * (2 if bidirectional else 1)
        self.decoder = nn.Sequential(nn.Linear(self.latent_dim, hidden), nn.Sigmoid(), nn.Linear(hidden, dim))

    def forward(self, x: Tensor) -> tuple[Tensor, Tensor, Tensor, Tensor]:
        """Reconstruction (B,T,D), contractive code (B,T,H), LSTM output (B,T,L), contractive penalty ()."""
        code = torch.sigmoid(self.encoder(x))
        latent, _ = self.lstm(code)
        return self.decoder(latent), code, latent, contractive_penalty(code, self.encoder.weight)


class ModalityDropout(nn.Module):
    """Chooses which modalities each sequence of a batch sees: in training, with probability p a sequence gets a
    uniformly random non-empty proper subset (so every combination is trained), else all of them; in eval, all."""

    def __init__(self, n_modalities: int, p: float = 0.5):
        super().__init__()
        self.n, self.p = n_modalities, p

    def forward(
        self, batch: int, device: torch.device | str = "cpu", generator: torch.Generator | None = None
    ) -> Tensor:
        present = torch.ones(batch, self.n, dtype=torch.bool)
        if self.training and self.p > 0 and self.n > 1:
            dropped = torch.rand(batch, generator=generator) < self.p
            subsets = torch.randint(1, 2**self.n - 1, (batch,), generator=generator)  # bit masks, not 0 or all
            bits = (subsets[:, None] >> torch.arange(self.n)[None]) & 1
            present = torch.where(dropped[:, None], bits.bool(), present)
        return present.to(device)


@dataclass
class MultimodalOutput:
    reconstructions: dict[str, Tensor]  # normalised signals, (B,T,...) per modality
    features: Tensor  # (B,T,D) multimodal feature vector (after dropout/zeroing)
    reconstructed_features: Tensor  # (B,T,D)
    code: Tensor  # (B,T,H) contractive layer
    latent: Tensor  # (B,T,L) LSTM output: the fused representation (retrieval)
    contractive: Tensor  # () penalty
    present: Tensor  # (B,M) bool, which inputs the network saw


class MultimodalAutoencoder(nn.Module):
    def __init__(self, cfg: ModelConfig, shapes: ModalityShapes, modality_dropout: float = 0.5):
        super().__init__()
        self.cfg, self.shapes = cfg, shapes
        self.modalities: tuple[str, ...] = ("image", "audio", "joints") + (("tactile",) if cfg.tactile else ())
        self.image_encoder = ImageEncoder(shapes.image_size, cfg.image_channels, cfg.image_features)
        self.image_decoder = ImageDecoder(shapes.image_size, cfg.image_channels, cfg.image_features)
        self.audio_encoder = AudioEncoder(shapes.n_mels, shapes.audio_columns, cfg.audio_channels, cfg.audio_features)
        self.audio_decoder = AudioDecoder(shapes.n_mels, shapes.audio_columns, cfg.audio_channels, cfg.audio_features)
        sizes = {
            "image": cfg.image_features,
            "audio": cfg.audio_features,
            "joints": shapes.n_joints,
            "tactile": shapes.tactile_dim,
        }
        self.slices: dict[str, slice] = {}
        offset = 0
        for m in self.modalities:
            self.slices[m] = slice(offset, offset + sizes[m])
            offset += sizes[m]
        self.feature_dim = offset
        self.fusion = ContractiveLSTMAutoencoder(
            offset, cfg.fusion_hidden, cfg.lstm_hidden, cfg.lstm_layers, cfg.bidirectional
        )
        self.modality_dropout = ModalityDropout(len(self.modalities), modality_dropout)

    def _batch_shape(self, inputs: Mapping[str, Tensor]) -> tuple[int, int, torch.device]:
        given = [(m, x) for m, x in inputs.items() if x is not None and m in self.modalities]
        if not given:
            raise ValueError(f"no input among {self.modalities}")
        m, x = given[0]
        return x.shape[0], x.shape[1], x.device

    def encode(self, inputs: Mapping[str, Tensor | None], present: Tensor) -> Tensor:
        """(B,T,D) multimodal feature vectors; modality i is zeroed where present[:, i] is False."""
        b, t, device = self._batch_shape(inputs)
        parts = []
        for i, m in enumerate(self.modalities):
            keep = present[:, i].to(device)
            x = inputs.get(m)
            if x is None:
                x = torch.zeros(b, t, *self.shapes.frame_shape(m), device=device)
            if self.cfg.dropout_site == "input":
                x = x * keep.view(b, *([1] * (x.dim() - 1))).to(x.dtype)
            frames = x.reshape(b * t, *x.shape[2:])
            if m == "image":
                f = self.image_encoder(frames)
            elif m == "audio":
                f = self.audio_encoder(frames)
            else:
                f = frames
            f = f.view(b, t, -1)
            if self.cfg.dropout_site == "features":
                f = f * keep.view(b, 1, 1).to(f.dtype)
            parts.append(f)
        return torch.cat(parts, dim=-1)

    def decode(self, features: Tensor) -> dict[str, Tensor]:
        """Every modality's normalised signal (B,T,...) from multimodal feature vectors (B,T,D)."""
        b, t = features.shape[:2]
        out = {}
        for m in self.modalities:
            f = features[..., self.slices[m]].reshape(b * t, -1)
            if m == "image":
                y = self.image_decoder(f)
            elif m == "audio":
                y = self.audio_decoder(f)
            else:
                y = f
            out[m] = y.view(b, t, *self.shapes.frame_shape(m))
        return out

    def forward(self, inputs: Mapping[str, Tensor | None], present: Tensor | None = None) -> MultimodalOutput:
        """inputs: normalised (B,T,...) tensors by modality; a missing or None modality counts as absent.
        present: (B,M) bool, which modalities each sequence sees; by default ModalityDropout chooses
        (all of those given, in eval mode)."""
        b, _, device = self._batch_shape(inputs)
        if present is None:
            present = self.modality_dropout(b, device)
        given = torch.tensor([inputs.get(m) is not None for m in self.modalities], device=present.device)
        present = present & given[None]
        x = self.encode(inputs, present)
        x_hat, code, latent, penalty = self.fusion(x)
        return MultimodalOutput(self.decode(x_hat), x, x_hat, code, latent, penalty, present)


def reconstruction_losses(output: MultimodalOutput, targets: Mapping[str, Tensor]) -> dict[str, Tensor]:
    """MSE per modality between reconstruction and the full (never dropped) target."""
    return {m: torch.mean((y - targets[m]) ** 2) for m, y in output.reconstructions.items()}


def total_loss(losses: Mapping[str, Tensor], contractive: Tensor, contractive_weight: float) -> Tensor:
    """The paper's loss: the mean of the per-modality MSEs, equally weighted, plus the contractive penalty."""
    return torch.stack(list(losses.values())).mean() + contractive_weight * contractive


def parameter_count(model: nn.Module) -> int:
    return sum(p.numel() for p in model.parameters())
