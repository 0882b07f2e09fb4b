"""The files the tab tools share: where the kit and the stroke limits are, reading them, writing a tab whole."""

from __future__ import annotations

import functools
import os
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[2]  # drum_motion's folder (this module is src/drum_motion/ in it)


def _package_path(name: str) -> Path:
    """A package of the workspace by name: beside this one (the source tree's layout), else from the sourced
    workspace (rospkg, whose crawl of the package path cost each process that imports this 16 ms)."""
    beside = PACKAGE.parent / name
    if (beside / "package.xml").is_file():
        return beside
    try:
        import rospkg

        return Path(rospkg.RosPack().get_path(name))
    except Exception:  # not sourced (rospkg.ResourceNotFound), or no rospkg
        return beside


DEFAULT_KIT = _package_path("drum_description") / "config" / "kit.yaml"
DEFAULT_LIMITS = PACKAGE / "config" / "stroke_limits.yaml"


class TabFileError(Exception):
    """A file that cannot be read or written, or is not what it should be; the message names it."""


def read_yaml(path: Path, what: str):
    import yaml

    try:  # libyaml's parser where PyYAML has it: the same values, 8 times faster than PyYAML's own
        return yaml.load(path.read_text(), Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))
    except (OSError, yaml.YAMLError) as e:
        raise TabFileError(f"{path}: cannot read the {what} ({e})") from e


@functools.lru_cache(maxsize=8)  # a dataset draws hundreds of tabs in one process, from the same files
def read_kit(path: Path) -> list[tuple[str, str]]:
    """(code, stick) of every drum of a kit.yaml, in its order."""
    data = read_yaml(path, "kit")
    try:
        return [(str(d["code"]), str(d["stick"])) for d in data["drums"]]
    except (KeyError, TypeError) as e:
        raise TabFileError(f"{path}: not a kit file ({e})") from e


def write_atomically(path: Path, text: str) -> None:
    """The text to path.partial, then renamed to path: a reader never sees half a tab."""
    partial = path.with_name(path.name + ".partial")
    try:
        partial.write_text(text)
        os.replace(partial, path)
    except OSError as e:
        partial.unlink(missing_ok=True)
        raise TabFileError(f"{path}: cannot write ({e})") from e
