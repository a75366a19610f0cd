"""``python -m flexlv``: the command line (see :mod:`flexlv.cli`)."""

import signal
import sys

if __name__ == "__main__":
    # a Ctrl-C or SIGTERM during the second of imports also ends with one line, not a traceback
    def _early(signum, frame):
        print("flexlv: interrupted", file=sys.stderr)
        sys.exit(128 + signum)

    signal.signal(signal.SIGINT, _early)
    signal.signal(signal.SIGTERM, _early)
    from flexlv.cli import main

    sys.exit(main())
