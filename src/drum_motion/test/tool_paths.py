"""Where the drum_motion tools are, for the pytest files (not a test file itself)."""

from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1]
WORKSPACE = PACKAGE.parents[1]
TABS = WORKSPACE / "src" / "drum_tabs" / "tabs"  # drum_tabs holds the tabs (the top-level tabs/ links to them)
DRUM_TAB = WORKSPACE / "devel" / "lib" / "drum_motion" / "drum_tab"
KIT = WORKSPACE / "src" / "drum_description" / "config" / "kit.yaml"
