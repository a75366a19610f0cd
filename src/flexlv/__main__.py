"""``python -m flexlv``: the command line (see :mod:`flexlv.cli`)."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
