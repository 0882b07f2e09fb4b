"""config/stroke_limits.yaml against the planner: every published interval plays, and 3% faster does not.

random_tab and drum_learning's closed loop draw and soften beats right up to these figures, so a limit
that rounds below the edge makes them write tabs the planner refuses."""

import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from tool_paths import DRUM_TAB

from drum_motion import random_tab

LIMITS = random_tab.read_limits(random_tab.DEFAULT_LIMITS)
FASTER = 0.97

pytestmark = pytest.mark.skipif(not DRUM_TAB.exists(), reason="drum_tab is not built")

# (what, drums in the order drum_tab limits plays them, mark, published interval)
CASES = [
    (f"{drum} {mark}", [drum], mark, interval)
    for drum, marks in LIMITS.single_stroke.items()
    for mark, interval in marks.items()
]
CASES += [(f"{'-'.join(pair)} normal", list(pair), "normal", interval) for pair, interval in LIMITS.drum_change.items()]


def check_all(factor: float):
    """drum_tab check on each case's 8 strokes at factor x its limit: (case, played, drum_tab's message)."""

    def one(case):
        what, drums, mark, interval = case
        return (
            what,
            interval * factor,
            *random_tab.plays(random_tab.strokes_tab(drums, mark, interval * factor), [str(DRUM_TAB)]),
        )

    with ThreadPoolExecutor(max_workers=2) as pool:
        return list(pool.map(one, CASES))


def test_the_limits_file_has_every_drum_and_mark():
    assert len(CASES) == 6 * 3 + 6
    assert all(set(marks) == set(random_tab.MARKS) for marks in LIMITS.single_stroke.values())


def test_every_published_limit_plays():
    refused = [f"{what} at {interval:.4f} s: {message}" for what, interval, ok, message in check_all(1.0) if not ok]
    assert not refused, (
        f"{random_tab.DEFAULT_LIMITS}: limits the planner refuses (regenerate it with "
        "`rosrun drum_motion drum_tab limits --yaml`):\n" + "\n".join(refused)
    )


def test_three_percent_faster_is_refused():
    # The limits are the fastest playable: a 1 ms rounding up keeps each well within 3% of the edge.
    played = [f"{what} at {interval:.4f} s" for what, interval, ok, _ in check_all(FASTER) if ok]
    assert not played, (
        f"{random_tab.DEFAULT_LIMITS}: slower than the planner's edge (regenerate it with "
        "`rosrun drum_motion drum_tab limits --yaml`): these still play:\n" + "\n".join(played)
    )
