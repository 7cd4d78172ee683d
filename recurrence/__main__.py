"""``python -m recurrence``: the command-line interface."""

import sys

from recurrence.cli import main

sys.exit(main())
