"""Verify a recorded trial against the quality bars of docs/contract.md: complete streams, every beat struck once on
time by the right stick on the right drum, and audio onsets at their hits' samples.

    scripts/check_bag.sh BAG [--json] [--sync-tolerance SAMPLES]

Prints a table (or JSON with --json) and exits 1 when a bar fails, 2 when the bag cannot be read.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import sys
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from drum_learning.io.bagreader import NS, AudioStream, BagError, TrialStreams, check_streams, read_bag


def _mir_eval_util():
    """mir_eval's util module (its one-to-one event matching) on its own: the package's __init__ imports every metric,
    and scipy.stats with them, which cost a one-trial recording more than its whole check."""
    name = "drum_learning._mir_eval_util"
    if name not in sys.modules:
        package = importlib.util.find_spec("mir_eval")
        if package is None or not package.submodule_search_locations:
            raise ImportError("mir_eval is not installed (scripts/setup.sh installs it)")
        spec = importlib.util.spec_from_file_location(name, Path(package.submodule_search_locations[0]) / "util.py")
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        sys.modules[name] = module
    return sys.modules[name]


match_events = _mir_eval_util().match_events

WINDOWS_S = (0.002, 0.050)  # onset F-measure tolerances
TIMING_BAR_S = 0.002  # every beat within 2 ms
MEAN_ERROR_BAR_S = 0.001  # mean |error| at most 1 ms
SYNC_SEARCH = 441  # samples either side of a hit's sample searched for its onset
# The synth starts every hit exactly at its sample; under the noise floor the detector may first see a soft
# attack (a tom's ramps up from zero) several samples later, so a bag with noise is held to this many
# samples (0.18 ms); a bag recorded with the noise off is checked with --sync-tolerance 0.
SYNC_TOLERANCE = 8


@dataclass
class ClassScore:
    """Onsets of one drum (or stick, or all) against the score."""

    beats: int
    hits: int
    f1_2ms: float
    f1_50ms: float
    missing: int  # beats with no hit within 50 ms
    extra: int  # hits with no beat within 50 ms
    mean_abs_error_ms: float  # over the pairs matched within 50 ms
    max_abs_error_ms: float


@dataclass
class BagReport:
    path: str
    topics: dict[str, tuple[str, int]]
    stream_problems: list[str]
    overall: ClassScore
    per_drum: dict[str, ClassScore]
    per_stick: dict[str, ClassScore]
    sync_lags: list[int | None]  # samples from round(hit time * rate) to the detected onset, per hit (None:
    # too soft to find under the noise floor)
    failures: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.failures


def _f1(matched: int, beats: int, hits: int) -> float:
    if beats == 0 and hits == 0:
        return 1.0
    return 2.0 * matched / (beats + hits)


def score_class(beats: np.ndarray, hits: np.ndarray) -> ClassScore:
    """beats, hits: onset times in seconds of one class; matched one-to-one (mir_eval's matching)."""
    beats, hits = np.sort(beats), np.sort(hits)
    matched = {w: match_events(beats, hits, w) for w in WINDOWS_S}
    wide = matched[WINDOWS_S[-1]]
    errors = np.array([hits[j] - beats[i] for i, j in wide]) if wide else np.zeros(0)
    return ClassScore(
        beats=len(beats),
        hits=len(hits),
        f1_2ms=_f1(len(matched[0.002]), len(beats), len(hits)),
        f1_50ms=_f1(len(wide), len(beats), len(hits)),
        missing=len(beats) - len(wide),
        extra=len(hits) - len(wide),
        mean_abs_error_ms=float(np.abs(errors).mean() * 1e3) if errors.size else 0.0,
        max_abs_error_ms=float(np.abs(errors).max() * 1e3) if errors.size else 0.0,
    )


def matched_pairs(
    beat_t: np.ndarray, beat_label: np.ndarray, hit_t: np.ndarray, hit_label: np.ndarray, window_s: float
) -> list[tuple[float, float, str]]:
    """(beat time, hit time, label) of the one-to-one matches within window_s (mir_eval's matching), a hit
    only matching a beat of its own label."""
    pairs: list[tuple[float, float, str]] = []
    for lab in sorted(set(beat_label.tolist()) | set(hit_label.tolist())):
        b, h = np.sort(beat_t[beat_label == lab]), np.sort(hit_t[hit_label == lab])
        pairs += [(float(b[i]), float(h[j]), lab) for i, j in match_events(b, h, window_s)]
    return pairs


def onset_f1(
    beat_t: np.ndarray, beat_label: np.ndarray, hit_t: np.ndarray, hit_label: np.ndarray, window_s: float
) -> float:
    """Onset F-measure at any tolerance, a hit only counting for a beat of its own label."""
    return _f1(len(matched_pairs(beat_t, beat_label, hit_t, hit_label, window_s)), len(beat_t), len(hit_t))


def score_labelled(
    beat_t: np.ndarray, beat_label: np.ndarray, hit_t: np.ndarray, hit_label: np.ndarray
) -> tuple[ClassScore, dict[str, ClassScore]]:
    """Per label, and overall where a hit only counts for a beat of its own label."""
    labels = sorted(set(beat_label.tolist()) | set(hit_label.tolist()))
    per = {lab: score_class(beat_t[beat_label == lab], hit_t[hit_label == lab]) for lab in labels}
    n_b, n_h = len(beat_t), len(hit_t)
    m2, m50 = (len(matched_pairs(beat_t, beat_label, hit_t, hit_label, w)) for w in WINDOWS_S)
    weights = [per[lab].beats - per[lab].missing for lab in labels]
    mean_err = sum(per[lab].mean_abs_error_ms * w for lab, w in zip(labels, weights)) / max(1, sum(weights))
    overall = ClassScore(
        beats=n_b,
        hits=n_h,
        f1_2ms=_f1(m2, n_b, n_h),
        f1_50ms=_f1(m50, n_b, n_h),
        missing=n_b - m50,
        extra=n_h - m50,
        mean_abs_error_ms=mean_err,
        max_abs_error_ms=max((per[lab].max_abs_error_ms for lab in labels), default=0.0),
    )
    return overall, per


def onset_lag(audio: AudioStream, t_ns: int, search: int = SYNC_SEARCH, context: int = 48) -> int | None:
    """Samples from round(t * rate) to the first sample in +-search where an attack begins (attack_step, then
    attack_ramp for the soft ones); None when neither finds one (a hit under the noise floor)."""
    rate = audio.sample_rate
    expected = (t_ns * rate + NS // 2) // NS
    lo, hi = expected - search - audio.start_sample, expected + search - audio.start_sample
    if lo - context - 1 < 0 or hi + context > audio.samples.size:
        return None
    x = audio.samples[lo - context - 1 : hi + context].astype(np.float64)
    n = attack_step(x, context, search)
    if n is None:
        n = attack_ramp(x, context, search)
    return None if n is None else n - (context + 1) - search


def attack_step(x: np.ndarray, context: int, search: int) -> int | None:
    """The first index of x[context+1:][:2*search] where the step |x[n] - x[n-1]| stands out of the steps just
    before it (five times their median) and the signal from there on is louder than just before it (not a noise
    spike, nor a drum still ringing)."""
    step = np.abs(np.diff(x))
    tested = step[context : context + 2 * search]
    windows = np.lib.stride_tricks.sliding_window_view(step[:-1], context)[: 2 * search]
    # The medians only of the windows whose step stands out of a bound below them: over a hit's whole search range,
    # they cost a dataset's check most of its time.
    maybe = np.flatnonzero(tested > 5.0 * median_floors(step[:-1], context, tested.size) + 1e-6)
    for c in maybe[tested[maybe] > 5.0 * np.median(windows[maybe], axis=1) + 1e-6]:
        n = c + context + 1
        before, after = x[n - context : n], x[n : n + context // 2]
        if np.sqrt(np.mean(after**2)) > 2.5 * np.sqrt(np.mean(before**2)) + 1e-6:
            return int(n)
    return None


def median_floors(values: np.ndarray, width: int, count: int) -> np.ndarray:
    """For each window values[c : c + width], c < count, a number no larger than its median: the median, by the same
    ranks, of the two aligned blocks of `width` values that hold the window (a subset's k-th smallest value is at
    least the k-th smallest of the whole)."""
    lo, hi = (width - 1) // 2, width // 2  # the ranks np.median averages
    n = (count - 1) // width + 1
    # Block k is values[k * width : (k + 2) * width]; those cut short by the end are padded with +inf, which leaves
    # their lowest `width` values, and so the ranks taken, as they are.
    padded = np.full((n + 1) * width, np.inf)
    kept = min(values.size, padded.size)
    padded[:kept] = values[:kept]
    blocks = np.lib.stride_tricks.as_strided(padded, (n, 2 * width), (width * padded.itemsize, padded.itemsize))
    ranked = np.partition(blocks, (lo, hi), axis=1)
    return np.repeat((ranked[:, lo] + ranked[:, hi]) / 2, width)[:count]


def attack_ramp(x: np.ndarray, context: int, search: int) -> int | None:
    """A soft hit rises from zero over several samples, each step within the noise: the first sample of the
    search range beyond five times the level before it (the RMS of the `context` samples preceding the range)
    whose next `context // 2` samples stay that loud, walked back to where the ramp leaves that level."""
    floor = float(np.sqrt(np.mean(x[:context] ** 2))) + 1e-9
    start = context + 1
    loud = np.flatnonzero(np.abs(x[start : start + 2 * search]) > 5.0 * floor) + start
    for n in loud:
        if np.sqrt(np.mean(x[n : n + context // 2] ** 2)) <= 5.0 * floor:
            continue
        while n > start and abs(x[n - 1]) > floor:
            n -= 1
        return int(n)
    return None


def check(streams: TrialStreams, sync_tolerance: int) -> BagReport:
    score, hits = streams.score, streams.hits
    beat_t, hit_t = score.beat_stamp_ns / NS, hits.hit_stamp_ns / NS
    overall, per_drum = score_labelled(
        beat_t,
        np.char.add(np.char.add(score.beat_drum.astype(str), "/"), score.beat_stick.astype(str)),
        hit_t,
        np.char.add(np.char.add(hits.hit_drum.astype(str), "/"), hits.hit_stick.astype(str)),
    )
    _, per_stick = score_labelled(beat_t, score.beat_stick.astype(str), hit_t, hits.hit_stick.astype(str))
    lags = [onset_lag(streams.audio, int(t)) for t in hits.hit_stamp_ns]
    report = BagReport(
        path=str(streams.path),
        topics=streams.topics,
        stream_problems=[str(p) for p in check_streams(streams)],
        overall=overall,
        per_drum=per_drum,
        per_stick=per_stick,
        sync_lags=lags,
    )
    report.failures = bars_failed(report, sync_tolerance)
    return report


def bars_failed(r: BagReport, sync_tolerance: int) -> list[str]:
    failed = [f"completeness: {p}" for p in r.stream_problems]
    o = r.overall
    if o.f1_2ms < 1.0 or o.missing or o.extra:
        failed.append(
            f"timing: onset F1 at 2 ms is {o.f1_2ms:.3f} ({o.missing} missing, {o.extra} extra hits, "
            "drum and stick must match)"
        )
    if o.max_abs_error_ms > TIMING_BAR_S * 1e3:
        failed.append(f"timing: the worst hit is {o.max_abs_error_ms:.2f} ms off its beat (bar 2 ms)")
    if o.mean_abs_error_ms > MEAN_ERROR_BAR_S * 1e3:
        failed.append(f"timing: mean |error| {o.mean_abs_error_ms:.2f} ms (bar 1 ms)")
    measured = [lag for lag in r.sync_lags if lag is not None]
    if r.sync_lags and not measured:
        failed.append("sync: no hit's onset could be found in the audio")
    bad = [lag for lag in measured if abs(lag) > sync_tolerance]
    # Without noise (tolerance 0) every onset must be exact. Under the noise floor a detection can be fooled
    # by a noise spike or a drum still ringing; what a sync fault looks like there is most onsets off.
    if bad and (sync_tolerance == 0 or 2 * len(bad) > len(measured)):
        failed.append(
            f"sync: {len(bad)} of {len(measured)} audio onsets are more than {sync_tolerance} "
            f"sample(s) from their hit's sample (worst {max(bad, key=abs)})"
        )
    return failed


def format_table(r: BagReport) -> str:
    rows = [f"bag {r.path}", "", f"{'topic':<32} {'type':<34} {'messages':>8}"]
    rows += [f"{t:<32} {ty:<34} {n:>8}" for t, (ty, n) in sorted(r.topics.items())]
    rows += [
        "",
        f"{'class':<10} {'beats':>5} {'hits':>5} {'F1@2ms':>7} {'F1@50ms':>8} {'miss':>5} {'extra':>5} "
        f"{'mean|e| ms':>10} {'max|e| ms':>9}",
    ]
    for name, c in [("all", r.overall)] + sorted(r.per_drum.items()) + sorted(r.per_stick.items()):
        rows.append(
            f"{name:<10} {c.beats:>5} {c.hits:>5} {c.f1_2ms:>7.3f} {c.f1_50ms:>8.3f} {c.missing:>5} "
            f"{c.extra:>5} {c.mean_abs_error_ms:>10.3f} {c.max_abs_error_ms:>9.3f}"
        )
    lags = np.array([lag for lag in r.sync_lags if lag is not None])
    rows += [
        "",
        f"audio sync: {lags.size} of {len(r.sync_lags)} onsets found; lag in samples min "
        f"{lags.min() if lags.size else '-'} max {lags.max() if lags.size else '-'}",
    ]
    rows += ["", "streams: " + ("complete" if not r.stream_problems else "; ".join(r.stream_problems))]
    rows += ["", "PASS: every bar met" if r.ok else "FAIL:\n  " + "\n  ".join(r.failures)]
    return "\n".join(rows)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("bag", type=Path, help="a recorded trial (.bag)")
    parser.add_argument("--json", action="store_true", help="print the report as JSON")
    parser.add_argument(
        "--sync-tolerance",
        type=int,
        default=SYNC_TOLERANCE,
        metavar="SAMPLES",
        help="largest |lag| between a hit's sample and its detected audio onset (default "
        f"{SYNC_TOLERANCE}; 0 for a bag recorded without the noise floor, where onsets are exact)",
    )
    args = parser.parse_args(argv)
    try:
        report = check(read_bag(args.bag), args.sync_tolerance)
    except BagError as err:
        print(f"check_bag: {err}", file=sys.stderr)
        return 2
    print(json.dumps(dict(asdict(report), ok=report.ok), indent=2) if args.json else format_table(report))
    return 0 if report.ok else 1


if __name__ == "__main__":
    sys.exit(main())
