"""Where the drum_motion tools are, for the pytest files (not a test file itself)."""

import importlib.machinery
import importlib.util
import sys
from pathlib import Path
from types import ModuleType

PACKAGE = Path(__file__).resolve().parents[1]
WORKSPACE = PACKAGE.parents[1]
TABS = WORKSPACE / "tabs"
DRUM_TAB = WORKSPACE / "devel" / "lib" / "drum_motion" / "drum_tab"
KIT = WORKSPACE / "src" / "drum_description" / "config" / "kit.yaml"


def load_script(name: str) -> ModuleType:
    """A script of scripts/ (no .py suffix) as a module."""
    path = PACKAGE / "scripts" / name
    loader = importlib.machinery.SourceFileLoader(name.replace("-", "_"), str(path))
    spec = importlib.util.spec_from_loader(loader.name, loader)
    module = importlib.util.module_from_spec(spec)
    sys.modules[loader.name] = module  # dataclasses look their module up there
    loader.exec_module(module)
    return module
