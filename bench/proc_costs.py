"""CPU seconds and peak memory per process of a running command, from /proc (bench/pipeline's cost table).

    python3 bench/proc_costs.py --pid PID --out costs.json [--period 0.2]

Samples every process whose parent chain reaches PID until PID exits, keeping for each the latest user + system
CPU time and its peak resident set (VmHWM). Long-lived processes (a dataset worker's master and nodes) lose at
most one period of CPU time to the sampling. Each process is named by its program: the executable's name, or
for Python the module or script it runs; processes that a Python program forks or spawns (multiprocessing
workers) are that program's "worker". A program whose threads have names of their own (trial_pipeline's simulator
and recorder threads) also gets its CPU time per thread name. Writes {name: {"processes", "cpu_s", "peak_rss_mib"}
and, with named threads, "threads": {thread name: cpu_s}}.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

TICKS = os.sysconf("SC_CLK_TCK")


def read_stat(pid: int) -> tuple[int, float] | None:
    """(parent pid, user + system CPU seconds) of a live process, None when it is gone."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = text[text.rindex(")") + 2 :].split()  # the command name in parentheses may hold spaces
    return int(fields[1]), (int(fields[11]) + int(fields[12])) / TICKS


def thread_cpu(pid: int) -> dict[str, float]:
    """CPU seconds per thread name (the kernel's comm) of a live process."""
    out: dict[str, float] = {}
    try:
        tids = os.listdir(f"/proc/{pid}/task")
    except OSError:
        return out
    for tid in tids:
        try:
            text = Path(f"/proc/{pid}/task/{tid}/stat").read_text()
        except OSError:
            continue
        name = text[text.index("(") + 1 : text.rindex(")")]
        fields = text[text.rindex(")") + 2 :].split()
        out[name] = out.get(name, 0.0) + (int(fields[11]) + int(fields[12])) / TICKS
    return out


def peak_rss_mib(pid: int) -> float:
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return 0.0


def program_of(pid: int) -> str:
    try:
        argv = [a for a in Path(f"/proc/{pid}/cmdline").read_bytes().decode(errors="replace").split("\0") if a]
    except OSError:
        return "?"
    if not argv:
        return "?"
    name = os.path.basename(argv[0])
    if name.startswith("python"):
        rest = argv[1:]
        if "-c" in rest:  # multiprocessing's spawned workers and its resource tracker
            code = rest[rest.index("-c") + 1]
            return "resource_tracker" if "resource_tracker" in code else "python -c"
        if "-m" in rest:
            return rest[rest.index("-m") + 1].split(".")[-1]
        scripts = [a for a in rest if not a.startswith("-")]
        return os.path.basename(scripts[0]) if scripts else name
    return name


def descendants(root: int, parents: dict[int, int]) -> set[int]:
    tree = {root}
    grew = True
    while grew:
        grew = False
        for pid, parent in parents.items():
            if parent in tree and pid not in tree:
                tree.add(pid)
                grew = True
    return tree


def sample(root: int, period: float) -> dict[str, dict]:
    seen: dict[int, dict] = {}  # pid -> program, parent, cpu, rss
    while Path(f"/proc/{root}").exists():
        parents, cpu = {}, {}
        for entry in os.listdir("/proc"):
            if entry.isdigit():
                stat = read_stat(int(entry))
                if stat:
                    parents[int(entry)], cpu[int(entry)] = stat
        for pid in descendants(root, parents):
            if pid not in cpu:
                continue
            record = seen.setdefault(pid, {"parent": parents[pid]})
            program = program_of(pid)  # again each time: a shell script may exec its program
            if program != "?" or "program" not in record:  # "?": gone between two reads, keep what it was
                record["program"] = program
            record["cpu_s"] = cpu[pid]
            record["rss_mib"] = max(record.get("rss_mib", 0.0), peak_rss_mib(pid))
            threads = thread_cpu(pid)
            if len(threads) > 1:  # a thread that has exited is no longer listed: keep the largest seen
                kept = record.setdefault("threads", {})
                for name, seconds in threads.items():
                    kept[name] = max(kept.get(name, 0.0), seconds)
        time.sleep(period)
    costs: dict[str, dict] = {}
    for record in seen.values():
        name = record["program"]
        parent = seen.get(record["parent"])
        if parent and (parent["program"] == name or name == "python -c"):
            name = parent["program"] + " worker"  # forked or spawned by that program (multiprocessing)
        row = costs.setdefault(name, {"processes": 0, "cpu_s": 0.0, "peak_rss_mib": 0.0})
        row["processes"] += 1
        row["cpu_s"] += record["cpu_s"]
        row["peak_rss_mib"] = max(row["peak_rss_mib"], record["rss_mib"])
        named = {k: v for k, v in record.get("threads", {}).items() if k != name[:15] and v > 0.0}
        for thread, seconds in named.items():
            row.setdefault("threads", {})
            row["threads"][thread] = row["threads"].get(thread, 0.0) + seconds
    return dict(sorted(costs.items(), key=lambda kv: -kv[1]["cpu_s"]))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--pid", type=int, required=True, help="the command to follow (its whole process tree)")
    parser.add_argument("--out", type=Path, required=True, help="JSON to write when it has exited")
    parser.add_argument("--period", type=float, default=0.2, help="seconds between samples (default 0.2)")
    args = parser.parse_args()
    args.out.write_text(json.dumps(sample(args.pid, args.period), indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
