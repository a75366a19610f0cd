"""Repository-wide pytest set-up.

* Figures are drawn off-screen in every test, doctest and notebook run.
* In-process tests and the doctests use the source tree: ``src`` goes first on ``sys.path``, so that the
  doctests collected from ``src/flexlv`` and the modules the tests import are the same files (with a
  non-editable install pytest would otherwise find two copies).  The installed package is what the
  command-line subprocess tests and the notebooks run.
* The suite runs one worker process per core (pytest-xdist, ``-n auto`` in pyproject.toml), each with one
  BLAS thread: process parallelism over independent tests instead of BLAS threads oversubscribing the
  cores.  numpy and scipy ship separate OpenBLAS copies, so both are loaded before the limit is set.
"""

import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent / "src"))
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # for the BLAS copies loaded from here on
import matplotlib  # noqa: E402
import scipy.linalg  # noqa: E402,F401  (loads scipy's own OpenBLAS, so that the limit below reaches it)
from threadpoolctl import threadpool_info, threadpool_limits  # noqa: E402

matplotlib.use("Agg")
_ONE_BLAS_THREAD = threadpool_limits(limits=1)
assert all(lib["num_threads"] == 1 for lib in threadpool_info() if lib["user_api"] == "blas"), threadpool_info()
