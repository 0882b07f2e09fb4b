"""Every tab in tabs/ played by the real planner on the real simulator (one long-lived set of nodes):
exactly one hit per beat, on the right drum, by the right stick, within 2 ms; mean |error| at most 1 ms."""
from pathlib import Path

import pytest

from drum_learning import check_bag
from drum_learning.bagreader import read_bag
from drum_learning.rosworker import DrumWorker

ROOT = Path(__file__).resolve().parents[3]
TABS = sorted((ROOT / "tabs").glob("*.tab"))


@pytest.fixture(scope="module")
def worker(tmp_path_factory):
    with DrumWorker(tmp_path_factory.mktemp("tabs_worker"), seed=1) as w:
        yield w


@pytest.mark.parametrize("tab", TABS, ids=[t.stem for t in TABS])
def test_tab_is_struck_on_time(worker: DrumWorker, tab: Path, tmp_path: Path) -> None:
    bag = tmp_path / f"{tab.stem}.bag.partial"
    worker.play(tab.read_text(), str(tab), bag)
    report = check_bag.check(read_bag(bag), check_bag.SYNC_TOLERANCE)
    o = report.overall
    assert (o.beats, o.missing, o.extra) == (o.hits, 0, 0), check_bag.format_table(report)
    assert o.f1_2ms == 1.0 and o.max_abs_error_ms <= 2.0 and o.mean_abs_error_ms <= 1.0
    assert report.ok, check_bag.format_table(report)


def test_there_are_at_least_twelve_tabs() -> None:
    assert len(TABS) >= 12
