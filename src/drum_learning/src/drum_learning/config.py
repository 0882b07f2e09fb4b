"""Configuration dataclasses of the learning jobs, and their command-line and YAML forms.

Every field of FeatureConfig, ModelConfig and TrainConfig has a unique name, so each becomes one flag
(`lstm_hidden` -> `--lstm-hidden`). A YAML file may be flat or nested (`features:`, `model:`); values given on
the command line override it, and it overrides the defaults.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import typing
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

from .io.bagreader import ARM_JOINTS

DRUM_CODES: tuple[str, ...] = ("SD", "HH", "CC", "RC", "T1", "T2")
MODALITIES: tuple[str, ...] = ("image", "audio", "joints", "tactile")


@dataclass
class FeatureConfig:
    """How a bag becomes per-frame arrays (changing any of these makes a new cache entry)."""

    image_size: int = 64  # frames are resized to image_size x image_size
    n_mels: int = 64  # log-mel bands per audio column
    columns_per_frame: int = 4  # log-mel columns per camera frame
    n_fft: int = 1024  # FFT window of a log-mel column, samples
    f_min: float = 30.0  # mel band, Hz
    f_max: float = 16000.0
    drums: tuple[str, ...] = DRUM_CODES  # order of the per-drum tactile columns
    joints: tuple[str, ...] = ARM_JOINTS  # order of the joint-angle columns
    frame_rate: float = 50.0  # frames per second when there is no camera (audio-only inference)
    require_trial_done: bool = True  # a bag without /drum_sim/trial_done is an incomplete recording


@dataclass
class ModelConfig:
    """The integration network (see nets.autoencoder.MultimodalAutoencoder)."""

    image_channels: tuple[int, ...] = (16, 32, 64, 64)  # one stride-2 conv per entry
    image_features: int = 64
    audio_channels: tuple[int, ...] = (16, 32, 32)  # one stride-2 (mel axis) conv per entry
    audio_features: int = 32
    fusion_hidden: int = 128  # the contractive (sigmoid) layer around the LSTM
    lstm_hidden: int = 128
    lstm_layers: int = 1
    bidirectional: bool = False  # the paper's future work: motion must start before the sound
    tactile: bool = False  # per-frame contacts and impact speeds as a fourth modality
    dropout_site: str = "input"  # where a dropped modality is zeroed: "input" (the paper) or "features"


@dataclass
class TrainConfig:
    bags: list[str] = field(default_factory=list)  # bag files or folders searched for *.bag
    cache_dir: str = "results/cache/trials"
    out_dir: str = "results/train/default"
    val_fraction: float = 0.15  # of the tabs (titles), not of the trials
    test_fraction: float = 0.15
    split_seed: int = 0
    val_tabs: list[str] = field(default_factory=list)  # titles forced into the validation split
    test_tabs: list[str] = field(default_factory=list)  # titles forced into the test split
    window: int = 32  # frames per training sequence
    stride: int = 16  # frames between the starts of consecutive windows
    batch_size: int = 16
    epochs: int = 20
    lr: float = 1e-3
    weight_decay: float = 0.0
    grad_clip: float = 1.0  # max gradient norm (0: off); LSTMs like it
    modality_dropout: float = 0.5  # share of sequences trained with a random proper subset of modalities
    tactile_scale: str = "max"  # tactile normalisation: "max" (contacts 1, speeds by the largest) or "rms"
    # (each column by its RMS, so that sparse contacts weigh in the loss)
    contractive_weight: float = 0.01
    seed: int = 0
    device: str = "auto"  # auto | cpu | cuda | cuda:N
    threads: int = 0  # torch CPU threads per process; 0: all cores / processes per node
    jobs: int = 1  # processes reading bags into the cache
    max_steps_per_epoch: int = 0  # 0: whole epochs; else a cap (smoke tests)
    progress: bool = True
    resume: str = ""  # "", "auto" (out_dir/checkpoint_last.pt if any) or a checkpoint path
    features: FeatureConfig = field(default_factory=FeatureConfig)
    model: ModelConfig = field(default_factory=ModelConfig)


SECTIONS = {"features": FeatureConfig, "model": ModelConfig}
C = TypeVar("C")


class ConfigError(ValueError):
    pass


def _leaf_fields(cls: type[Any]) -> dict[str, tuple[str | None, Any]]:
    """name -> (section or None, type) for every non-section field of TrainConfig and its sections."""
    out: dict[str, tuple[str | None, Any]] = {}
    for section, c in [(None, TrainConfig)] + list(SECTIONS.items()):
        hints = typing.get_type_hints(c)
        for f in dataclasses.fields(c):
            if f.name in SECTIONS:
                continue
            if f.name in out:
                raise AssertionError(f"config field {f.name} is defined twice")
            out[f.name] = (section, hints[f.name])
    return out


LEAF_FIELDS = _leaf_fields(TrainConfig)


def _coerce(name: str, kind: Any, value: Any) -> Any:
    origin = typing.get_origin(kind)
    if origin in (list, tuple):
        if isinstance(value, (str, int, float)):
            value = [value]
        element = typing.get_args(kind)[0]
        items = [_coerce(name, element, v) for v in value]
        return tuple(items) if origin is tuple else items
    if kind is bool:
        if isinstance(value, str) and value.lower() in ("true", "false", "yes", "no", "1", "0"):
            return value.lower() in ("true", "yes", "1")
        if not isinstance(value, bool):
            raise ConfigError(f"{name}: expected true or false, got {value!r}")
        return value
    try:
        return kind(value)
    except (TypeError, ValueError):
        raise ConfigError(f"{name}: expected {kind.__name__}, got {value!r}") from None


def flatten(values: dict[str, Any], where: str = "config") -> dict[str, Any]:
    """A nested or flat mapping (as in YAML) to flat field names, checking that every key is known."""
    flat: dict[str, Any] = {}
    for key, value in values.items():
        key = str(key).replace("-", "_")
        if key in SECTIONS:
            if not isinstance(value, dict):
                raise ConfigError(f"{where}: {key} must be a mapping")
            for k, v in value.items():
                k = str(k).replace("-", "_")
                if LEAF_FIELDS.get(k, (None,))[0] != key:
                    raise ConfigError(f"{where}: unknown field {key}.{k}")
                flat[k] = v
        elif key in LEAF_FIELDS:
            flat[key] = value
        else:
            raise ConfigError(f"{where}: unknown field {key}")
    return flat


def build_config(flat: dict[str, Any], base: TrainConfig | None = None) -> TrainConfig:
    """TrainConfig from base (default: the defaults) with the given flat fields replaced."""
    cfg = dataclasses.replace(base) if base is not None else TrainConfig()
    cfg.features = dataclasses.replace(cfg.features)
    cfg.model = dataclasses.replace(cfg.model)
    for name, value in flat.items():
        section, kind = LEAF_FIELDS[name]
        target = cfg if section is None else getattr(cfg, section)
        setattr(target, name, _coerce(name, kind, value))
    validate(cfg)
    return cfg


def validate(cfg: TrainConfig) -> None:
    problems = []
    if cfg.window < 1 or cfg.stride < 1 or cfg.batch_size < 1:
        problems.append("window, stride and batch_size must be positive")
    if not 0 <= cfg.modality_dropout <= 1:
        problems.append("modality_dropout must be in [0, 1]")
    if not (0 <= cfg.val_fraction < 1 and 0 <= cfg.test_fraction < 1 and cfg.val_fraction + cfg.test_fraction < 1):
        problems.append("val_fraction + test_fraction must leave tabs for training")
    if cfg.features.image_size % (2 ** len(cfg.model.image_channels)):
        problems.append(
            f"image_size {cfg.features.image_size} is not divisible by 2^{len(cfg.model.image_channels)} "
            "(one halving per image_channels entry)"
        )
    if cfg.features.n_mels % (2 ** len(cfg.model.audio_channels)):
        problems.append(
            f"n_mels {cfg.features.n_mels} is not divisible by 2^{len(cfg.model.audio_channels)} "
            "(one halving per audio_channels entry)"
        )
    if cfg.tactile_scale not in ("max", "rms"):
        problems.append(f"tactile_scale {cfg.tactile_scale!r} is not max or rms")
    if cfg.model.dropout_site not in ("input", "features"):
        problems.append(f"dropout_site {cfg.model.dropout_site!r} is not input or features")
    if problems:
        raise ConfigError("; ".join(problems))


def to_dict(obj: Any) -> Any:
    """A config as plain JSON/YAML types (tuples become lists)."""
    return json.loads(json.dumps(dataclasses.asdict(obj)))


def from_dict(cls: type[C], values: dict[str, Any]) -> C:
    """A FeatureConfig, ModelConfig or TrainConfig from to_dict's output."""
    if cls is TrainConfig:
        return build_config(flatten(values))  # type: ignore[return-value]
    hints = typing.get_type_hints(cls)
    known = {f.name for f in dataclasses.fields(cls)}
    unknown = set(values) - known
    if unknown:
        raise ConfigError(f"{cls.__name__}: unknown field(s) {sorted(unknown)}")
    return cls(**{k: _coerce(k, hints[k], v) for k, v in values.items()})


def load_yaml(path: Path) -> dict[str, Any]:
    import yaml

    try:
        values = yaml.safe_load(Path(path).read_text()) or {}
    except (OSError, yaml.YAMLError) as err:
        raise ConfigError(f"{path}: {err}") from None
    if not isinstance(values, dict):
        raise ConfigError(f"{path}: expected a mapping of config fields")
    return flatten(values, str(path))


def add_config_arguments(parser: argparse.ArgumentParser, only: Sequence[str] = ()) -> None:
    """One flag per config field (or per field named in `only`, where a section name stands for all its fields).

    Defaults are suppressed so that only the flags given override the YAML file.
    """
    parser.add_argument("--config", type=Path, help="YAML file of config fields (flat or nested by section)")
    defaults = TrainConfig()
    titles = {
        None: "training",
        "features": "features (how bags become frames; part of the cache key)",
        "model": "model",
    }
    groups: dict[str | None, argparse._ArgumentGroup] = {}
    for name, (section, kind) in LEAF_FIELDS.items():
        if only and name not in only and section not in only:
            continue
        if section not in groups:
            groups[section] = parser.add_argument_group(titles[section])
        default = getattr(defaults if section is None else getattr(defaults, section), name)
        flag = "--" + name.replace("_", "-")
        help_text = f"default: {default!r}"
        origin = typing.get_origin(kind)
        group = groups[section]
        if kind is bool:
            group.add_argument(flag, action=argparse.BooleanOptionalAction, default=argparse.SUPPRESS, help=help_text)
        elif origin in (list, tuple):
            group.add_argument(
                flag,
                nargs="*",
                type=typing.get_args(kind)[0],
                default=argparse.SUPPRESS,
                metavar=name.upper(),
                help=help_text,
            )
        else:
            group.add_argument(flag, type=kind, default=argparse.SUPPRESS, metavar=name.upper(), help=help_text)


def config_from_args(args: argparse.Namespace) -> TrainConfig:
    """Defaults, then the --config YAML, then the flags given."""
    flat: dict[str, Any] = load_yaml(args.config) if getattr(args, "config", None) else {}
    flat.update({k: v for k, v in vars(args).items() if k in LEAF_FIELDS})
    return build_config(flat)
