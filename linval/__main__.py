"""``python -m linval``: the same command line as ``linval``."""

import sys

from linval.cli import main

sys.exit(main())
