"""The simulator in worker processes: jobs (a trajectory or a tab) played by a pool of DrumWorkers, one process
each, and the hits and joint angles of the trials they record."""

from __future__ import annotations

import multiprocessing as mp
import os
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from multiprocessing import connection as mp_connection
from multiprocessing.connection import Connection
from pathlib import Path
from typing import Any

import numpy as np

from ..data.trials import FULL_STRIKE_SPEED
from ..io.bagreader import ARM_JOINTS, NS, TOPIC_HITS, TOPIC_JOINT_STATES, TOPIC_TRIAL_DONE, BagError, read_bag
from ..motion.trajectory import Trajectory
from .tabs import Beats, ClosedLoopError

TRAJECTORY_TRIAL_TOPICS = (TOPIC_JOINT_STATES, TOPIC_HITS, TOPIC_TRIAL_DONE)  # no /drum/score without a planner


@dataclass
class SimJob:
    name: str  # unique; also the bag's file name
    kind: str  # trajectory | tab
    trajectory: Trajectory | None = None
    tab_text: str = ""
    keep_bag: bool = False  # else the bag is deleted once read


@dataclass
class SimResult:
    name: str
    ok: bool
    message: str = ""
    hits: Beats = field(default_factory=Beats.empty)  # velocity = impact speed / full-strike speed
    joint_time_s: np.ndarray = field(default_factory=lambda: np.zeros(0))
    joint_position: np.ndarray = field(default_factory=lambda: np.zeros((0, len(ARM_JOINTS))))
    bag: str = ""
    wall_s: float = 0.0


def read_result(name: str, bag: Path, wall_s: float, joint_rate_hz: float = 50.0) -> SimResult:
    """Hits and executed joint angles of a recorded trial, relative to TrialDone.start."""
    s = read_bag(bag, required=TRAJECTORY_TRIAL_TOPICS)
    if s.trial_done is None:
        return SimResult(name, False, f"{bag}: no {TOPIC_TRIAL_DONE}", bag=str(bag), wall_s=wall_s)
    start, end = s.trial_done.start_ns, s.trial_done.end_ns
    h = s.hits
    keep = (h.hit_stamp_ns >= start) & (h.hit_stamp_ns <= end)
    hits = Beats(
        (h.hit_stamp_ns[keep] - start) / NS,
        h.hit_drum[keep],
        h.hit_stick[keep],
        np.minimum(h.hit_speed[keep] / FULL_STRIKE_SPEED, 1.0),
    )
    js = s.joint_states
    cols = js.columns(ARM_JOINTS)
    t = (js.stamp_ns - start) / NS
    grid = np.arange(0.0, (end - start) / NS, 1.0 / joint_rate_hz)
    q = np.stack([np.interp(grid, t, js.position[:, c]) for c in cols], axis=1)
    return SimResult(name, bool(s.trial_done.ok), s.trial_done.message, hits, grid, q, str(bag), wall_s)


def _run_job(worker: Any, job: SimJob, bag_dir: Path) -> SimResult:
    from ..motion.trajectory import to_joint_trajectory_msg

    partial = bag_dir / f"{job.name}.bag.partial"
    partial.unlink(missing_ok=True)
    started = time.monotonic()
    if job.kind == "trajectory":
        worker.play_trajectory(to_joint_trajectory_msg(job.trajectory), partial)
    else:
        worker.play(job.tab_text, job.name, partial)
    wall = time.monotonic() - started
    bag = bag_dir / f"{job.name}.bag"
    os.replace(partial, bag)
    try:
        result = read_result(job.name, bag, wall)
    except BagError as err:
        result = SimResult(job.name, False, str(err), bag=str(bag), wall_s=wall)
    if not job.keep_bag:
        bag.unlink(missing_ok=True)
        result.bag = ""
    return result


WORKER_FACTORY = "drum_learning.ros.rosworker:DrumWorker"


def _load_factory(spec: str) -> Any:
    import importlib

    module, _, name = spec.partition(":")
    return getattr(importlib.import_module(module), name)


def _sim_worker(
    wid: int,
    jobs: mp.Queue,
    results: Connection,
    bag_dir: str,
    log_dir: str,
    seed: int,
    overrides: dict[str, Any],
    factory: str = WORKER_FACTORY,
) -> None:
    from ..ros.rosworker import WorkerError

    worker = _load_factory(factory)(Path(log_dir) / f"worker{wid}", overrides, seed=seed)
    try:
        worker.start()
        results.send(("ready", wid, None))
        while True:
            job = jobs.get()
            if job is None:
                break
            results.send(("start", wid, job.name))
            try:
                results.send(("done", wid, _run_job(worker, job, Path(bag_dir))))
            except WorkerError as err:
                try:
                    worker.check_alive()
                    alive = True
                except WorkerError:
                    alive = False
                results.send(("done", wid, SimResult(job.name, False, f"{'refused' if alive else 'worker'}: {err}")))
                if not alive:
                    break  # a node died: this process (and its rospy) ends, the pool starts a fresh one
    except Exception as err:  # the worker never came up: say why, once
        results.send(("failed", wid, f"{type(err).__name__}: {err}"))
    finally:
        worker.stop()
        results.send(("exit", wid, None))


def run_jobs(
    jobs: Sequence[SimJob],
    out_dir: Path,
    workers: int = 1,
    seed: int = 0,
    overrides: dict[str, Any] | None = None,
    progress: bool = True,
    retries: int = 1,
    factory: str = WORKER_FACTORY,
) -> dict[str, SimResult]:
    """Plays every job on `workers` DrumWorkers, each in its own process (rospy: one master per process).
    A job whose worker died is retried once on a fresh worker; a worker that cannot start fails the run.
    `factory` ("module:Class") makes the workers (a stand-in in the tests)."""
    from tqdm import tqdm

    bag_dir, log_dir = out_dir / "bags", out_dir / "logs"
    bag_dir.mkdir(parents=True, exist_ok=True)
    ctx = mp.get_context("spawn")
    # Results come back on one pipe per worker: a worker killed while it writes can break only its own pipe,
    # where a shared queue's lock, held by the dead writer, would stop every other worker's results.
    job_q = ctx.Queue()
    conns: dict[int, Connection] = {}
    by_name = {j.name: j for j in jobs}
    if len(by_name) != len(jobs):
        raise ValueError("job names must be unique")
    for j in jobs:
        job_q.put(j)
    workers = max(1, min(workers, len(jobs)))
    procs: dict[int, Any] = {}
    running: dict[int, str | None] = {}
    attempts = {j.name: 0 for j in jobs}
    results: dict[str, SimResult] = {}

    def spawn(w: int) -> None:
        receive, send = ctx.Pipe(duplex=False)
        procs[w] = ctx.Process(
            target=_sim_worker,
            args=(w, job_q, send, str(bag_dir), str(log_dir), seed, dict(overrides or {}), factory),
            daemon=True,
        )
        procs[w].start()
        send.close()  # the worker holds the only writing end: its death is the pipe's end of file
        if w in conns:  # the pipe of the worker this one replaces (it has said all it will)
            conns.pop(w).close()
        conns[w] = receive
        running[w] = None

    def messages(timeout: float) -> list[tuple[str, int, Any]]:
        """What the workers sent within timeout; a worker's closed pipe ends its messages."""
        if not conns:
            time.sleep(timeout)
            return []
        out = []
        for conn in mp_connection.wait(list(conns.values()), timeout=timeout):
            w = next(k for k, c in conns.items() if c is conn)
            try:
                out.append(conn.recv())
            except (EOFError, OSError):
                conns.pop(w).close()
        return out

    for w in range(workers):
        spawn(w)
    failures: list[str] = []
    with tqdm(
        total=len(jobs), desc="closed-loop trials", unit="trial", disable=not progress, dynamic_ncols=True
    ) as bar:
        while len(results) < len(jobs):
            batch = messages(timeout=1.0)
            if not batch:
                for w, p in list(procs.items()):
                    if not p.is_alive() and w in running:
                        lost = running.pop(w)
                        if lost is not None and lost not in results:
                            _requeue(lost, by_name, attempts, retries, job_q, results, bar, "worker died")
                        if len(results) < len(jobs) and not failures:
                            spawn(w)
                if failures and not any(p.is_alive() for p in procs.values()):
                    break
                continue
            for kind, w, payload in batch:
                if kind == "start":
                    running[w] = payload
                elif kind == "done":
                    running[w] = None
                    if not payload.ok and payload.message.startswith("worker:") and attempts[payload.name] < retries:
                        _requeue(payload.name, by_name, attempts, retries, job_q, results, bar, payload.message)
                    else:
                        results[payload.name] = payload
                        bar.update()
                elif kind == "failed":
                    failures.append(f"worker {w}: {payload}")
                elif kind == "exit":
                    procs[w].join()
                    lost = running.pop(w, None)
                    if lost is not None and lost not in results:
                        _requeue(lost, by_name, attempts, retries, job_q, results, bar, "worker exited")
                    if failures:
                        if not any(p.is_alive() for p in procs.values()):
                            break
                    elif len(results) < len(jobs):
                        spawn(w)
    for _ in procs:
        job_q.put(None)
    for p in procs.values():
        p.join(timeout=30)
        if p.is_alive():
            p.terminate()
    for conn in conns.values():
        conn.close()
    if failures and len(results) < len(jobs):
        raise ClosedLoopError("the simulator workers could not start: " + "; ".join(failures) + f" (logs in {log_dir})")
    return results


def _requeue(
    name: str,
    by_name: Mapping[str, SimJob],
    attempts: dict[str, int],
    retries: int,
    job_q: Any,
    results: dict[str, SimResult],
    bar: Any,
    why: str,
) -> None:
    if attempts[name] < retries:
        attempts[name] += 1
        job_q.put(by_name[name])
    else:
        results[name] = SimResult(name, False, why)
        bar.update()
