"""SIGINT and SIGTERM as an exception, so that ``finally`` blocks clean up."""

from __future__ import annotations

import contextlib
import signal
import sys
import threading

__all__ = ["Interrupted", "handle_signals", "deferred_signals", "SIGNALS", "raise_if_interrupted"]

SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Interrupted(KeyboardInterrupt):
    """Raised by the signal handler; ``exit_status`` is 128 + the signal number (130 SIGINT, 143 SIGTERM)."""

    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum
        self.exit_status = 128 + signum


#: A signal whose Interrupted was raised where Python swallows exceptions (a weakref callback or __del__
#: during garbage collection): remembered here, raised again at the next checkpoint.
_swallowed: list[int] = []


def _raise(signum, frame):
    raise Interrupted(signum)


def _unraisable(hook):
    def swallow(info):
        if isinstance(info.exc_value, Interrupted):
            _swallowed.append(info.exc_value.signum)  # no traceback: the checkpoint raises it again
        else:
            hook(info)
    return swallow


def raise_if_interrupted() -> None:
    """Raise the Interrupted that a signal handler could not deliver (it fell into a swallowed context).

    Called at the checkpoints that must not be passed after an interrupt (before a folder swap, at the
    end of a command).
    """
    if _swallowed:
        raise Interrupted(_swallowed.pop(0))


def _main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()


@contextlib.contextmanager
def handle_signals():
    """While active, SIGINT and SIGTERM raise :class:`Interrupted` (main thread only; elsewhere a no-op)."""
    if not _main_thread():
        yield
        return
    old = {s: signal.signal(s, _raise) for s in SIGNALS}
    old_hook = sys.unraisablehook
    sys.unraisablehook = _unraisable(old_hook)
    _swallowed.clear()
    try:
        yield
        raise_if_interrupted()
    finally:
        sys.unraisablehook = old_hook
        for s, h in old.items():
            signal.signal(s, h)


@contextlib.contextmanager
def deferred_signals():
    """Hold SIGINT/SIGTERM until the block ends (renames and cleanup must not be cut in half).

    Yields a function ``pending()`` that says whether a held signal is waiting.

    The signals are held by a recording handler, not by ``pthread_sigmask``: a
    signal sent to the process may be delivered to any thread that does not
    block it (BLAS worker threads among them), while Python always runs its
    handlers in the main thread, so only a handler swap holds them for sure.
    A held signal is handed to the handler that was in place, once the block ends.
    """
    if not _main_thread():
        yield lambda: False
        return
    held: list[int] = []
    old = {s: signal.signal(s, lambda signum, frame: held.append(signum)) for s in SIGNALS}
    try:
        yield lambda: bool(held or _swallowed)
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        if held:
            first = held[0]
            handler = old[first]
            if callable(handler):
                handler(first, None)
            elif handler == signal.SIG_DFL:
                signal.raise_signal(first)
