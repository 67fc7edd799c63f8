"""``python -m harness`` is the ``crosscheck`` command."""

import sys

from harness.cli import main

sys.exit(main())
