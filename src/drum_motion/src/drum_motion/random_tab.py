"""Write a random drum tab that the strike planner can play, for datasets: deterministic from --seed.

As in the paper's trials, each stick strikes its drums at random intervals (default every 0.4 to
0.9 s) over a short trial (default 3 s). The draw keeps within what the planner plays
(config/stroke_limits.yaml, from `drum_tab limits --yaml`): a stick's first beat comes no sooner than it
can leave the ready pose, it only changes drums when the interval allows it, and with --marks mixed a
ghost or accent only where its stroke fits. Unless
--no-check, every draw is planned with `drum_tab check` and redrawn (from the same random stream)
until it plays. The tab is written to OUT.partial and renamed to OUT when complete.

Example: rosrun drum_motion random_tab /tmp/trial_0007.tab --seed 7
"""

from __future__ import annotations

import argparse
import functools
import math
import os
import random
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from .tab_files import DEFAULT_KIT, DEFAULT_LIMITS, PACKAGE, TabFileError, read_kit, read_yaml, write_atomically

MARKS = {"ghost": "g", "normal": "x", "accent": "X"}
MARK_WEIGHTS = {"ghost": 1.0, "normal": 2.0, "accent": 1.0}
MARGIN = 0.02  # s kept above every limit of the limits file
MAX_TEMPO = 400.0  # the tab format's highest tempo (quarter notes per minute; kMaxTempo of src/tab.cpp)


class GenerationError(TabFileError):
    """A problem with the options or the files; the message names it."""


@dataclass
class Limits:
    single_stroke: dict[str, dict[str, float]]  # drum -> mark -> fastest interval (s)
    drum_change: dict[tuple[str, str], float]  # (drum, drum) sorted -> fastest interval (s)
    first_beat: dict[str, float]  # drum -> earliest time of a stick's first beat (s)

    def change_ok(self, a: str, b: str, interval: float) -> bool:
        return a == b or interval >= self.drum_change.get(tuple(sorted((a, b))), math.inf) + MARGIN

    def mark_ok(self, drum: str, mark: str, interval: float) -> bool:
        return interval >= self.single_stroke.get(drum, {}).get(mark, math.inf) + MARGIN

    def first_ok(self, drum: str, time: float) -> bool:
        return time >= self.first_beat.get(drum, 0.0) + MARGIN


@functools.lru_cache(maxsize=8)
def read_limits(path: Path) -> Limits:
    data = read_yaml(path, "stroke limits")
    try:
        single = {str(d): {str(m): float(v) for m, v in marks.items()} for d, marks in data["single_stroke"].items()}
        change = {tuple(sorted(str(k).split("-"))): float(v) for k, v in data["drum_change"].items()}
        first = {str(d): float(v) for d, v in (data.get("first_beat") or {}).items()}
    except (KeyError, TypeError, AttributeError, ValueError) as e:
        raise GenerationError(f"{path}: not a stroke limits file ({e})") from e
    return Limits(single, change, first)  # type: ignore[arg-type]


def draw(
    rng: random.Random,
    *,
    kit: Sequence[tuple[str, str]],
    limits: Limits,
    sticks: Sequence[str],
    drums: Sequence[str] | None,
    tempo: float,
    grid: int,
    lead_in: float,
    duration: float,
    min_interval: float,
    max_interval: float,
    marks: str,
    title: str,
) -> str:
    """One random tab (text)."""
    cell = 60.0 / (tempo * grid)
    n_cells = max(1, round((duration - lead_in) / cell))
    steps = [k for k in range(1, n_cells + 1) if min_interval - 1e-9 <= k * cell <= max_interval + 1e-9]
    if not steps:
        raise GenerationError(
            f"no whole number of cells of {cell:.4f} s lies between {min_interval} and "
            f"{max_interval} s (change --tempo or --grid)"
        )
    rows: dict[str, list[str]] = {}
    for stick in sticks:
        own = [code for code, s in kit if s == stick and (not drums or code in drums)]
        if not own:
            continue
        times: list[int] = []
        k = rng.randrange(0, max(steps))
        while k < n_cells and not any(limits.first_ok(d, lead_in + k * cell) for d in own):
            k += 1  # the stick cannot leave the ready pose that soon
        while k < n_cells:
            times.append(k)
            k += rng.choice(steps)
        chosen: list[str] = []
        for i, k in enumerate(times):
            if i == 0:
                chosen.append(rng.choice([d for d in own if limits.first_ok(d, lead_in + k * cell)]))
                continue
            interval = (k - times[i - 1]) * cell
            options = [d for d in own if limits.change_ok(chosen[-1], d, interval)]
            chosen.append(rng.choice(options))
        for i, (k, drum) in enumerate(zip(times, chosen)):
            mark = "normal"
            if marks == "mixed":
                before = (k - times[i - 1]) * cell if i > 0 else math.inf
                after = (times[i + 1] - k) * cell if i + 1 < len(times) else math.inf
                fits = [m for m in MARKS if limits.mark_ok(drum, m, min(before, after))]
                if fits:
                    mark = rng.choices(fits, weights=[MARK_WEIGHTS[m] for m in fits])[0]
            row = rows.setdefault(drum, ["-"] * n_cells)
            row[k] = MARKS[mark]
    if not rows:
        raise GenerationError("no drum to play (check --sticks and --drums)")
    order = [code for code, _ in kit]
    bar = grid * 4
    lines = [
        f"# Drawn by random_tab: {len(sticks)} stick(s), every {min_interval:g} to {max_interval:g} s",
        f"title: {title}",
        f"tempo: {tempo:g}",
        f"grid: {grid}",
        f"lead_in: {lead_in:g}",
        "",
    ]
    for code in sorted(rows, key=order.index):
        cells = "".join(rows[code])
        lines.append(f"{code}|" + "|".join(cells[i : i + bar] for i in range(0, n_cells, bar)) + "|")
    return "\n".join(lines) + "\n"


def strokes_tab(drums: Sequence[str], mark: str, interval: float, count: int = 8, lead_in: float = 1.0) -> str:
    """`count` strokes of one mark every `interval` seconds, cycling through `drums` (one drum: single strokes),
    the tab `drum_tab limits` measures each published limit on. The tempo is written in full (repr), so that
    the tab's interval is the limit itself and not a rounding of it that could fall below."""
    rows = {drum: ["-"] * count for drum in drums}
    for k in range(count):
        rows[drums[k % len(drums)]][k] = MARKS[mark]
    # A stroke every cell; more cells per quarter note where one per quarter would pass the tab format's
    # highest tempo (a stroke every 0.15 s or faster).
    grid = max(1, math.ceil(60.0 / (interval * MAX_TEMPO)))
    lines = [
        f"title: {count} {mark} strokes every {interval:g} s on {' '.join(drums)}",
        f"tempo: {60.0 / (interval * grid)!r}",
        f"grid: {grid}",
        f"lead_in: {lead_in:g}",
        "",
    ]
    lines += [f"{drum}|{''.join(cells)}|" for drum, cells in rows.items()]
    return "\n".join(lines) + "\n"


def drum_tab_command() -> list[str] | None:
    """How to run drum_tab: $DRUM_TAB, rosrun in a sourced workspace, or the devel space next to this file."""
    if os.environ.get("DRUM_TAB"):
        return [os.environ["DRUM_TAB"]]
    if shutil.which("rosrun") and os.environ.get("ROS_PACKAGE_PATH"):
        return ["rosrun", "drum_motion", "drum_tab"]
    devel = PACKAGE.parents[1] / "devel" / "lib" / "drum_motion" / "drum_tab"
    return [str(devel)] if devel.exists() else None


def plays(text: str, command: Sequence[str]) -> tuple[bool, str]:
    with tempfile.NamedTemporaryFile("w", suffix=".tab", delete=False) as f:
        f.write(text)
    try:
        run = subprocess.run([*command, "check", f.name], capture_output=True, text=True)
        return run.returncode == 0, (run.stderr or run.stdout).strip()
    finally:
        os.unlink(f.name)


def argument_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="random_tab", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("out", type=Path, help="tab to write")
    parser.add_argument("--seed", type=int, required=True, help="random seed: the same seed gives the same tab")
    parser.add_argument("--duration", type=float, default=3.0, help="trial length in seconds (default 3)")
    parser.add_argument("--tempo", type=float, default=150.0, help="tab tempo (default 150: 0.1 s cells at grid 4)")
    parser.add_argument("--grid", type=int, default=4, help="cells per quarter note (default 4)")
    parser.add_argument("--lead-in", type=float, default=0.5, help="seconds before the first cell (default 0.5)")
    parser.add_argument("--min-interval", type=float, default=0.4, help="shortest time between a stick's beats (s)")
    parser.add_argument("--max-interval", type=float, default=0.9, help="longest time between a stick's beats (s)")
    parser.add_argument("--sticks", choices=["both", "left", "right"], default="both")
    parser.add_argument("--drums", help="comma-separated kit codes to use (default: all)")
    parser.add_argument(
        "--marks",
        choices=["normal", "mixed"],
        default="normal",
        help="normal hits only, or ghosts and accents too where they fit",
    )
    parser.add_argument("--title", help="tab title (default: 'random tab, seed N')")
    parser.add_argument("--kit", type=Path, default=DEFAULT_KIT, help="kit.yaml (default: drum_description's)")
    parser.add_argument("--limits", type=Path, default=DEFAULT_LIMITS, help="stroke limits (default: drum_motion's)")
    parser.add_argument("--no-check", action="store_true", help="do not plan the draw with drum_tab check")
    parser.add_argument("--tries", type=int, default=50, help="draws before giving up (default 50)")
    return parser


def generate(args: argparse.Namespace) -> tuple[str, int]:
    """The first draw that plays (every draw with --no-check) and its number; GenerationError when none does."""
    if not (
        args.tempo > 0
        and 1 <= args.grid <= 32
        and args.lead_in >= 0
        and args.duration > args.lead_in
        and 0 < args.min_interval <= args.max_interval
        and args.tries >= 1
    ):
        raise GenerationError(
            "need tempo > 0, grid 1..32, 0 <= lead-in < duration, 0 < min-interval <= max-interval, tries >= 1"
        )
    kit = read_kit(args.kit)
    drums = [d.strip() for d in args.drums.split(",")] if args.drums else None
    unknown = [d for d in drums or [] if d not in dict(kit)]
    if unknown:
        raise GenerationError(f"--drums: unknown {' '.join(unknown)} (the kit has {' '.join(c for c, _ in kit)})")
    limits = read_limits(args.limits)
    command = None if args.no_check else drum_tab_command()
    if not args.no_check and command is None:
        raise GenerationError("drum_tab not found to check the draw (source the workspace, or --no-check)")
    rng = random.Random(args.seed)
    sticks = ["left", "right"] if args.sticks == "both" else [args.sticks]
    last = ""
    for attempt in range(args.tries):
        text = draw(
            rng,
            kit=kit,
            limits=limits,
            sticks=sticks,
            drums=drums,
            tempo=args.tempo,
            grid=args.grid,
            lead_in=args.lead_in,
            duration=args.duration,
            min_interval=args.min_interval,
            max_interval=args.max_interval,
            marks=args.marks,
            title=args.title or f"random tab, seed {args.seed}",
        )
        ok, last = (True, "") if command is None else plays(text, command)
        if ok:
            return text, attempt + 1
    raise GenerationError(f"no playable draw in {args.tries} tries; the last: {last}")


def main(argv: Sequence[str] | None = None) -> int:
    args = argument_parser().parse_args(argv)
    try:
        text, draws = generate(args)
        write_atomically(args.out, text)
        print(f"wrote {args.out} (seed {args.seed}, draw {draws})")
        return 0
    except TabFileError as e:
        print(f"random_tab: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
