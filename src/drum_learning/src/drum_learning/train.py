"""Trains the multimodal integration network on trial bags.

    python -m drum_learning.train --bags DIR [--config train.yaml] [--epochs N] ...     (scripts/train.sh)
    python -m torch.distributed.run --nproc_per_node 2 -m drum_learning.train ...      (data parallel)

Writes into --out-dir: config.yaml (the resolved config), split.json (tabs per split, skipped bags),
loss_log.csv and loss_curve.png (one row / point per epoch), checkpoint_last.pt and checkpoint_best.pt (lowest
validation loss, or training loss without a validation split). Every file is written as *.partial and renamed.

Randomness comes from (seed, epoch, rank) only: the model's initialisation from the seed, the window order of
an epoch from seed + epoch (DistributedSampler), the modality dropout of an epoch from a generator seeded with
(seed, epoch, rank). So `--resume` continues exactly where an uninterrupted run would be.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import io
import json
import logging
import math
import os
import random
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
import torch.distributed as dist
from torch import nn
from torch.utils.data import DataLoader, DistributedSampler

from .config import ConfigError, TrainConfig, add_config_arguments, build_config, flatten, from_dict, load_yaml, to_dict
from .data.trials import Normalizer, Split, TrialDataset, load_trials, mean_image, split_by_tab
from .io.bagreader import BagError
from .io.checkpoint import CheckpointError, load_checkpoint, save_checkpoint
from .nets.autoencoder import ModalityShapes, MultimodalAutoencoder, parameter_count, reconstruction_losses, total_loss

log = logging.getLogger("drum_learning.train")

LAST, BEST = "checkpoint_last.pt", "checkpoint_best.pt"
LOG_CSV, CURVE_PNG = "loss_log.csv", "loss_curve.png"


class TrainError(Exception):
    pass


# ---------------------------------------------------------------- processes and devices


@dataclass
class Processes:
    """This process's place in a (torchrun) data-parallel group; one process without torchrun."""

    rank: int
    world_size: int
    local_rank: int
    local_world_size: int
    device: torch.device

    @property
    def main(self) -> bool:
        return self.rank == 0

    def barrier(self) -> None:
        if self.world_size > 1:
            dist.barrier()


def pick_device(name: str, local_rank: int = 0) -> torch.device:
    if name == "auto":
        name = "cuda" if torch.cuda.is_available() else "cpu"
    if name == "cuda":
        name = f"cuda:{local_rank}"
    device = torch.device(name)
    if device.type == "cuda" and not torch.cuda.is_available():
        raise TrainError(f"device {name} asked for, but CUDA is not available")
    return device


def start_processes(cfg: TrainConfig) -> Processes:
    world = int(os.environ.get("WORLD_SIZE", "1"))
    local_rank = int(os.environ.get("LOCAL_RANK", "0"))
    procs = Processes(
        int(os.environ.get("RANK", "0")),
        world,
        local_rank,
        int(os.environ.get("LOCAL_WORLD_SIZE", "1")),
        pick_device(cfg.device, local_rank),
    )
    if procs.device.type == "cuda":
        torch.cuda.set_device(procs.device)
    if world > 1 and not dist.is_initialized():
        dist.init_process_group("nccl" if procs.device.type == "cuda" else "gloo")
    return procs


def cpu_threads(cfg: TrainConfig, procs: Processes) -> int:
    """cfg.threads, or this machine's cores shared among the processes torchrun started on it."""
    if cfg.threads > 0:
        return cfg.threads
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    return max(1, cores // procs.local_world_size)


def epoch_seed(seed: int, epoch: int, rank: int) -> int:
    return (seed * 1_000_003 + epoch * 10_007 + rank) % (2**62)


# ---------------------------------------------------------------- data


@dataclass
class PreparedData:
    train: TrialDataset
    val: TrialDataset | None
    split: Split
    normalizer: Normalizer
    skipped: list[str]


def prepare_data(
    cfg: TrainConfig, procs: Processes, split: Split | None = None, normalizer: Normalizer | None = None
) -> PreparedData:
    """Trials of the bags (the main process fills the cache first), split by tab, normalised by the training split."""
    if procs.main:
        loaded = load_trials(cfg.bags, cfg.cache_dir, cfg.features, cfg.jobs, cfg.progress)
    procs.barrier()
    if not procs.main:
        loaded = load_trials(cfg.bags, cfg.cache_dir, cfg.features, 1, progress=False)
    if not loaded.trials:
        raise TrainError(f"no usable trial in {cfg.bags} ({len(loaded.skipped)} bag(s) skipped)")
    titles = [t.title for t in loaded.trials]
    if split is None:
        split = split_by_tab(titles, cfg.val_fraction, cfg.test_fraction, cfg.split_seed, cfg.val_tabs, cfg.test_tabs)
    else:
        new = sorted(set(titles) - set(split.train + split.val + split.test))
        if new and procs.main:
            log.warning("resuming: %d tab(s) not in the checkpoint's split are left out: %s", len(new), new)
    train_trials = split.select(loaded.trials, "train")
    if not train_trials:
        raise TrainError("no trial of a training tab")
    normalizer = normalizer or Normalizer.fit(train_trials, cfg.tactile_scale)
    train_set = TrialDataset(train_trials, normalizer, cfg.window, cfg.stride, cfg.model.tactile)
    if len(train_set) == 0:
        raise TrainError(f"every training trial is shorter than a window of {cfg.window} frames")
    val_trials = split.select(loaded.trials, "val")
    val_set = TrialDataset(val_trials, normalizer, cfg.window, cfg.window, cfg.model.tactile) if val_trials else None
    if procs.main:
        n = {k: len(split.select(loaded.trials, k)) for k in ("train", "val", "test")}
        log.info(
            "trials: %d train, %d val, %d test (tabs: %d/%d/%d); %d training windows of %d frames",
            n["train"],
            n["val"],
            n["test"],
            len(split.train),
            len(split.val),
            len(split.test),
            len(train_set),
            cfg.window,
        )
    return PreparedData(
        train_set,
        val_set if val_set is not None and len(val_set) else None,
        split,
        normalizer,
        [str(e) for e in loaded.skipped],
    )


# ---------------------------------------------------------------- model and steps


def build_model(cfg: TrainConfig) -> MultimodalAutoencoder:
    return MultimodalAutoencoder(cfg.model, ModalityShapes.from_features(cfg.features), cfg.modality_dropout)


class Meter:
    """Sums of per-batch values weighted by batch size; means over every process."""

    def __init__(self) -> None:
        self.sums: dict[str, float] = {}
        self.count = 0

    def add(self, values: dict[str, float], n: int) -> None:
        for k, v in values.items():
            self.sums[k] = self.sums.get(k, 0.0) + v * n
        self.count += n

    def means(self, procs: Processes | None = None) -> dict[str, float]:
        keys = sorted(self.sums)
        if procs is not None and procs.world_size > 1:
            t = torch.tensor([self.sums[k] for k in keys] + [float(self.count)], dtype=torch.float64)
            dist.all_reduce(t)  # gloo and nccl both reduce float64 on CPU / GPU tensors alike
            return {k: float(t[i] / t[-1]) for i, k in enumerate(keys)}
        return {k: self.sums[k] / max(self.count, 1) for k in keys}


def to_device(batch: dict[str, torch.Tensor], device: torch.device) -> dict[str, torch.Tensor]:
    return {k: v.to(device, non_blocking=True) for k, v in batch.items()}


def batch_losses(
    model: nn.Module,
    module: MultimodalAutoencoder,
    batch: dict[str, torch.Tensor],
    cfg: TrainConfig,
    generator: torch.Generator | None,
) -> tuple[torch.Tensor, dict[str, float]]:
    """The training loss of a batch (modality dropout drawn from `generator`) and its parts as floats."""
    b = next(iter(batch.values())).shape[0]
    present = module.modality_dropout(b, next(iter(batch.values())).device, generator)
    out = model(batch, present)
    losses = reconstruction_losses(out, batch)
    loss = total_loss(losses, out.contractive, cfg.contractive_weight)
    parts = {m: float(v.detach()) for m, v in losses.items()}
    parts.update(loss=float(loss.detach()), contractive=float(out.contractive.detach()))
    return loss, parts


@torch.no_grad()
def evaluate(
    module: MultimodalAutoencoder, dataset: TrialDataset, cfg: TrainConfig, device: torch.device
) -> dict[str, float]:
    """Losses with every input, and the RMSE (rad) of the joint angles generated from audio alone."""
    was_training = module.training
    module.eval()
    meter = Meter()
    joints_std = torch.tensor(dataset.normalizer.joints_std, dtype=torch.float32, device=device)
    for batch in DataLoader(dataset, batch_size=cfg.batch_size, shuffle=False):
        batch = to_device(batch, device)
        out = module(batch)
        losses = reconstruction_losses(out, batch)
        parts = {m: float(v) for m, v in losses.items()}
        parts.update(
            loss=float(total_loss(losses, out.contractive, cfg.contractive_weight)), contractive=float(out.contractive)
        )
        from_audio = module({"audio": batch["audio"]}).reconstructions["joints"]
        parts["audio_to_joints_mse_rad2"] = float((((from_audio - batch["joints"]) * joints_std) ** 2).mean())
        meter.add(parts, next(iter(batch.values())).shape[0])
    module.train(was_training)
    means = meter.means()
    means["audio_to_joints_rmse_rad"] = math.sqrt(means.pop("audio_to_joints_mse_rad2"))
    return means


# ---------------------------------------------------------------- outputs


def write_atomic(path: Path, content: bytes | str) -> None:
    partial = path.with_name(path.name + ".partial")
    partial.write_bytes(content.encode() if isinstance(content, str) else content)
    os.replace(partial, path)


def write_loss_log(out_dir: Path, history: list[dict[str, Any]]) -> None:
    columns: list[str] = []
    for row in history:
        columns += [k for k in row if k not in columns]
    text = io.StringIO()
    writer = csv.DictWriter(text, fieldnames=columns, restval="")
    writer.writeheader()
    writer.writerows(history)
    write_atomic(out_dir / LOG_CSV, text.getvalue())


def plot_loss_curve(out_dir: Path, history: list[dict[str, Any]], modalities: Sequence[str]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator

    epochs = [r["epoch"] for r in history]

    def series(key: str) -> list[float]:
        return [r.get(key, float("nan")) for r in history]

    fig, axes = plt.subplots(1, 3, figsize=(14, 4))
    axes[0].plot(epochs, series("train_loss"), "o-", label="train")
    if any("val_loss" in r for r in history):
        axes[0].plot(epochs, series("val_loss"), "s--", label="validation")
    axes[0].set(title="loss (mean of modality MSEs + contractive)", xlabel="epoch", yscale="log")
    for i, m in enumerate(modalities):
        colour = f"C{i}"
        axes[1].plot(epochs, series(f"train_{m}"), "-", color=colour, label=f"{m} train")
        if any(f"val_{m}" in r for r in history):
            axes[1].plot(epochs, series(f"val_{m}"), "--", color=colour, label=f"{m} val")
    axes[1].set(title="reconstruction MSE per modality (normalised)", xlabel="epoch", yscale="log")
    if any("val_audio_to_joints_rmse_rad" in r for r in history):
        axes[2].plot(epochs, series("val_audio_to_joints_rmse_rad"), "o-", color="C3")
    axes[2].set(title="validation: joints from audio alone, RMSE (rad)", xlabel="epoch")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8)
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=90)
    plt.close(fig)
    write_atomic(out_dir / CURVE_PNG, buffer.getvalue())


def checkpoint_tree(
    cfg: TrainConfig,
    prepared: PreparedData,
    epoch: int,
    step: int,
    optimizer: torch.optim.Optimizer,
    history: list[dict[str, Any]],
    best: float,
    n_params: int,
) -> dict[str, Any]:
    return {
        "config": to_dict(cfg),
        "shapes": dataclasses.asdict(ModalityShapes.from_features(cfg.features)),
        "normalizer": prepared.normalizer.to_dict(),
        "split": dataclasses.asdict(prepared.split),
        "epoch": epoch,
        "step": step,
        "optimizer": optimizer.state_dict(),
        "history": history,
        "best": best,
        "parameters": n_params,
        "torch": torch.__version__,
    }


# ---------------------------------------------------------------- resuming


def resume_path(cfg: TrainConfig) -> Path | None:
    if not cfg.resume:
        return None
    if cfg.resume == "auto":
        path = Path(cfg.out_dir) / LAST
        return path if path.is_file() else None
    return Path(cfg.resume)


def resolve_config(flat: dict[str, Any]) -> TrainConfig:
    """The run's config: defaults < YAML < flags; when resuming, the checkpoint's config < YAML < flags.

    A resumed run may change how long and where it runs, not what it learns from or with.
    """
    cfg = build_config(flat)
    path = resume_path(cfg)
    if path is None:
        return cfg
    _, tree = load_checkpoint(path)
    base = from_dict(TrainConfig, tree["config"])
    resumed = build_config(flat, base)
    for section in ("features", "model"):
        if getattr(resumed, section) != getattr(base, section):
            raise ConfigError(f"{path}: the {section} config differs from the checkpoint's; resume without changing it")
    return resumed


# ---------------------------------------------------------------- the loop


def train(cfg: TrainConfig) -> dict[str, Any]:
    """Trains (or resumes) as cfg says; returns a summary. Call from one process or from each torchrun process."""
    procs = start_processes(cfg)
    try:
        return _train(cfg, procs)
    finally:
        if procs.world_size > 1 and dist.is_initialized():
            dist.destroy_process_group()


def _train(cfg: TrainConfig, procs: Processes) -> dict[str, Any]:
    torch.set_num_threads(cpu_threads(cfg, procs))
    random.seed(cfg.seed)
    np.random.seed(cfg.seed)
    torch.manual_seed(cfg.seed)
    out_dir = Path(cfg.out_dir)

    path = resume_path(cfg)
    state, tree = load_checkpoint(path) if path is not None else (None, None)
    prepared = prepare_data(
        cfg,
        procs,
        split=Split(**tree["split"]) if tree else None,
        normalizer=Normalizer.from_dict(tree["normalizer"]) if tree else None,
    )

    model = build_model(cfg).to(procs.device)
    optimizer = torch.optim.Adam(model.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    history: list[dict[str, Any]] = []
    first_epoch, step, best = 1, 0, math.inf
    if tree is None:
        model.image_decoder.mean_image.data.copy_(
            torch.from_numpy(mean_image(prepared.train.trials, prepared.normalizer))
        )
    else:
        model.load_state_dict(state)
        optimizer.load_state_dict(tree["optimizer"])
        history, first_epoch, step, best = tree["history"], tree["epoch"] + 1, tree["step"], tree["best"]
        if procs.main:
            log.info("resuming from %s after epoch %d (step %d)", path, tree["epoch"], step)
    n_params = parameter_count(model)
    wrapped: nn.Module = model
    if procs.world_size > 1:
        wrapped = nn.parallel.DistributedDataParallel(
            model, device_ids=[procs.device.index] if procs.device.type == "cuda" else None
        )

    if procs.main:
        out_dir.mkdir(parents=True, exist_ok=True)
        import yaml

        write_atomic(out_dir / "config.yaml", yaml.safe_dump(to_dict(cfg), sort_keys=False))
        write_atomic(
            out_dir / "split.json",
            json.dumps({**dataclasses.asdict(prepared.split), "skipped_bags": prepared.skipped}, indent=2),
        )
        log.info(
            "model: %d parameters, modalities %s, %s on %s x%d, %d CPU thread(s) per process",
            n_params,
            "+".join(model.modalities),
            "BiLSTM" if cfg.model.bidirectional else "LSTM",
            procs.device,
            procs.world_size,
            torch.get_num_threads(),
        )

    sampler = DistributedSampler(
        prepared.train, num_replicas=procs.world_size, rank=procs.rank, shuffle=True, seed=cfg.seed
    )
    loader = DataLoader(
        prepared.train,
        batch_size=cfg.batch_size,
        sampler=sampler,
        num_workers=0,
        pin_memory=procs.device.type == "cuda",
    )
    from tqdm import tqdm

    for epoch in range(first_epoch, cfg.epochs + 1):
        sampler.set_epoch(epoch)
        generator = torch.Generator().manual_seed(epoch_seed(cfg.seed, epoch, procs.rank))
        meter, started = Meter(), time.perf_counter()
        batches = len(loader) if not cfg.max_steps_per_epoch else min(len(loader), cfg.max_steps_per_epoch)
        bar = tqdm(
            total=batches,
            desc=f"epoch {epoch}/{cfg.epochs}",
            disable=not (cfg.progress and procs.main),
            leave=False,
            dynamic_ncols=True,
        )
        model.train()
        for i, batch in enumerate(loader):
            if i >= batches:
                break
            loss, parts = batch_losses(wrapped, model, to_device(batch, procs.device), cfg, generator)
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            if cfg.grad_clip > 0:
                nn.utils.clip_grad_norm_(model.parameters(), cfg.grad_clip)
            optimizer.step()
            step += 1
            meter.add(parts, next(iter(batch.values())).shape[0])
            bar.update()
            bar.set_postfix(loss=f"{parts['loss']:.4f}")
        bar.close()
        seconds = time.perf_counter() - started
        train_means = meter.means(procs)
        row: dict[str, Any] = {
            "epoch": epoch,
            "step": step,
            "seconds": round(seconds, 3),
            "step_seconds": round(seconds / max(batches, 1), 4),
        }
        row.update({f"train_{k}": v for k, v in train_means.items()})
        if procs.main:
            if prepared.val is not None:
                row.update({f"val_{k}": v for k, v in evaluate(model, prepared.val, cfg, procs.device).items()})
            history.append(row)
            score = row.get("val_loss", row["train_loss"])
            improved = score < best
            best = min(best, score)
            tree = checkpoint_tree(cfg, prepared, epoch, step, optimizer, history, best, n_params)
            save_checkpoint(out_dir / LAST, model.state_dict(), tree)
            if improved:
                save_checkpoint(out_dir / BEST, model.state_dict(), tree)
            write_loss_log(out_dir, history)
            plot_loss_curve(out_dir, history, model.modalities)
            log.info(
                "epoch %d: %s",
                epoch,
                ", ".join(
                    f"{k} {v:.4g}" for k, v in row.items() if k.endswith(("_loss", "_rmse_rad")) or k == "step_seconds"
                ),
            )
        else:
            history.append(row)
        procs.barrier()
    return {
        "epochs": cfg.epochs,
        "step": step,
        "parameters": n_params,
        "best": best,
        "out_dir": str(out_dir),
        "history": history,
    }


# ---------------------------------------------------------------- command line


def parse_args(argv: Sequence[str] | None) -> tuple[argparse.ArgumentParser, dict[str, Any]]:
    parser = argparse.ArgumentParser(
        prog="python -m drum_learning.train",
        description="Trains the multimodal integration network (image, audio, joint angles[, tactile]) on trial "
        "bags. Config: defaults < --config YAML < flags. Run under torchrun for data parallelism.",
        epilog="Examples: scripts/train.sh --bags results/dataset --epochs 30 --out-dir results/train/run1; "
        "python -m drum_learning.torchrun --nproc_per_node 2 -m drum_learning.train --bags results/dataset "
        "(torch.distributed.run itself needs --redirects 1 --tee 1 with torch 1.13 on Python 3.11)",
    )
    parser.add_argument("bag_paths", nargs="*", metavar="BAG", help="bag files or folders (added to --bags)")
    add_config_arguments(parser)
    parser.add_argument("--print-config", action="store_true", help="print the resolved config as YAML and exit")
    args = parser.parse_args(argv)
    flat: dict[str, Any] = load_yaml(args.config) if args.config else {}
    flat.update({k: v for k, v in vars(args).items() if k not in ("config", "bag_paths", "print_config")})
    if args.bag_paths:
        flat["bags"] = list(flat.get("bags", [])) + args.bag_paths
    flat["_print"] = args.print_config
    return parser, flat


def setup_logging(prefix: str) -> None:
    """drum_learning's messages on stderr (INFO on the main process, warnings on the others); torch's stay quiet."""
    handler = logging.StreamHandler()
    handler.setFormatter(logging.Formatter(f"[{prefix}] %(message)s"))
    package = logging.getLogger("drum_learning")
    package.handlers[:] = [handler]
    package.setLevel(logging.INFO if int(os.environ.get("RANK", "0")) == 0 else logging.WARNING)
    package.propagate = False


def main(argv: Sequence[str] | None = None) -> int:
    setup_logging("train")
    parser, flat = parse_args(argv)
    print_only = flat.pop("_print")
    try:
        cfg = resolve_config(flatten(flat, "command line"))
        if print_only:
            import yaml

            print(yaml.safe_dump(to_dict(cfg), sort_keys=False), end="")
            return 0
        if not cfg.bags:
            parser.error("no bags given (BAG ... or --bags)")
        summary = train(cfg)
    except (ConfigError, TrainError, CheckpointError, BagError) as err:
        print(f"train: error: {err}", file=sys.stderr)
        return 1
    if int(os.environ.get("RANK", "0")) == 0:
        last = summary["history"][-1] if summary["history"] else {}
        log.info("done: %d steps; best %.4g; outputs in %s", summary["step"], summary["best"], summary["out_dir"])
        if last:
            log.info(
                "last epoch: train loss %.4g%s",
                last["train_loss"],
                f", val loss {last['val_loss']:.4g}" if "val_loss" in last else "",
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
