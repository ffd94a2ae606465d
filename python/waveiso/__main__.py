"""``python -m waveiso``: the command line of waveiso.cli."""

import sys

from waveiso.cli import main

sys.exit(main())
