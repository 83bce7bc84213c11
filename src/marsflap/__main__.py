"""``python -m marsflap ...``: the ``marsflap`` command line."""

import sys

from marsflap.cli import main

sys.exit(main())
