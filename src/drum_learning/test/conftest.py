"""Shared fixtures: synthesised trial bags (bagfactory) and a tiny configuration that trains in seconds."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
PACKAGE_SRC = HERE.parent / "src"
WORKSPACE = HERE.parents[2]
# Importable without sourcing the workspace too: the package sources, and the generated drum_msgs.
for extra in (HERE, PACKAGE_SRC, WORKSPACE / "devel" / "lib" / "python3" / "dist-packages"):
    if extra.is_dir() and str(extra) not in sys.path:
        sys.path.insert(0, str(extra))

import torch  # noqa: E402
from bagfactory import Defects, SyntheticTrial, write_trial_bag  # noqa: E402

torch.set_num_threads(1)  # 2 cores shared with compilers: more threads only spin

# Small on purpose: 16x16 images, 16 mel bands, narrow layers.
TINY = {
    "image_size": 16,
    "n_mels": 16,
    "columns_per_frame": 2,
    "n_fft": 256,
    "image_channels": [4, 8],
    "image_features": 8,
    "audio_channels": [4],
    "audio_features": 6,
    "fusion_hidden": 16,
    "lstm_hidden": 12,
    "window": 8,
    "stride": 4,
    "batch_size": 4,
}

TABS = {
    "Rock A": dict(motion=1.0, seed=1),
    "Rock B": dict(motion=0.6, seed=2, hits=((0.3, "RC", 1.0), (0.6, "T2", 2.0))),
    "Fill C": dict(motion=1.4, seed=3, hits=((0.25, "CC", 2.5),)),
    "Fill D": dict(motion=0.8, seed=4),
}


@pytest.fixture(scope="session")
def good_bags(tmp_path_factory) -> dict[str, Path]:
    """Four whole trials of four tabs, 1 s each, plus a second take of "Rock A"."""
    root = tmp_path_factory.mktemp("bags")
    bags = {
        title: write_trial_bag(root / f"{title.replace(' ', '_').lower()}.bag", SyntheticTrial(title=title, **kw))
        for title, kw in TABS.items()
    }
    bags["Rock A take 2"] = write_trial_bag(root / "rock_a_2.bag", SyntheticTrial(title="Rock A", motion=1.1, seed=5))
    return bags


@pytest.fixture(scope="session")
def bag_dir(good_bags) -> Path:
    return next(iter(good_bags.values())).parent


@pytest.fixture(scope="session")
def default_bag(tmp_path_factory) -> Path:
    return write_trial_bag(tmp_path_factory.mktemp("default") / "trial.bag", SyntheticTrial())


def make_bag(path: Path, **defects) -> Path:
    return write_trial_bag(path, SyntheticTrial(defects=Defects(**defects)))


@pytest.fixture(autouse=True)
def package_logger_restored():
    """A job's main() sets up the package logger for a terminal (its own handler, no propagation); the next test's
    caplog must still see the package's records, so its state is put back after every test."""
    import logging

    package = logging.getLogger("drum_learning")
    saved = (list(package.handlers), package.level, package.propagate)
    yield
    package.handlers[:], package.level, package.propagate = saved[0], saved[1], saved[2]
