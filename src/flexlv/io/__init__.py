"""Safe file output and interrupt handling of the command line and the report.

* :mod:`flexlv.io.output`: output folders built beside the target and swapped
  in atomically, a manifest that proves a folder is flexlv's own, refusal of
  anything else, and single-file outputs that are never overwritten silently.
* :mod:`flexlv.io.interrupt`: SIGINT/SIGTERM turned into an exception that
  unwinds (and so cleans up), and a section where signals wait.
"""

from .interrupt import Interrupted, deferred_signals, handle_signals
from .output import MANIFEST, check_out_dir, check_out_file, output_folder, write_figure, write_text_file

__all__ = ["Interrupted", "deferred_signals", "handle_signals", "MANIFEST", "check_out_dir", "check_out_file",
           "output_folder", "write_figure", "write_text_file"]
