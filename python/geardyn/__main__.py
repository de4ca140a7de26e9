"""`python -m geardyn`: the `geardyn` command (the same as `python -m geardyn.cli`)."""

import sys

from .cli import main

sys.exit(main())
