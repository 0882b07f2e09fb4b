"""`python -m drum_learning.data BAG ... --cache-dir DIR`: the trial cache's command line (data.trials.main)."""

import sys

from .trials import main

if __name__ == "__main__":
    sys.exit(main())
