"""Where the drum_motion tools and the packages' files are, for the pytest files (not a test file itself). The
other packages are found by name (rospkg, from the sourced workspace), not by their place beside this one."""

from pathlib import Path

import rospkg

PACKAGE = Path(__file__).resolve().parents[1]
WORKSPACE = PACKAGE.parents[1]
DRUM_TAB = WORKSPACE / "devel" / "lib" / "drum_motion" / "drum_tab"
_ROSPACK = rospkg.RosPack()
DESCRIPTION = Path(_ROSPACK.get_path("drum_description"))
TABS = Path(_ROSPACK.get_path("drum_tabs")) / "tabs"
KIT = DESCRIPTION / "config" / "kit.yaml"
