"""The learning part of the demo: a default dataset, the LSTM and the BiLSTM networks, their evaluation with the
closed loop, and the report, all under one folder, on a 2-core CPU in about a quarter of an hour.

    python -m drum_learning.demo --out results/demo [--trials 300] [-j 2] [--epochs 5 --bilstm-epochs 4] \\
        [--tabs "tabs/*.tab"]

Stages (each resumable: a rerun skips what is complete):
1. dataset:  scripts/generate_dataset.sh --out OUT/dataset --trials N -j J --seed S   (generated tabs only)
2. training: the LSTM and the BiLSTM side by side (one core each; tactile as a 4th modality), each for a fixed
             number of epochs (same seed, same networks) -> OUT/model.pt, OUT/model_bilstm.pt; then the event
             networks (video at the camera's 64x64, and audio; the autoencoders' split) -> OUT/event_net_<input>.pt
3. evaluation: drum_learning.evaluate -> OUT/metrics.json, OUT/report.md, OUT/fig_*.png; the --tabs tabs are
             never trained on and only played in the closed loop; one closed-loop trial is filmed
             (OUT/closed_loop_<trial>.mp4, bag_to_video --side-by-side: desired audio left, played audio right)
4. the headline table, and the time each stage took against its budget.
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import shutil
import subprocess
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

log = logging.getLogger("drum_learning.demo")

# The network for a 2-core CPU: 24x24 images (the image decoder is most of the cost: 32x32 is 3x slower), 64 mel
# bands (32 merge the toms and the snare), narrow layers; about 0.15-0.3 s per batch of 16 windows of 32 frames.
DEMO_MODEL: dict[str, Any] = {
    "image_size": 24,
    "image_channels": [8, 16, 32],
    "image_features": 48,
    "n_mels": 64,
    "columns_per_frame": 4,
    "audio_channels": [8, 16],
    "audio_features": 32,
    "fusion_hidden": 96,
    "lstm_hidden": 96,
    "tactile": True,
    "window": 32,
    "stride": 16,
    "batch_size": 16,
    "lr": 3e-3,
    "modality_dropout": 0.8,
    "val_fraction": 0.1,
    "test_fraction": 0.15,
    # At the default weight of 0.01 the contractive penalty saturates the sigmoid layer within an epoch (the penalty
    # falls to 0 and every cross-modal output to the training mean); 1e-4 keeps the paper's contractive layer
    # without that collapse. Contacts are sparse: by their RMS they weigh in the loss like the other modalities.
    "contractive_weight": 1e-4,
    "tactile_scale": "rms",
}
# 300 trials: from 40 (30 for training, 2 minutes) the network's tactile output from audio decodes to F1@50ms 0.13
# on held-out recordings, from 300 (225 for training, 4 epochs in 5.5 minutes) to 0.90; 300 take 1.5 minutes to record.
# Epochs: 25-80 s (LSTM) and 35-110 s (BiLSTM) each on one core of this (shared, noisy) machine while the other
# trains, so 5 and 4 take 3 to 8 minutes; the validation loss still falls at the last epoch.
DEMO_EPOCHS = {"lstm": 5, "bilstm": 4}
# The event networks (nets.event_net), trained beside the autoencoders on one thread: video at the camera's own 64x64
# (the autoencoder's 24x24 puts a stroke under a pixel), and audio. On the 300-trial dataset, the video network after
# 4 epochs decoded the held-out recordings at F1@50ms 1.000, the audio one after 8 at 0.98 (about 1 and 0.1 minutes
# per epoch on one core).
EVENT_EPOCHS = {"image": 4, "audio": 8}
EVENT_IMAGE_SIZE = 64
EVENT_WINDOW = 64  # frames per training window (1.3 s: a stroke and its neighbours)
EVENT_STRIDE = 32  # frames between training windows
# The closed loop's methods (each trial costs a simulator run, each planner method a drum_tab check): on this demo's
# networks (results of one full evaluation) retrieval struck no beat from audio or video (F1@50ms 0.000) and
# planner_kinematics 0.55 against planner_tactile's 0.93; both stay in `evaluate.sh`'s default methods.
DEMO_METHODS = ("network", "stroke_library", "planner_tactile")
DECODING_TRIALS = 20  # held-out recordings of the offline decoding section (the closed loop measures all of it)
BUDGET_MIN = {"dataset": 2.0, "train": 10.0, "evaluate": 7.0}


@dataclass
class DemoOptions:
    out: Path
    trials: int = 300
    jobs: int = 2
    seed: int = 0
    epochs: dict[str, int] = field(default_factory=lambda: dict(DEMO_EPOCHS))  # per network label
    tabs: str = "tabs/*.tab"
    heldout_tabs: int = 12
    root: Path = Path(".")
    dataset: Path | None = None  # an existing dataset instead of stage 1
    closed_loop: bool = True
    model: dict[str, Any] | None = None  # the training config (default DEMO_MODEL); travels to the trainers
    event_epochs: dict[str, int] = field(default_factory=lambda: dict(EVENT_EPOCHS))  # per input modality; 0: none
    event_window: int = EVENT_WINDOW
    event_stride: int = EVENT_STRIDE


def stage(name: str) -> None:
    log.info("=== %s", name)


def run_dataset(o: DemoOptions) -> Path:
    out = o.out / "dataset"
    argv = [
        sys.executable,
        "-m",
        "drum_learning.generate_dataset",
        "--out",
        str(out),
        "--trials",
        str(o.trials),
        "-j",
        str(o.jobs),
        "--seed",
        str(o.seed),
    ]
    log.info("%s", " ".join(argv[1:]))
    done = subprocess.run(argv, cwd=o.root)
    if done.returncode != 0:
        raise SystemExit(
            f"demo: the dataset is incomplete (generate_dataset exited with {done.returncode}); "
            f"rerun to resume it, logs in {out / 'logs'}"
        )
    return out


def fill_cache(o: DemoOptions, dataset: Path) -> None:
    """Every bag into the trial cache once, before the two trainings read it at the same time."""
    from .config import build_config
    from .data.trials import load_trials

    cfg = build_config({**(o.model or DEMO_MODEL), "bags": [str(dataset)]})
    loaded = load_trials([dataset], o.out / "cache", cfg.features, jobs=max(1, o.jobs))
    log.info("cache: %d trial(s), %d bag(s) skipped", len(loaded.trials), len(loaded.skipped))


def _train_process(o: DemoOptions, label: str, bidirectional: bool, dataset: Path) -> None:
    from . import train

    train.setup_logging(f"demo {label}")
    train_model(o, label, bidirectional, dataset, threads=1, progress=False)


def train_both(o: DemoOptions, dataset: Path) -> tuple[Path, Path, list[Path]]:
    """The LSTM and the BiLSTM side by side, one process and one thread each, and the event networks in a third
    process: on two cores that is faster than one after the other with two threads each (small convolutions scale
    badly across threads), and each network gets the whole budget."""
    import multiprocessing as mp

    fill_cache(o, dataset)
    ctx = mp.get_context("spawn")
    procs = {
        label: ctx.Process(target=_train_process, args=(o, label, bi, dataset))
        for label, bi in (("lstm", False), ("bilstm", True))
    }
    if any(e > 0 for e in o.event_epochs.values()):
        procs["event networks"] = ctx.Process(target=_event_process, args=(o, dataset))
    for p in procs.values():
        p.start()
    for p in procs.values():
        p.join()
    failed = [f"{label} (exit code {p.exitcode})" for label, p in procs.items() if p.exitcode != 0]
    if failed:
        raise SystemExit(f"demo: training failed: {', '.join(failed)}; rerun to resume it")
    return o.out / "model.pt", o.out / "model_bilstm.pt", event_net_paths(o)


def train_model(
    o: DemoOptions, label: str, bidirectional: bool, dataset: Path, threads: int = 0, progress: bool = True
) -> Path:
    """Trains (or resumes) one network; returns its best checkpoint, copied to OUT/model[_bilstm].pt."""
    from . import train
    from .config import build_config

    out_dir = o.out / "train" / label
    flat = {
        **(o.model or DEMO_MODEL),
        "bags": [str(dataset)],
        "cache_dir": str(o.out / "cache"),
        "out_dir": str(out_dir),
        "seed": o.seed,
        "bidirectional": bidirectional,
        "jobs": 1,
        "resume": "auto",
        "threads": threads,
        "progress": progress,
    }
    epochs = o.epochs[label]
    train.train(build_config({**flat, "epochs": epochs}))
    target = o.out / ("model.pt" if label == "lstm" else f"model_{label}.pt")
    partial = target.with_name(target.name + ".partial")
    shutil.copyfile(out_dir / train.BEST, partial)
    os.replace(partial, target)
    return target


def event_net_paths(o: DemoOptions) -> list[Path]:
    return [o.out / f"event_net_{m}.pt" for m, epochs in o.event_epochs.items() if epochs > 0]


def _event_process(o: DemoOptions, dataset: Path) -> None:
    from . import train

    train.setup_logging("demo events")
    train_event_nets(o, dataset)


def train_event_nets(o: DemoOptions, dataset: Path) -> None:
    """The event networks, one after the other on one thread, split by tab as the autoencoders are (the same
    titles, fractions and seed: evaluate checks that none trained on a held-out tab); a complete checkpoint is kept
    (delete it to train again)."""
    from .config import build_config
    from .nets.event_net import DEFAULT_CHANNELS, EventNetConfig
    from .train_events import EventTrainOptions, train_events

    cfg = build_config({**(o.model or DEMO_MODEL), "bags": [str(dataset)]})
    for modality, epochs in o.event_epochs.items():
        target = o.out / f"event_net_{modality}.pt"
        if epochs < 1 or target.is_file():
            continue
        net = EventNetConfig(
            modality=modality,
            channels=DEFAULT_CHANNELS[modality],
            epochs=epochs,
            window=o.event_window,
            stride=o.event_stride,
            seed=o.seed,
        )
        train_events(
            EventTrainOptions(
                [dataset],
                target,
                net,
                o.out / "cache",
                features=cfg.features,
                image_size=EVENT_IMAGE_SIZE,
                val_fraction=cfg.val_fraction,
                test_fraction=cfg.test_fraction,
                split_seed=cfg.split_seed,
                threads=1,
                progress=False,
            )
        )


def run_evaluation(
    o: DemoOptions, dataset: Path, lstm: Path, bilstm: Path, events: Sequence[Path] = ()
) -> dict[str, Any]:
    import glob

    from . import evaluate

    tabs = sorted(Path(p) for p in glob.glob(str(o.root / o.tabs))) if o.tabs else []
    opts = evaluate.EvalOptions(
        checkpoint=lstm,
        bilstm_checkpoint=bilstm,
        data=[dataset],
        out=o.out,
        tabs=tabs,
        cache_dir=o.out / "cache",
        jobs=o.jobs,
        max_heldout_tabs=o.heldout_tabs,
        seed=o.seed,
        closed_loop=o.closed_loop,
        video=True,
        events=list(events),
        methods=DEMO_METHODS,
        decoding_trials=DECODING_TRIALS,
    )
    return evaluate.evaluate(opts)


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m drum_learning.demo",
        description=__doc__.split("\n\n")[0],
        epilog="\n\n".join(__doc__.split("\n\n")[1:]),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--out", type=Path, default=Path("results/demo"), help="output folder (default %(default)s)")
    p.add_argument("--trials", type=int, default=300, help="trials of the dataset (default %(default)s)")
    p.add_argument(
        "-j", "--jobs", type=int, default=2, help="simulator workers and cache readers (default %(default)s)"
    )
    p.add_argument("--seed", type=int, default=0, help="seed of the dataset, the split and the training")
    p.add_argument("--epochs", type=int, default=DEMO_EPOCHS["lstm"], help="epochs of the LSTM (default %(default)s)")
    p.add_argument(
        "--bilstm-epochs", type=int, default=DEMO_EPOCHS["bilstm"], help="epochs of the BiLSTM (default %(default)s)"
    )
    p.add_argument("--tabs", default="tabs/*.tab", help="tabs never trained on, played in the closed loop ('' none)")
    p.add_argument(
        "--heldout-tabs", type=int, default=12, help="closed loop on this many held-out tabs (default %(default)s)"
    )
    p.add_argument("--event-epochs", type=int, help=f"epochs of each event network (default {EVENT_EPOCHS}; 0: none)")
    p.add_argument("--dataset", type=Path, help="use this dataset folder instead of generating one (stage 1)")
    p.add_argument("--no-closed-loop", action="store_true", help="evaluate offline only")
    a = p.parse_args(argv)
    from .evaluate import setup_logging

    setup_logging()
    for h in logging.getLogger("drum_learning").handlers:
        h.setFormatter(logging.Formatter("[demo] %(message)s"))
    if min(a.epochs, a.bilstm_epochs) < 1:
        p.error("--epochs and --bilstm-epochs must be at least 1")
    o = DemoOptions(
        a.out,
        a.trials,
        a.jobs,
        a.seed,
        {"lstm": a.epochs, "bilstm": a.bilstm_epochs},
        a.tabs,
        a.heldout_tabs,
        dataset=a.dataset,
        closed_loop=not a.no_closed_loop,
        model=dict(DEMO_MODEL),
        event_epochs=dict(EVENT_EPOCHS) if a.event_epochs is None else {m: a.event_epochs for m in EVENT_EPOCHS},
        event_window=EVENT_WINDOW,
        event_stride=EVENT_STRIDE,
    )
    o.out.mkdir(parents=True, exist_ok=True)
    took: dict[str, float] = {}
    t0 = time.monotonic()
    if o.dataset is not None:
        stage(f"1/3 dataset: {o.dataset} (given)")
        dataset = o.dataset
    else:
        stage(f"1/3 dataset: {o.trials} trials with {o.jobs} worker(s) -> {o.out / 'dataset'}")
        dataset = run_dataset(o)
    took["dataset"] = time.monotonic() - t0
    stage(
        f"2/3 training: the LSTM and the BiLSTM side by side (image + audio + joints + tactile), "
        f"{o.epochs['lstm']} and {o.epochs['bilstm']} epochs; then the event networks "
        f"({', '.join(f'{m} {e}' for m, e in o.event_epochs.items() if e)} epochs)"
    )
    t = time.monotonic()
    lstm, bilstm, events = train_both(o, dataset)
    took["train"] = time.monotonic() - t
    stage("3/3 evaluation: reconstruction, retrieval, the closed loop, the report")
    t = time.monotonic()
    try:
        result = run_evaluation(o, dataset, lstm, bilstm, events)
    except Exception as err:  # the trained networks stay; a rerun only evaluates again
        log.exception("the evaluation failed: %s", err)
        return 1
    took["evaluate"] = time.monotonic() - t
    from .evaluation.report import headline_table

    print(headline_table(result))
    print(
        "\nstage times (budget): "
        + ", ".join(f"{k} {v / 60:.1f} min ({BUDGET_MIN.get(k, 0):.1f})" for k, v in took.items())
        + f"; total {(time.monotonic() - t0) / 60:.1f} min"
    )
    timings = o.out / "demo_timings.json"
    timings.write_text(json.dumps({k: round(v, 1) for k, v in took.items()}, indent=1))
    print(f"results: {o.out}/ (dataset/, model.pt, model_bilstm.pt, metrics.json, report.md, fig_*.png)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
