"""Random playable tabs for datasets, from drum_motion's generator (`rosrun drum_motion random_tab`), run
in this process (a dataset draws hundreds; a process and a planner start per draw would dominate)."""

from __future__ import annotations

import argparse
import functools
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


@functools.cache
def scheme_options(kind: str) -> argparse.Namespace:
    """random_tab's options for a dataset kind, parsed once (a dataset draws hundreds of tabs of each kind)."""
    return generator().argument_parser().parse_args(["-", "--seed", "0", "--no-check", *SCHEMES[kind]])


def random_tab(kind: str, seed: int) -> str:
    """The tab random_tab draws for this kind and seed (deterministic). It keeps within the planner's stroke
    limits but is not planned here: the worker's planner has the last word."""
    gen = generator()
    try:
        text, _ = gen.generate(argparse.Namespace(**{**vars(scheme_options(kind)), "seed": seed}))
    except gen.GenerationError as e:
        raise RuntimeError(f"random_tab --seed {seed} ({kind}) failed: {e}") from e
    return text


def stroke_limits():
    """drum_motion's stroke limits (config/stroke_limits.yaml) as random_tab reads them (its Limits)."""
    gen = generator()
    return gen.read_limits(gen.DEFAULT_LIMITS)
