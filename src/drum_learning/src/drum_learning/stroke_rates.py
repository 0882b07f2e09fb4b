"""The fastest single strokes and drum changes each stick plays in the simulator: for every drum and loudness
mark, a tab of 8 strokes at the planner's published limit (drum_motion's config/stroke_limits.yaml, `drum_tab
limits`), and for every pair of a stick's drums 8 normal strokes alternating between them at the published
drum-change limit, played by the real planner on the real simulator and checked as every tab is: exactly
one hit per beat, on the right drum, by the right stick, within 2 ms. Each figure also names the joint that
binds it: the one the planner names when it refuses the same tab 3% faster.

    python -m drum_learning.stroke_rates [--out results/bench/strokes.json] [--count 8] [--work DIR]

Prints the joint acceleration limits the planner used, a table per drum and mark and per drum change, then
the fastest rate per stick and mark; exits 1 when a trial at a published limit is refused or misses the bar
(bench/strokes runs it).
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import tempfile
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

from drum_learning import check_bag
from drum_learning.data.random_tabs import generator, stroke_limits
from drum_learning.io.bagreader import BagError, read_bag
from drum_learning.ros.rosworker import DrumWorker, TabRejected, WorkerError


@dataclass
class TrialFigures:
    """One tab played in the simulator, against the timing bars of check_bag."""

    beats: int
    hits: int
    missing: int
    extra: int
    max_abs_error_ms: float
    mean_abs_error_ms: float

    @property
    def one_hit_per_beat_within_2ms(self) -> bool:
        """Every beat struck once, on its drum by its stick (check_bag matches drum/stick labels), within 2 ms."""
        return (
            self.hits == self.beats
            and not self.missing
            and not self.extra
            and self.max_abs_error_ms <= check_bag.TIMING_BAR_S * 1e3
        )


def play_and_check(worker: DrumWorker, tab_text: str, source: str, bag: Path) -> check_bag.BagReport:
    """Plays the tab into `bag` (a .partial the caller may delete) and checks the recording."""
    worker.play(tab_text, source, bag)
    return check_bag.check(read_bag(bag), check_bag.SYNC_TOLERANCE)


def figures_of(report: check_bag.BagReport) -> TrialFigures:
    o = report.overall
    return TrialFigures(
        beats=o.beats,
        hits=o.hits,
        missing=o.missing,
        extra=o.extra,
        max_abs_error_ms=o.max_abs_error_ms,
        mean_abs_error_ms=o.mean_abs_error_ms,
    )


FASTER = 0.97  # the binding joint: what the planner names refusing the tab this much faster


@dataclass
class StrokeTrial:
    stick: str
    drum: str  # one drum, or "A-B" for normal strokes alternating between two
    mark: str
    interval_s: float
    figures: TrialFigures | None  # None: not played
    problem: str = ""  # why it failed: the planner's refusal or the bars missed
    binds: str = ""  # the joint (and what of it) that refuses the tab 3% faster

    @property
    def ok(self) -> bool:
        return self.figures is not None and self.figures.one_hit_per_beat_within_2ms and not self.problem

    @property
    def strokes_per_s(self) -> float:
        return 1.0 / self.interval_s


def binding_joint(drums: Sequence[str], mark: str, interval_s: float, count: int) -> str:
    """What the planner names refusing the tab FASTER times the interval ("left_w1 acceleration", ...)."""
    gen = generator()
    ok, message = gen.plays(gen.strokes_tab(list(drums), mark, interval_s * FASTER, count), gen.drum_tab_command())
    if ok:
        return "(plays 3% faster)"
    found = re.search(r"needs [-0-9.]+ (rad/s\^2|rad/s|rad) at (\w+)", message)
    if not found:
        return message.strip().splitlines()[-1] if message.strip() else "?"
    what = {"rad/s^2": "acceleration", "rad/s": "velocity", "rad": "position"}[found.group(1)]
    return f"{found.group(2)} {what}"


def play_strokes(
    worker: DrumWorker, stick: str, drums: Sequence[str], mark: str, interval_s: float, count: int, work: Path
) -> StrokeTrial:
    drum = "-".join(drums)
    source = f"strokes_{drum}_{mark}"
    bag = work / f"{source}.bag.partial"
    binds = binding_joint(drums, mark, interval_s, count)
    try:
        report = play_and_check(worker, generator().strokes_tab(list(drums), mark, interval_s, count), source, bag)
    except TabRejected as e:
        return StrokeTrial(stick, drum, mark, interval_s, None, f"refused by the planner: {e}", binds)
    except BagError as e:
        return StrokeTrial(stick, drum, mark, interval_s, None, f"{bag}: unreadable recording: {e}", binds)
    finally:
        bag.unlink(missing_ok=True)  # an 8-stroke trial with camera images is tens of MB
    figures = figures_of(report)
    problem = (
        ""
        if figures.one_hit_per_beat_within_2ms
        else (
            f"{figures.hits} hits for {figures.beats} beats ({figures.missing} missing, {figures.extra} extra), "
            f"worst {figures.max_abs_error_ms:.3f} ms"
        )
    )
    return StrokeTrial(stick, drum, mark, interval_s, figures, problem, binds)


def measure(worker: DrumWorker, count: int, work: Path) -> list[StrokeTrial]:
    """Every drum of the kit (its own stick) and mark at the published single-stroke limit, then every drum
    change of the file at its limit (normal strokes)."""
    gen = generator()
    limits = stroke_limits()
    kit = dict(gen.read_kit(gen.DEFAULT_KIT))
    trials = []
    for drum, stick in kit.items():
        for mark in gen.MARKS:
            interval = limits.single_stroke.get(drum, {}).get(mark)
            if interval is None:
                trials.append(
                    StrokeTrial(
                        stick,
                        drum,
                        mark,
                        float("nan"),
                        None,
                        f"{gen.DEFAULT_LIMITS}: no single_stroke limit for {drum} {mark}",
                    )
                )
                continue
            trials.append(play_strokes(worker, stick, [drum], mark, interval, count, work))
    for pair, interval in sorted(limits.drum_change.items()):
        trials.append(play_strokes(worker, kit[pair[0]], list(pair), "normal", interval, count, work))
    return trials


def joint_limits() -> dict[str, float]:
    """drum_description's config/joint_limits.yaml: joint -> max_acceleration (rad/s^2), as the planner reads it."""
    import yaml

    package = Path(
        subprocess.run(
            ["rospack", "find", "drum_description"], check=True, capture_output=True, text=True
        ).stdout.strip()
    )
    data = yaml.safe_load((package / "config" / "joint_limits.yaml").read_text())
    return {joint: float(v["max_acceleration"]) for joint, v in data["joint_limits"].items()}


def fastest_per_stick(trials: Sequence[StrokeTrial]) -> dict[str, dict[str, StrokeTrial]]:
    """stick -> mark -> the fastest trial that met the bar (and "any": the fastest of every mark)."""
    best: dict[str, dict[str, StrokeTrial]] = {}
    for t in trials:
        if not t.ok or "-" in t.drum:
            continue
        for key in (t.mark, "any"):
            current = best.setdefault(t.stick, {}).get(key)
            if current is None or t.interval_s < current.interval_s:
                best[t.stick][key] = t
    return best


def format_tables(trials: Sequence[StrokeTrial], marks: Sequence[str], limits: dict[str, float] | None = None) -> str:
    rows = []
    if limits:
        rows += [
            "joint acceleration limits the planner used (rad/s^2, drum_description config/joint_limits.yaml)",
            "  ".join(f"{j} {a:g}" for j, a in limits.items()),
            "",
        ]
    rows += [
        f"{'stick':<6} {'drum':<5} {'mark':<6} {'interval s':>10} {'strokes/s':>9} {'max|e| ms':>9} "
        f"{'mean|e| ms':>10} {'hits ok':>8}  binds (3% faster)"
    ]
    for t in trials:
        f = t.figures
        rows.append(
            f"{t.stick:<6} {t.drum:<5} {t.mark:<6} {t.interval_s:>10.3f} {t.strokes_per_s:>9.2f} "
            f"{f.max_abs_error_ms if f else float('nan'):>9.3f} {f.mean_abs_error_ms if f else float('nan'):>10.3f} "
            f"{(f'{f.hits}/{f.beats}' if f else '-') + (' ok' if t.ok else ' NO'):>8}  {t.binds}"
            + (f"  {t.problem}" if t.problem else "")
        )
    rows += [
        "",
        "fastest single strokes per stick that met the bar (strokes/s, drum)",
        f"{'stick':<6} " + " ".join(f"{m:>14}" for m in [*marks, "any"]),
    ]
    for stick, best in sorted(fastest_per_stick(trials).items()):
        cells = [f"{best[m].strokes_per_s:.2f} ({best[m].drum})" if m in best else "-" for m in [*marks, "any"]]
        rows.append(f"{stick:<6} " + " ".join(f"{c:>14}" for c in cells))
    return "\n".join(rows)


def to_json(trials: Sequence[StrokeTrial], count: int, limits: dict[str, float] | None = None) -> dict:
    return {
        "joint_limits": limits or {},
        "trials": [
            {
                **{k: v for k, v in asdict(t).items() if k != "figures"},
                "strokes_per_s": t.strokes_per_s,
                "ok": t.ok,
                **(asdict(t.figures) if t.figures else {}),
            }
            for t in trials
        ],
        "fastest_per_stick": {
            stick: {
                m: {"drum": t.drum, "interval_s": t.interval_s, "strokes_per_s": t.strokes_per_s, "binds": t.binds}
                for m, t in best.items()
            }
            for stick, best in fastest_per_stick(trials).items()
        },
        "strokes_per_trial": count,
        "note": "each trial: that many strokes of one mark on one drum at the published single-stroke limit, or "
        "normal strokes alternating between two drums (drum A-B) at the published drum-change limit "
        "(drum_motion config/stroke_limits.yaml), real planner and simulator; ok: one hit per beat on "
        "the right drum by the right stick, every one within 2 ms; binds: the joint the planner names "
        "refusing the same tab 3% faster",
    }


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m drum_learning.stroke_rates",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "--out",
        type=Path,
        default=Path("results/bench/strokes.json"),
        help="JSON written here (default results/bench/strokes.json)",
    )
    parser.add_argument("--count", type=int, default=8, help="strokes per trial (default 8, as drum_tab limits)")
    parser.add_argument("--work", type=Path, help="worker logs and bags here (default: a temporary folder)")
    args = parser.parse_args(argv)
    if args.count < 2:
        parser.error("--count must be at least 2 (an interval needs two strokes)")
    with tempfile.TemporaryDirectory(prefix="stroke_rates_") as tmp:
        work = args.work or Path(tmp)
        work.mkdir(parents=True, exist_ok=True)
        try:
            with DrumWorker(work / "worker", seed=1) as worker:
                trials = measure(worker, args.count, work)
        except WorkerError as e:
            print(f"stroke_rates: the simulator worker failed (--work DIR keeps its logs): {e}")
            return 1
    limits = joint_limits()
    print(format_tables(trials, list(generator().MARKS), limits))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(to_json(trials, args.count, limits), indent=2) + "\n")
    print(f"\nwrote {args.out}")
    failed = [t for t in trials if not t.ok]
    for t in failed:
        print(f"stroke_rates: {t.drum} {t.mark} at {t.interval_s:.3f} s ({t.stick} stick): {t.problem}")
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
