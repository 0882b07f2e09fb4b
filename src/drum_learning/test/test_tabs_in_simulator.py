"""Every tab in tabs/ played by the real planner on the real simulator (one long-lived set of nodes):
exactly one hit per beat, on the right drum, by the right stick, within 2 ms; mean |error| at most 1 ms.
The figures of every tab are printed at the end of the run."""

from pathlib import Path

import pytest
import rospkg

from drum_learning import check_bag
from drum_learning.data.random_tabs import generator, random_tab, stroke_limits
from drum_learning.ros.rosworker import DrumWorker
from drum_learning.stroke_rates import (
    TrialFigures,
    fastest_per_stick,
    figures_of,
    format_tables,
    play_and_check,
    play_strokes,
)

TABS = sorted((Path(rospkg.RosPack().get_path("drum_tabs")) / "tabs").rglob("*.tab"))  # tabs/grooves/ too


@pytest.fixture(scope="module")
def worker(tmp_path_factory):
    with DrumWorker(tmp_path_factory.mktemp("tabs_worker"), seed=1) as w:
        yield w


@pytest.fixture(scope="module")
def played(figures) -> dict[str, TrialFigures]:
    """Each tab's figures, as a table in the run's summary (passing tests' output is captured)."""
    rows: dict[str, TrialFigures] = {}
    yield rows
    lines: list[str] = [f"{'tab':<22} {'beats':>5} {'hits':>5} {'max|e| ms':>9} {'mean|e| ms':>10}"]
    lines += [
        f"{name:<22} {f.beats:>5} {f.hits:>5} {f.max_abs_error_ms:>9.3f} {f.mean_abs_error_ms:>10.3f}"
        for name, f in rows.items()
    ]
    if rows:
        beats = sum(f.beats for f in rows.values())
        mean = sum(f.mean_abs_error_ms * f.beats for f in rows.values()) / max(1, beats)
        lines.append(
            f"{f'all {len(rows)} tabs':<22} {beats:>5} {sum(f.hits for f in rows.values()):>5} "
            f"{max(f.max_abs_error_ms for f in rows.values()):>9.3f} {mean:>10.3f}"
        )
    figures["tabs/ in the simulator: onset error per tab"] = lines


@pytest.mark.parametrize("tab", TABS, ids=[t.stem for t in TABS])
def test_tab_is_struck_on_time(worker: DrumWorker, played: dict[str, TrialFigures], tab: Path, tmp_path: Path) -> None:
    report = play_and_check(worker, tab.read_text(), str(tab), tmp_path / f"{tab.stem}.bag.partial")
    played[tab.stem] = figures_of(report)
    o = report.overall
    assert (o.beats, o.missing, o.extra) == (o.hits, 0, 0), check_bag.format_table(report)
    assert o.f1_2ms == 1.0 and o.max_abs_error_ms <= 2.0 and o.mean_abs_error_ms <= 1.0
    assert report.ok, check_bag.format_table(report)


def test_there_are_at_least_twelve_tabs() -> None:
    assert len(TABS) >= 12


def test_the_fastest_published_strokes_meet_the_bar(worker: DrumWorker, tmp_path: Path) -> None:
    # bench/strokes' trial (drum_learning.stroke_rates) on the fastest single-stroke limit of the file.
    gen = generator()
    kit = dict(gen.read_kit(gen.DEFAULT_KIT))
    interval, drum, mark = min(
        (v, d, m) for d, marks in stroke_limits().single_stroke.items() for m, v in marks.items()
    )
    trial = play_strokes(worker, kit[drum], [drum], mark, interval, 8, tmp_path)
    assert trial.ok, trial.problem
    assert fastest_per_stick([trial]) == {kit[drum]: {mark: trial, "any": trial}}
    assert f"{kit[drum]:<6} {drum:<5} {mark:<6}" in format_tables([trial], list(gen.MARKS))


def test_the_fastest_published_drum_change_meets_the_bar(worker: DrumWorker, tmp_path: Path) -> None:
    # The fastest drum change of the file, the stick alternating between the two drums at its limit.
    gen = generator()
    kit = dict(gen.read_kit(gen.DEFAULT_KIT))
    interval, pair = min((v, p) for p, v in stroke_limits().drum_change.items())
    trial = play_strokes(worker, kit[pair[0]], list(pair), "normal", interval, 8, tmp_path)
    assert trial.ok, trial.problem
    assert trial.figures.beats == 8 and trial.drum == "-".join(pair)


@pytest.mark.parametrize("seed", [1, 2])
def test_the_human_tempo_scheme_passes_check_bag(worker: DrumWorker, tmp_path: Path, seed: int) -> None:
    # generate_dataset --schemes human: a tab drawn at human tempi (strokes 0.125-0.5 s apart per stick)
    text = random_tab("human", seed)
    report = play_and_check(worker, text, f"human_{seed}", tmp_path / f"human_{seed}.bag.partial")
    assert report.ok and report.overall.f1_2ms == 1.0, check_bag.format_table(report)
