"""Generate a dataset of recorded drumming trials with parallel workers.

    scripts/generate_dataset.sh --out DIR --trials N -j J [--seed S] [--tabs GLOB] [--schemes paper,groove,human] \\
        [--shard K/N]
    scripts/generate_dataset.sh --merge DIR [DIR ...] --out DIR

Trial i is fully determined by (seed, i, the tab list): it is either a tab of --tabs (in turn) or a tab
generated from the trial's seed, in the original paper's scheme (each stick striking every 0.4-0.9 s over
its drums for 3 s), as a random groove (0.35-0.7 s) or at human tempi (`human`: 0.125-0.5 s), the generated
kinds chosen with --schemes (default paper,groove). Each of the J workers runs its own ROS master and ONE long-lived
set of nodes, trial after trial. A trial's bag is written as `trials/NAME.bag.partial`, checked against
quality bars (check_bag, docs/contract.md), and renamed to `trials/NAME.bag` with its record `trials/NAME.json`
only when it passes. A rerun skips trials that have both and redoes the others; a worker killed mid-trial is restarted
and its trial redone. `--shard K/N` keeps the trials i with i % N == K-1, so job arrays split one dataset
into disjoint parts, each writing its own manifest-K-of-N.csv; `--merge` joins their manifests. `--shard env`
takes K/N from a job engine's environment (SHARD_ENVIRONMENTS): a Slurm job array, a Kubernetes Indexed Job,
or DRUMSIM_SHARD_INDEX (from 0) and DRUMSIM_SHARD_COUNT for any other (deploy/ holds the templates).
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import glob
import hashlib
import json
import multiprocessing as mp
import os
import queue
import sys
import time
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from tqdm import tqdm

from drum_learning.ros.rosworker import parse_overrides

MANIFEST_FIELDS = [
    "index",
    "name",
    "kind",
    "source",
    "seed",
    "duration_s",
    "beats",
    "hits",
    "f1_2ms",
    "mean_abs_error_ms",
    "ok",
    "bag",
    "problems",
]
KINDS = ("tab", "paper", "groove", "human")
DEFAULT_SCHEMES = ("paper", "groove")  # generated kinds without --schemes (data.random_tabs.SCHEMES has them all)


@dataclass(frozen=True)
class TrialSpec:
    index: int
    name: str
    kind: str  # tab | paper | groove | human
    source: str  # the tab file, or the generator and its seed
    seed: int


def trial_seed(seed: int, index: int) -> int:
    return int.from_bytes(hashlib.sha256(f"{seed}:{index}".encode()).digest()[:4], "little") & 0x7FFFFFFF


def plan_trials(
    count: int, seed: int, tabs: Sequence[Path], schemes: Sequence[str] = DEFAULT_SCHEMES
) -> list[TrialSpec]:
    """Given tabs and each generated scheme in turn (only generated ones without --tabs)."""
    kinds = (("tab",) if tabs else ()) + tuple(schemes)
    specs = []
    for i in range(count):
        kind, s = kinds[i % len(kinds)], trial_seed(seed, i)
        if kind == "tab":
            tab = tabs[(i // len(kinds)) % len(tabs)]
            specs.append(TrialSpec(i, f"{i:05d}_{tab.stem}", kind, str(tab), s))
        else:
            specs.append(TrialSpec(i, f"{i:05d}_{kind}_{s:08x}", kind, f"random_tab --scheme {kind} --seed {s}", s))
    return specs


MAX_RESTARTS = 3  # a worker process started again this often after it died, then its trials are given up
REDRAWS = 20  # a generated tab the planner refuses is drawn again, from the next seed of the same trial


def tab_text(spec: TrialSpec, attempt: int) -> str:
    if spec.kind == "tab":
        return Path(spec.source).read_text()
    from drum_learning.data.random_tabs import random_tab  # the generator of drum_motion, see random_tabs

    return random_tab(spec.kind, trial_seed(spec.seed, attempt) if attempt else spec.seed)


def play(worker, spec: TrialSpec, partial: Path, first_text: str | None = None, prepare: tuple[str, str] | None = None):
    """first_text: the trial's first draw, when the caller has it already; prepare: the next trial's (tab, source),
    planned while this one plays."""
    from drum_learning.ros.rosworker import TabRejected

    for attempt in range(REDRAWS if spec.kind != "tab" else 1):
        try:
            text = first_text if attempt == 0 and first_text is not None else tab_text(spec, attempt)
            return worker.play(text, spec.source, partial, prepare=prepare)
        except TabRejected:
            if attempt == REDRAWS - 1 or spec.kind == "tab":
                raise


# ---------------------------------------------------------------------- one worker process


def record_path(out: Path, spec: TrialSpec) -> tuple[Path, Path]:
    return out / "trials" / f"{spec.name}.bag", out / "trials" / f"{spec.name}.json"


def is_complete(out: Path, spec: TrialSpec) -> bool:
    bag, record = record_path(out, spec)
    return bag.is_file() and record.is_file()


def record_trial(
    worker, out: Path, spec: TrialSpec, first_text: str | None = None, prepare: tuple[str, str] | None = None
):
    """Plays the trial into its BAG.partial; (the outcome, that path)."""
    bag, _ = record_path(out, spec)
    partial = bag.with_name(bag.name + ".partial")
    partial.unlink(missing_ok=True)
    return play(worker, spec, partial, first_text, prepare), partial


def finish_trial(out: Path, spec: TrialSpec, outcome, partial: Path) -> dict:
    """Checks a recorded trial: its row, with the bag renamed to BAG and its record written when it passes, to
    NAME.failed.bag when it does not."""
    from drum_learning import check_bag
    from drum_learning.io.bagreader import BagError, read_bag

    bag, record = record_path(out, spec)
    row = dict(
        index=spec.index,
        name=spec.name,
        kind=spec.kind,
        source=spec.source,
        seed=spec.seed,
        duration_s=(outcome.end_ns - outcome.start_ns) / 1e9,
        bag=str(bag.relative_to(out)),
    )
    try:
        report = check_bag.check(read_bag(partial), sync_tolerance=check_bag.SYNC_TOLERANCE)
        row.update(
            beats=report.overall.beats,
            hits=report.overall.hits,
            f1_2ms=report.overall.f1_2ms,
            mean_abs_error_ms=report.overall.mean_abs_error_ms,
            ok=report.ok,
            problems="; ".join(report.failures),
        )
    except BagError as err:
        row.update(beats=0, hits=0, f1_2ms=0.0, mean_abs_error_ms=0.0, ok=False, problems=str(err))
    if row["ok"]:
        os.replace(partial, bag)
        tmp = record.with_name(record.name + ".partial")
        tmp.write_text(json.dumps(row, indent=1))
        os.replace(tmp, record)
    else:
        failed = bag.with_name(bag.stem + ".failed.bag")
        os.replace(partial, failed)
        row["bag"] = str(failed.relative_to(out))
    return row


def worker_main(
    worker_id: int, specs: list[TrialSpec], out: str, overrides: dict, seed: int, results: mp.Queue
) -> None:
    """Plays its trials in order on one long-lived DrumWorker. The synth's noise seed is the dataset's: each
    trial's audio starts afresh, so a trial is the same on whichever worker it runs. Each trial's bag is checked
    on a thread while the pipeline plays the next (the check is this process's work, the trial the pipeline's).
    When a node dies the process exits (rospy cannot move to a new master): the parent starts it again, and it
    goes on with the trials that are not complete."""
    from concurrent.futures import Future, ThreadPoolExecutor

    from drum_learning.ros.rosworker import DrumWorker, TabRejected, WorkerError

    # A batch job for the scheduler, as trial_pipeline makes itself (drum_description's batch_scheduling.h), and so
    # are the master and the pipeline this process starts: the threads woken for each message wait for a time slice
    # to end instead of preempting the simulator (72-trial -j2 datasets, A/B in 3 rounds: with the pipeline a batch
    # job, 4-16% less CPU than with none; with the whole worker, 8-13% less again).
    with contextlib.suppress(OSError):  # refused (a seccomp profile): it runs as it is
        os.sched_setscheduler(0, os.SCHED_BATCH, os.sched_param(0))
    out_dir = Path(out)
    worker = DrumWorker(out_dir / "logs" / f"worker{worker_id}", overrides, seed=seed)
    checked: Future | None = None

    def report_checked() -> None:
        nonlocal checked
        if checked is not None:
            results.put(("row", worker_id, checked.result()))
            checked = None

    with ThreadPoolExecutor(1, thread_name_prefix="check") as checker:
        try:
            worker.start()
            todo = [spec for spec in specs if not is_complete(out_dir, spec)]
            # Each tab is drawn a trial ahead, so that the planner plans it while the simulator runs the one before
            # (and before that trial's check starts, which would slow the drawing down: the GIL).
            text = tab_text(todo[0], 0) if todo else None
            for i, spec in enumerate(todo):
                next_text = tab_text(todo[i + 1], 0) if i + 1 < len(todo) else None
                prepare = (next_text, todo[i + 1].source) if next_text is not None else None
                try:
                    outcome, partial = record_trial(worker, out_dir, spec, text, prepare)
                except TabRejected as err:
                    results.put(("error", worker_id, f"{spec.name}: {err}"))
                    outcome = None
                text = next_text
                if outcome is None:
                    continue
                report_checked()
                checked = checker.submit(finish_trial, out_dir, spec, outcome, partial)
            report_checked()
        except WorkerError as err:
            report_checked()
            results.put(("restart", worker_id, str(err)))
            worker.stop()
            # The queue's feeder thread sends in the background, holding a lock that every worker's sends share: an
            # exit in the middle of a send left it held, and the whole dataset waiting for ever.
            results.close()
            results.join_thread()
            os._exit(3)
        finally:
            worker.stop()
    results.put(("exit", worker_id, None))


# ---------------------------------------------------------------------- the parent


def write_manifest(out: Path, specs: Sequence[TrialSpec], name: str) -> tuple[Path, int]:
    rows = []
    for spec in specs:
        _, record = record_path(out, spec)
        if record.is_file():
            rows.append(json.loads(record.read_text()))
    path = out / name
    tmp = path.with_name(path.name + ".partial")
    with open(tmp, "w", newline="") as f:
        writer = csv.DictWriter(f, MANIFEST_FIELDS)
        writer.writeheader()
        writer.writerows(rows)
    os.replace(tmp, path)
    return path, len(rows)


def assign_trials(specs: Sequence[TrialSpec], jobs: int) -> dict[int, list[TrialSpec]]:
    """The trials of each worker, in index order: each trial to the worker with the fewest of its kind so far (then
    the fewest in all, then the lowest number). The kinds differ in cost (a groove has more beats to plan, strike and
    check than a paper trial): round-robin gave each of two kinds in turn to one worker of two, and the dataset waited
    for the one with the grooves (0.57 s of a 5.6 s -j2 run). Fixed by the specs alone, as the trials' data must be."""
    assigned: dict[int, list[TrialSpec]] = {w: [] for w in range(jobs)}
    of_kind: Counter[tuple[int, str]] = Counter()
    for spec in specs:
        w = min(assigned, key=lambda w: (of_kind[w, spec.kind], len(assigned[w]), w))
        assigned[w].append(spec)
        of_kind[w, spec.kind] += 1
    return assigned


def generate(out: Path, specs: list[TrialSpec], jobs: int, overrides: dict, seed: int) -> tuple[int, list[str]]:
    """Runs the trials on `jobs` workers (assign_trials); restarts a worker that dies."""
    # The workers do no linear algebra: OpenBLAS's thread pool, which numpy starts in each, cost more CPU than a check.
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    # Forked: a spawned worker started a Python and imported this module again before its first step (0.15 s of CPU
    # each, with every worker's start on the dataset's wall clock). This process holds no ROS state to inherit.
    ctx = mp.get_context("fork")
    results: mp.Queue = ctx.Queue()
    assigned = assign_trials(specs, jobs)
    procs = {
        w: ctx.Process(target=worker_main, args=(w, assigned[w], str(out), overrides, seed, results), daemon=True)
        for w in range(jobs)
        if assigned[w]
    }
    for p in procs.values():
        p.start()
    done = sum(is_complete(out, s) for s in specs)
    errors: list[str] = []
    running = set(procs)
    restarts = {w: 0 for w in procs}
    with tqdm(total=len(specs), initial=done, unit="trial", desc="trials", dynamic_ncols=True) as bar:
        while running:
            try:
                kind, w, payload = results.get(timeout=0.5)
            except queue.Empty:
                for w in list(running):  # a worker that died (a node failed, or kill -9) never says "exit"
                    if procs[w].is_alive():
                        continue
                    if restarts[w] == MAX_RESTARTS:
                        errors.append(f"worker {w} died {MAX_RESTARTS + 1} times; its remaining trials are not done")
                        running.discard(w)
                        continue
                    restarts[w] += 1
                    bar.write(f"worker {w} died (exit code {procs[w].exitcode}); restarting it")
                    procs[w] = ctx.Process(
                        target=worker_main, args=(w, assigned[w], str(out), overrides, seed, results), daemon=True
                    )
                    procs[w].start()
                continue
            if kind == "row":
                bar.update(1 if payload["ok"] else 0)
                if not payload["ok"]:
                    errors.append(f"{payload['name']}: {payload['problems']}")
                    bar.write(f"FAILED {payload['name']}: {payload['problems']}")
            elif kind == "restart":
                bar.write(f"worker {w}: {payload}")
            elif kind == "error":
                errors.append(payload)
                bar.write(f"FAILED {payload}")
            elif kind == "exit":
                procs[w].join()
                running.discard(w)
    return sum(is_complete(out, s) for s in specs), errors


def merge(dirs: Sequence[Path], out: Path) -> Path:
    rows: dict[int, dict] = {}
    for d in dirs:
        for manifest in sorted(d.glob("manifest*.csv")):
            with open(manifest) as f:
                for row in csv.DictReader(f):
                    rows[int(row["index"])] = dict(row, bag=str((manifest.parent / row["bag"]).resolve()))
    out.mkdir(parents=True, exist_ok=True)
    path = out / "manifest.csv"
    with open(path.with_suffix(".csv.partial"), "w", newline="") as f:
        writer = csv.DictWriter(f, MANIFEST_FIELDS)
        writer.writeheader()
        writer.writerows(rows[i] for i in sorted(rows))
    os.replace(path.with_suffix(".csv.partial"), path)
    return path


def parse_schemes(text: str) -> tuple[str, ...]:
    from drum_learning.data.random_tabs import SCHEMES

    schemes = tuple(t for t in text.split(",") if t)
    unknown = [t for t in schemes if t not in SCHEMES]
    if not schemes or unknown:
        raise argparse.ArgumentTypeError(f"'{text}': expected a comma-separated list of {', '.join(SCHEMES)}")
    return schemes


# Where each engine says which part this process is: (engine, index variable, first index, count variable). A
# Kubernetes Indexed Job numbers its pods from 0 but does not put the number of completions in the environment:
# its template sets DRUMSIM_SHARD_COUNT.
SHARD_ENVIRONMENTS = (
    ("Slurm job array", "SLURM_ARRAY_TASK_ID", "SLURM_ARRAY_TASK_MIN", "SLURM_ARRAY_TASK_COUNT"),
    ("Kubernetes Indexed Job", "JOB_COMPLETION_INDEX", None, "DRUMSIM_SHARD_COUNT"),
    ("drumsim", "DRUMSIM_SHARD_INDEX", None, "DRUMSIM_SHARD_COUNT"),
)


def shard_from_environment(env: Mapping[str, str]) -> tuple[int, int]:
    """(K, N) of the first engine whose index variable is set; ArgumentTypeError naming what is missing or bad."""
    for engine, index_name, first_name, count_name in SHARD_ENVIRONMENTS:
        if index_name not in env:
            continue
        try:
            index = int(env[index_name]) - (int(env[first_name]) if first_name else 0)
            count = int(env[count_name])
        except KeyError as missing:
            raise argparse.ArgumentTypeError(f"--shard env: {engine}: {index_name} is set but not {missing}") from None
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"--shard env: {engine}: {index_name}, {count_name} must be whole numbers"
            ) from None
        if not 0 <= index < count:
            raise argparse.ArgumentTypeError(
                f"--shard env: {engine}: part {index} (from 0) is not one of {count} ({index_name}, {count_name})"
            )
        return index + 1, count
    names = ", ".join(index for _, index, _, _ in SHARD_ENVIRONMENTS)
    raise argparse.ArgumentTypeError(f"--shard env: none of {names} is set")


def parse_shard(text: str) -> tuple[int, int]:
    if text == "env":
        return shard_from_environment(os.environ)
    try:
        k, n = (int(v) for v in text.split("/"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"--shard must look like K/N, got '{text}'") from None
    if not 1 <= k <= n:
        raise argparse.ArgumentTypeError(f"--shard {text}: K must lie in 1..N")
    return k, n


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0] + ".",
        epilog=__doc__.split("\n\n", 2)[2],
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--out", type=Path, required=True, help="dataset folder (created; resumed if it exists)")
    parser.add_argument("--trials", type=int, help="number of trials in the whole dataset")
    parser.add_argument("-j", "--jobs", type=int, default=1, help="parallel workers (default 1)")
    parser.add_argument("--seed", type=int, default=0, help="dataset seed (default 0)")
    parser.add_argument("--tabs", help="glob of tab files to play besides generated ones, e.g. 'tabs/*.tab'")
    parser.add_argument(
        "--schemes",
        type=parse_schemes,
        default=DEFAULT_SCHEMES,
        metavar="A,B",
        help="generated kinds in turn: paper (each stick every 0.4-0.9 s, the paper's), groove "
        "(0.35-0.7 s), human (0.125-0.5 s, human tempi); default paper,groove",
    )
    parser.add_argument(
        "--shard",
        type=parse_shard,
        default=(1, 1),
        metavar="K/N",
        help="the K-th of N parts; 'env': K/N from a Slurm job array or a Kubernetes Indexed Job (deploy/)",
    )
    parser.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="a parameter override, e.g. drum_sim/camera/width=120 (repeatable)",
    )
    parser.add_argument("--merge", type=Path, nargs="+", metavar="DIR", help="merge the manifests of these folders")
    args = parser.parse_args(argv)
    if args.merge:
        print(f"merged manifest: {merge(args.merge, args.out)}")
        return 0
    if not args.trials or args.trials < 1 or args.jobs < 1:
        parser.error("--trials N and -j J must be positive")
    tabs = sorted(Path(p) for p in glob.glob(args.tabs)) if args.tabs else []
    if args.tabs and not tabs:
        parser.error(f"--tabs '{args.tabs}' matches no file")
    k, n = args.shard
    specs = [s for s in plan_trials(args.trials, args.seed, tabs, args.schemes) if s.index % n == k - 1]
    (args.out / "trials").mkdir(parents=True, exist_ok=True)
    started = time.monotonic()
    complete, errors = generate(args.out, specs, args.jobs, parse_overrides(args.param), args.seed)
    manifest, rows = write_manifest(args.out, specs, "manifest.csv" if n == 1 else f"manifest-{k}-of-{n}.csv")
    print(
        f"{complete} of {len(specs)} trials complete in {time.monotonic() - started:.1f} s; manifest {manifest} "
        f"({rows} rows)"
    )
    for e in errors:
        print(f"  {e}", file=sys.stderr)
    return 0 if complete == len(specs) else 1


if __name__ == "__main__":
    sys.exit(main())
