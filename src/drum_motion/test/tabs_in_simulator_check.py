#!/usr/bin/env python3
"""rostest helper (not a pytest file): every tab in tabs/ played by the real drum_planner on the real drum_sim,
one trial after another without restarting either node. For each tab: exactly one hit per beat, on the beat's
drum, by the beat's stick, within 2 ms of its time; mean |error| at most 1 ms. Prints a table of the figures."""

import threading
import time
import unittest
from dataclasses import dataclass
from pathlib import Path

import rospy
import rostest

from drum_msgs.msg import DrumHits, Score, TrialDone
from drum_msgs.srv import PlayTab

MAX_ERROR_MS = 2.0
MAX_MEAN_ERROR_MS = 1.0


@dataclass
class TabFigures:
    tab: str
    beats: int
    hits: int
    max_error_ms: float
    mean_error_ms: float
    problems: list[str]


class Listener:
    """Everything the simulator and the planner publish that the check needs, kept in arrival order."""

    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.hits: list[tuple[int, str, str]] = []  # (stamp ns, drum, stick)
        self.scores: list[Score] = []
        self.done: list[TrialDone] = []
        self.hits_covered_ns = 0  # the latest window_end of /drum/hits: every hit before it has arrived
        rospy.Subscriber("/drum/hits", DrumHits, self._on_hits, queue_size=None)
        rospy.Subscriber("/drum/score", Score, self._on_score, queue_size=None)
        rospy.Subscriber("/drum_sim/trial_done", TrialDone, self._on_done, queue_size=None)

    def _on_hits(self, msg: DrumHits) -> None:
        with self.lock:
            self.hits.extend((h.stamp.to_nsec(), h.drum, h.stick) for h in msg.hits)
            self.hits_covered_ns = max(self.hits_covered_ns, msg.window_end.to_nsec())

    def _on_score(self, msg: Score) -> None:
        with self.lock:
            self.scores.append(msg)

    def _on_done(self, msg: TrialDone) -> None:
        with self.lock:
            self.done.append(msg)

    def wait(self, what: str, count: int, timeout_s: float) -> None:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            with self.lock:
                if len(getattr(self, what)) >= count:
                    return
            time.sleep(0.02)
        raise AssertionError(f"no {what} message #{count} within {timeout_s:.0f} s of wall time")

    def wait_for_hits_until(self, end_ns: int, timeout_s: float) -> None:
        """TrialDone and the hits come on connections of their own: on a busy machine the trial's last hits windows
        may still be on their way when TrialDone arrives."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            with self.lock:
                if self.hits_covered_ns >= end_ns:
                    return
            time.sleep(0.02)
        raise AssertionError(f"/drum/hits windows did not reach {end_ns / 1e9:.3f} s within {timeout_s:.0f} s")


def compare(tab: str, score: Score, hits: list[tuple[int, str, str]]) -> TabFigures:
    """Beats and hits per (drum, stick), each class in time order: the n-th hit must be the n-th beat's."""
    by_class: dict[tuple[str, str], tuple[list[int], list[int]]] = {}
    for b in score.beats:
        by_class.setdefault((b.drum, b.stick), ([], []))[0].append(b.stamp.to_nsec())
    for t, drum, stick in hits:
        by_class.setdefault((drum, stick), ([], []))[1].append(t)
    errors_ms: list[float] = []
    problems: list[str] = []
    for (drum, stick), (beat_t, hit_t) in sorted(by_class.items()):
        if len(beat_t) != len(hit_t):
            problems.append(f"{drum} by the {stick} stick: {len(beat_t)} beats, {len(hit_t)} hits")
            continue
        for b, h in zip(sorted(beat_t), sorted(hit_t)):
            errors_ms.append((h - b) / 1e6)
            if abs(h - b) / 1e6 > MAX_ERROR_MS:
                problems.append(f"{drum} beat at {b / 1e9:.3f} s struck {(h - b) / 1e6:+.3f} ms off")
    abs_errors = [abs(e) for e in errors_ms]
    return TabFigures(
        tab,
        len(score.beats),
        len(hits),
        max(abs_errors, default=0.0),
        sum(abs_errors) / len(abs_errors) if abs_errors else 0.0,
        problems,
    )


class TabsInSimulatorTest(unittest.TestCase):
    def test_every_tab_is_struck_on_time(self) -> None:
        rospy.init_node("tabs_in_simulator_check")
        tabs = sorted(Path(rospy.get_param("~tabs")).rglob("*.tab"))  # tabs/grooves/ too
        self.assertGreaterEqual(len(tabs), 12, f"tabs in {rospy.get_param('~tabs')}")
        listener = Listener()
        rospy.wait_for_service("/drum_planner/play", timeout=60.0)
        play = rospy.ServiceProxy("/drum_planner/play", PlayTab)
        figures: list[TabFigures] = []
        for n, tab in enumerate(tabs, start=1):
            reply = play(tab_text=tab.read_text(), source=str(tab))
            self.assertTrue(reply.ok, reply.message)
            listener.wait("scores", n, 30.0)
            listener.wait("done", n, 120.0)
            listener.wait_for_hits_until(listener.done[n - 1].end.to_nsec(), 60.0)
            with listener.lock:
                done, score = listener.done[n - 1], listener.scores[n - 1]
                hits = [h for h in listener.hits if done.start.to_nsec() <= h[0] < done.end.to_nsec()]
            self.assertTrue(done.ok, f"{tab.name}: {done.message}")
            figures.append(compare(tab.name, score, hits))
        print(f"\n{'tab':<24}{'beats':>6}{'hits':>6}{'max |err| ms':>14}{'mean |err| ms':>15}")
        for f in figures:
            print(f"{f.tab:<24}{f.beats:>6}{f.hits:>6}{f.max_error_ms:>14.4f}{f.mean_error_ms:>15.4f}")
        for f in figures:
            self.assertEqual(f.problems, [], f.tab)
            self.assertEqual(f.hits, f.beats, f.tab)
            self.assertLessEqual(f.max_error_ms, MAX_ERROR_MS, f.tab)
            self.assertLessEqual(f.mean_error_ms, MAX_MEAN_ERROR_MS, f.tab)


if __name__ == "__main__":
    rostest.rosrun("drum_motion", "tabs_in_simulator", TabsInSimulatorTest)
