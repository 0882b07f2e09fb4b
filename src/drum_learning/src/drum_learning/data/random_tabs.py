"""Random playable tabs for datasets, from drum_motion's generator (`rosrun drum_motion random_tab`), run
in this process (a dataset draws hundreds; a process and a planner start per draw would dominate)."""

from __future__ import annotations

import contextlib
import io
import tempfile
from pathlib import Path
from types import ModuleType

SCHEMES = {  # dataset kind -> random_tab options
    "paper": [],  # the paper's trials: each stick every 0.4-0.9 s
    "groove": ["--marks", "mixed", "--min-interval", "0.35", "--max-interval", "0.7"],
    # human tempi: a stick's strokes 0.125-0.5 s apart (eighths at 120 to sixteenths at 120 on one stick),
    # drawn within the planner's published stroke limits as every scheme is
    "human": ["--marks", "mixed", "--min-interval", "0.125", "--max-interval", "0.5"],
    # the evaluation's held-out family (no default dataset draws it): trials twice as long, on a 120 BPM grid
    # (0.125 s cells, not 0.1 s), each stick every 0.45-0.9 s
    "long": ["--duration", "6", "--tempo", "120", "--min-interval", "0.45", "--max-interval", "0.9"],
}


def generator() -> ModuleType:
    """drum_motion's tab generator (the module behind `rosrun drum_motion random_tab`)."""
    from drum_motion import random_tab as module

    return module


def random_tab(kind: str, seed: int) -> str:
    """The tab random_tab draws for this kind and seed (deterministic). It keeps within the planner's stroke
    limits but is not planned here: the worker's planner has the last word."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "random.tab"
        with contextlib.redirect_stdout(io.StringIO()):  # its "wrote FILE" line would break the progress bar
            status = generator().main([str(out), "--seed", str(seed), "--no-check", *SCHEMES[kind]])
        if status != 0:
            raise RuntimeError(f"random_tab --seed {seed} ({kind}) failed")
        return out.read_text()


def stroke_limits():
    """drum_motion's stroke limits (config/stroke_limits.yaml) as random_tab reads them (its Limits)."""
    gen = generator()
    return gen.read_limits(gen.DEFAULT_LIMITS)
