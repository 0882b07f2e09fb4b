"""Trains an event network (nets.event_net): the head camera's video, or the audio, to per-frame drum events.

    python -m drum_learning.train_events --bags results/demo/dataset --modality image \\
        --split-of results/demo/model.pt --out results/demo/event_net_image.pt [--epochs 4] [--image-size 64]

With --split-of, the trials are split as that autoencoder's checkpoint split them (so that its held-out tabs stay
held out here too) and read with its features (its image size replaced by --image-size for video); without, they
are split by tab as the autoencoder's trainer would (--val-fraction, --test-fraction, --split-seed). The checkpoint
of the epoch with the lowest validation loss is written to --out (OUT.partial, then renamed).
"""

from __future__ import annotations

import argparse
import dataclasses
import logging
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from .config import ConfigError, FeatureConfig, from_dict
from .data.trials import Split, Trial, load_trials, split_by_tab, window_starts
from .io.bagreader import BagError
from .io.checkpoint import CheckpointError, load_checkpoint
from .nets.event_net import (
    DEFAULT_CHANNELS,
    EVENT_MODALITIES,
    EventModel,
    EventNet,
    EventNetConfig,
    EventNetError,
    InputScale,
    event_targets,
    frame_inputs,
    frame_shape_of,
    signal_of,
)
from .train import TrainError, pick_device, setup_logging

log = logging.getLogger("drum_learning.train_events")


@dataclasses.dataclass
class EventTrainOptions:
    bags: list[Path]
    out: Path
    net: EventNetConfig = dataclasses.field(default_factory=EventNetConfig)
    cache_dir: Path = Path("results/cache/trials")
    split_of: Path | None = None  # an autoencoder checkpoint whose split and features are used
    features: FeatureConfig | None = None  # without split_of: the frames to read (default FeatureConfig())
    image_size: int = 64
    val_fraction: float = 0.1
    test_fraction: float = 0.15
    split_seed: int = 0
    jobs: int = 1
    threads: int = 0
    device: str = "auto"
    progress: bool = True


def features_and_split(o: EventTrainOptions) -> tuple[FeatureConfig, Split | None]:
    features, split = o.features or FeatureConfig(), None
    if o.split_of is not None:
        _, tree = load_checkpoint(o.split_of)
        if "split" not in tree or "config" not in tree:
            raise TrainError(f"{o.split_of}: not an autoencoder checkpoint (no split); --split-of wants one")
        features = from_dict(FeatureConfig, tree["config"]["features"])
        split = Split(**tree["split"])
    if o.net.modality == "image":
        features = dataclasses.replace(features, image_size=o.image_size)
    return features, split


class Windows:
    """Training windows of `window` frames every `stride` over trials, as (input, contact, speed) batches; the
    input of a window is made when it is drawn (a trial's video as float input would take gigabytes)."""

    def __init__(self, trials: Sequence[Trial], modality: str, scale: InputScale, window: int, stride: int):
        self.modality, self.scale, self.window = modality, scale, window
        self.items = [(signal_of(t, modality), *event_targets(t)) for t in trials]
        self.index = [
            (i, s)
            for i, (signal, _, _) in enumerate(self.items)
            for s in window_starts(signal.shape[0], window, stride)
        ]

    def __len__(self) -> int:
        return len(self.index)

    def batch(self, picks: Sequence[int], device: torch.device) -> tuple[torch.Tensor, ...]:
        xs, contacts, speeds = [], [], []
        for k in picks:
            i, s = self.index[k]
            signal, contact, speed = self.items[i]
            before = 1 if s > 0 else 0  # the frame before, for the first frame's difference
            xs.append(frame_inputs(signal[s - before : s + self.window], self.modality, self.scale)[before:])
            contacts.append(contact[s : s + self.window])
            speeds.append(speed[s : s + self.window])
        return tuple(torch.from_numpy(np.stack(p)).to(device) for p in (xs, contacts, speeds))


def event_loss(out: torch.Tensor, contact: torch.Tensor, speed: torch.Tensor, contact_weight: float) -> torch.Tensor:
    """BCE of the contact logits (contact frames weighted), plus the speed error at contact frames."""
    d = contact.shape[-1]
    bce = nn.functional.binary_cross_entropy_with_logits(
        out[..., :d], contact, pos_weight=torch.tensor(contact_weight, device=out.device)
    )
    speed_err = ((out[..., d:] - speed) ** 2 * contact).sum() / contact.sum().clamp(min=1.0)
    return bce + speed_err


def mean_loss(net: EventNet, windows: Windows, cfg: EventNetConfig, device: torch.device) -> float:
    net.eval()
    total, n = 0.0, 0
    with torch.no_grad():
        for b in range(0, len(windows), cfg.batch_size):
            picks = list(range(b, min(len(windows), b + cfg.batch_size)))
            x, contact, speed = windows.batch(picks, device)
            total += float(event_loss(net(x), contact, speed, cfg.contact_weight)) * len(picks)
            n += len(picks)
    net.train()
    return total / max(n, 1)


def train_events(o: EventTrainOptions) -> dict[str, Any]:
    """Trains as o says; writes the best checkpoint to o.out; returns a summary."""
    from tqdm import tqdm

    cfg = o.net
    if cfg.modality not in EVENT_MODALITIES:
        raise EventNetError(f"unknown modality {cfg.modality!r} (known: {', '.join(EVENT_MODALITIES)})")
    torch.manual_seed(cfg.seed)
    rng = np.random.default_rng(cfg.seed)
    if o.threads:
        torch.set_num_threads(o.threads)
    device = pick_device(o.device)
    features, split = features_and_split(o)
    loaded = load_trials(o.bags, o.cache_dir, features, o.jobs, o.progress)
    if not loaded.trials:
        raise TrainError(f"no usable trial in {[str(b) for b in o.bags]} ({len(loaded.skipped)} bag(s) skipped)")
    if split is None:
        split = split_by_tab([t.title for t in loaded.trials], o.val_fraction, o.test_fraction, o.split_seed)
    train_trials, val_trials = split.select(loaded.trials, "train"), split.select(loaded.trials, "val")
    if not train_trials:
        raise TrainError("no trial of a training tab")
    scale = InputScale.fit(train_trials, cfg.modality)
    train_set = Windows(train_trials, cfg.modality, scale, cfg.window, cfg.stride)
    val_set = Windows(val_trials, cfg.modality, scale, cfg.window, cfg.window) if val_trials else None
    if not len(train_set):
        raise TrainError(f"every training trial is shorter than a window of {cfg.window} frames")
    net = EventNet(cfg, frame_shape_of(features, cfg.modality), len(features.drums)).to(device)
    optimizer = torch.optim.Adam(net.parameters(), lr=cfg.lr)
    log.info(
        "%s event network: %d parameters on %s x%d thread(s); %d training windows of %d frames from %d trial(s), "
        "%d validation trial(s)",
        cfg.modality,
        sum(p.numel() for p in net.parameters()),
        device,
        torch.get_num_threads(),
        len(train_set),
        cfg.window,
        len(train_trials),
        len(val_trials),
    )
    history, best = [], float("inf")
    for epoch in range(1, cfg.epochs + 1):
        started = time.perf_counter()
        order = rng.permutation(len(train_set))
        batches = [order[b : b + cfg.batch_size] for b in range(0, len(order), cfg.batch_size)]
        total = 0.0
        for picks in tqdm(
            batches,
            desc=f"{cfg.modality} events, epoch {epoch}/{cfg.epochs}",
            leave=False,
            disable=not o.progress,
            dynamic_ncols=True,
        ):
            x, contact, speed = train_set.batch(picks, device)
            loss = event_loss(net(x), contact, speed, cfg.contact_weight)
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            optimizer.step()
            total += float(loss) * len(picks)
        row = {"epoch": epoch, "train_loss": total / len(train_set), "seconds": round(time.perf_counter() - started, 1)}
        if val_set is not None and len(val_set):
            row["val_loss"] = mean_loss(net, val_set, cfg, device)
        history.append(row)
        score = row.get("val_loss", row["train_loss"])
        if score < best:
            best = score
            EventModel(net, cfg, features, scale, split, epoch, device).save(o.out, {"history": history})
        log.info(
            "%s events, epoch %d: %s",
            cfg.modality,
            epoch,
            ", ".join(f"{k} {v:.4g}" for k, v in row.items() if k != "epoch"),
        )
    return {"out": str(o.out), "best": best, "history": history, "split": dataclasses.asdict(split)}


def parse_args(argv: Sequence[str] | None) -> EventTrainOptions:
    p = argparse.ArgumentParser(
        prog="python -m drum_learning.train_events",
        description=__doc__.split("\n\n")[0],
        epilog="\n\n".join(__doc__.split("\n\n")[1:]),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    d, n = EventTrainOptions([], Path()), EventNetConfig()
    p.add_argument("--bags", type=Path, nargs="+", required=True, help="bag files or folders searched for *.bag")
    p.add_argument("--out", type=Path, required=True, help="the checkpoint to write")
    p.add_argument("--modality", choices=EVENT_MODALITIES, default=n.modality, help="input (default %(default)s)")
    p.add_argument("--split-of", type=Path, help="an autoencoder checkpoint: use its split and features")
    p.add_argument("--cache-dir", type=Path, default=d.cache_dir, help="trial cache (default %(default)s)")
    p.add_argument("--image-size", type=int, default=d.image_size, help="video frames, pixels (default %(default)s)")
    p.add_argument("--epochs", type=int, default=n.epochs, help="default %(default)s")
    p.add_argument("--lr", type=float, default=n.lr, help="default %(default)s")
    p.add_argument(
        "--channels",
        type=lambda t: tuple(int(c) for c in t.split(",") if c),
        metavar="C,C,...",
        help=f"one stride-2 convolution per entry, '' for none (default per modality: {DEFAULT_CHANNELS})",
    )
    p.add_argument("--window", type=int, default=n.window, help="frames per training window (default %(default)s)")
    p.add_argument("--stride", type=int, default=n.stride, help="frames between windows (default %(default)s)")
    p.add_argument("--seed", type=int, default=n.seed, help="default %(default)s")
    p.add_argument(
        "--val-fraction", type=float, default=d.val_fraction, help="without --split-of (default %(default)s)"
    )
    p.add_argument(
        "--test-fraction", type=float, default=d.test_fraction, help="without --split-of (default %(default)s)"
    )
    p.add_argument("--split-seed", type=int, default=d.split_seed, help="without --split-of (default %(default)s)")
    p.add_argument("-j", "--jobs", type=int, default=d.jobs, help="processes reading bags into the cache")
    p.add_argument("--threads", type=int, default=d.threads, help="torch CPU threads (0: torch's default)")
    p.add_argument("--device", default=d.device, help="auto | cpu | cuda | cuda:N (default %(default)s)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    a = p.parse_args(argv)
    if a.epochs < 1:
        p.error("--epochs must be at least 1")
    net = dataclasses.replace(
        n,
        modality=a.modality,
        epochs=a.epochs,
        lr=a.lr,
        window=a.window,
        stride=a.stride,
        seed=a.seed,
        channels=DEFAULT_CHANNELS[a.modality] if a.channels is None else a.channels,
    )
    return EventTrainOptions(
        a.bags,
        a.out,
        net,
        a.cache_dir,
        split_of=a.split_of,
        image_size=a.image_size,
        val_fraction=a.val_fraction,
        test_fraction=a.test_fraction,
        split_seed=a.split_seed,
        jobs=a.jobs,
        threads=a.threads,
        device=a.device,
        progress=not a.no_progress,
    )


def main(argv: Sequence[str] | None = None) -> int:
    setup_logging("train_events")
    opts = parse_args(argv)
    try:
        summary = train_events(opts)
    except (TrainError, EventNetError, ConfigError, CheckpointError, BagError) as err:
        print(f"train_events: error: {err}", file=sys.stderr)
        return 1
    log.info("done: best loss %.4g; %s", summary["best"], summary["out"])
    return 0


if __name__ == "__main__":
    sys.exit(main())
