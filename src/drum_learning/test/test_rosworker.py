"""ros.rosworker's ManagedProcess: a child that ignores SIGINT, as one started from a shell's background job does, is
still stopped by its signal, not left to the SIGKILL at the end of its grace."""

from __future__ import annotations

import signal
import sys
import time
from pathlib import Path

from drum_learning.ros.rosworker import ManagedProcess


def test_a_child_that_ignores_sigint_is_stopped_by_sigterm(tmp_path: Path) -> None:
    program = (
        "import signal, time; signal.signal(signal.SIGINT, signal.SIG_IGN); print('up', flush=True); time.sleep(60)"
    )
    child = ManagedProcess("sleeper", [sys.executable, "-c", program], {}, tmp_path)
    while "up" not in child.log_path.read_text():
        assert child.alive(), child.tail()
        time.sleep(0.01)
    child.stop(grace_s=10.0)
    assert child.proc.returncode == -signal.SIGTERM
