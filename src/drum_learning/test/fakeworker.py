"""A stand-in for DrumWorker in the simulator pool's tests: it 'plays' a job by writing a synthetic trial bag
(bagfactory) whose hits are known, and can die, refuse or fail to start on cue."""

from __future__ import annotations

import os
from pathlib import Path

from bagfactory import SyntheticTrial, write_trial_bag

from drum_learning.ros.rosworker import TrialOutcome, WorkerError

HITS = ((0.2, "SD", 1.5), (0.45, "HH", 1.05))


class FakeWorker:
    def __init__(self, log_dir: Path, overrides=None, seed: int = 0):
        self.log_dir = Path(log_dir)

    def start(self) -> None:
        if os.environ.get("FAKE_WORKER_FAIL_START"):
            raise WorkerError("roscore did not come up (on cue)")

    def stop(self) -> None:
        pass

    def check_alive(self) -> None:
        pass

    def _record(self, partial: Path) -> TrialOutcome:
        crash_marker = partial.parent / "crashed_once"
        if partial.name.startswith("crash") and not crash_marker.exists():
            crash_marker.write_text("x")
            os._exit(3)  # the whole worker process dies mid-trial, as under kill -9
        write_trial_bag(partial, SyntheticTrial(title="", hits=HITS))
        return TrialOutcome(500_000_000, 1_500_000_000, 1)

    def play_trajectory(self, msg, partial: Path) -> TrialOutcome:
        assert len(msg.joint_names) == 14 and msg.points
        return self._record(partial)

    def play(self, tab_text: str, source: str, partial: Path) -> TrialOutcome:
        if "refuse" in tab_text:
            raise WorkerError("drum_planner: beat 3 is too fast for the left stick")
        return self._record(partial)
