"""BLAS thread policy of flexlv's hot paths (threadpoolctl).

flexlv's numerical work is many small dense factorisations and products
(matrices of a few tens to a thousand rows).  OpenBLAS's default of one thread
per core costs more in thread start-up and synchronisation than it gains on
such sizes, and on a shared 2-core machine oversubscription makes it far worse
(issue 11: the test suite 199-455 s by default against 64 s with
``OPENBLAS_NUM_THREADS=1``).  So the hot paths -- modal analysis, the
reductions, the largest-admissible search -- run inside :func:`blas_threads`,
which limits the BLAS pools to :func:`blas_thread_limit` threads for their
duration only and restores them after: nothing is changed at import time, and
the user's own numpy work outside flexlv keeps its threads.

The limit is, in order of precedence:

1. the value given to :func:`set_blas_threads` (``None`` clears it);
2. the environment variable ``FLEXLV_THREADS`` (a positive integer, or
   ``0`` / ``none`` for "do not limit");
3. :data:`DEFAULT_THREADS` (1).
"""

from __future__ import annotations

import functools
import os
from contextlib import contextmanager

from .errors import FlexlvError

__all__ = ["DEFAULT_THREADS", "ENV_VAR", "set_blas_threads", "blas_thread_limit", "blas_threads",
           "limit_blas_threads"]

#: BLAS threads inside flexlv's hot paths unless the user says otherwise
#: (one: the hot paths' matrices are too small to gain from more, see the
#: module docstring and benchmarks/threads.py).
DEFAULT_THREADS = 1
#: Environment variable overriding :data:`DEFAULT_THREADS`.
ENV_VAR = "FLEXLV_THREADS"

_unset = object()
_user_limit = _unset
_depth = 0
_controller = None


def _parse(value, where: str) -> int | None:
    if isinstance(value, str):
        v = value.strip().lower()
        if v in ("0", "none"):
            return None
        try:
            value = int(v)
        except ValueError:
            raise FlexlvError(f"{where} must be a positive number of BLAS threads, or 0/none for no limit; "
                              f"got {value!r}") from None
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise FlexlvError(f"{where} must be a positive number of BLAS threads, or 0/None for no limit; "
                          f"got {value!r}")
    return value or None


def set_blas_threads(n: int | None) -> None:
    """Set the process-wide BLAS thread limit of flexlv's hot paths.

    Parameters
    ----------
    n : int or None
        Threads (a positive integer), ``0`` for no limit (the BLAS default),
        or ``None`` to return to ``FLEXLV_THREADS`` / :data:`DEFAULT_THREADS`.
    """
    global _user_limit
    _user_limit = _unset if n is None else _parse(n, "set_blas_threads(n)")


def blas_thread_limit() -> int | None:
    """The BLAS thread limit that :func:`blas_threads` applies (None: no limit)."""
    if _user_limit is not _unset:
        return _user_limit
    env = os.environ.get(ENV_VAR)
    if env is not None and env.strip():
        return _parse(env, f"the environment variable {ENV_VAR}")
    return DEFAULT_THREADS


def _get_controller():
    global _controller
    if _controller is None:
        from threadpoolctl import ThreadpoolController
        _controller = ThreadpoolController()  # scans the loaded BLAS libraries once
    return _controller


@contextmanager
def blas_threads():
    """Limit the BLAS thread pools to :func:`blas_thread_limit` inside the block.

    Cheap when nested (the outermost block sets the limit) and when every
    BLAS pool already has at most that many threads (e.g.
    ``OPENBLAS_NUM_THREADS=1``): then nothing is changed.
    """
    global _depth
    limit = blas_thread_limit()
    if _depth or limit is None:
        _depth += 1
        try:
            yield
        finally:
            _depth -= 1
        return
    ctl = _get_controller().select(user_api="blas")
    if all(lib.num_threads <= limit for lib in ctl.lib_controllers):
        limiter = None
    else:
        limiter = ctl.limit(limits=limit)
    _depth += 1
    try:
        yield
    finally:
        _depth -= 1
        if limiter is not None:
            limiter.restore_original_limits()


def limit_blas_threads(fn):
    """Decorator form of :func:`blas_threads`: run ``fn`` with the BLAS pools limited.

    Parameters
    ----------
    fn : callable
        Function to wrap.

    Returns
    -------
    callable
        A wrapper (with ``fn``'s name and docstring) that calls ``fn`` inside
        a :func:`blas_threads` block and returns its result.

    Examples
    --------
    >>> @limit_blas_threads
    ... def double(x):
    ...     return 2 * x
    >>> double(21)
    42
    """
    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        with blas_threads():
            return fn(*args, **kwargs)
    return wrapper
