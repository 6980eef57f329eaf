"""SIGTERM ends a command the way Ctrl-C does: cleanup runs, child processes end, exit 143.

The command line owns its process, so it (and only it) sets the handler: while a command
runs, SIGTERM raises :class:`Terminated` in the main thread, so every ``finally`` and ``with``
on the way out runs (temporary files and staging folders are removed, see
:mod:`gncbench._io`), and the handler first ends the local worker processes (a process pool's
workers get no signal of their own from a ``kill PID`` and would compute on for minutes,
holding the caller's pipes). The multiprocessing resource tracker exits by itself once this
process and its workers are gone.
"""

from __future__ import annotations

import contextlib
import signal
import sys
from collections.abc import Iterator
from types import FrameType

__all__ = ["EXIT_TERMINATED", "Terminated", "end_children", "sigterm_raises"]

EXIT_TERMINATED: int = 128 + signal.SIGTERM
"""Exit status after SIGTERM (143), the shell's convention for a process ended by it."""


class Terminated(BaseException):
    """SIGTERM was received (raised by the handler in the main thread)."""


def end_children(timeout_s: float = 5.0) -> None:
    """Terminate the live child processes of this process started by :mod:`multiprocessing`
    (the sweep's worker processes) and wait for them, killing those that do not stop.

    Parameters
    ----------
    timeout_s : float
        Time given to each child to stop after SIGTERM before SIGKILL [s].
    """
    mp = sys.modules.get("multiprocessing")  # none started if it was never imported
    if mp is None:
        return
    children = mp.active_children()
    for p in children:
        with contextlib.suppress(OSError, AttributeError):
            p.terminate()
    for p in children:
        with contextlib.suppress(OSError, AttributeError, AssertionError):
            p.join(timeout_s)
            if p.is_alive():
                p.kill()
                p.join(1.0)


def _handler(signum: int, _frame: FrameType | None) -> None:
    for p in getattr(sys.modules.get("multiprocessing"), "active_children", list)():
        with contextlib.suppress(OSError, AttributeError):
            p.terminate()  # now: the workers would otherwise finish their chunks first
    raise Terminated(signum)


@contextlib.contextmanager
def sigterm_raises() -> Iterator[None]:
    """While the body runs, SIGTERM raises :class:`Terminated` (the previous handler is
    restored afterwards; outside the main thread signals are left alone)."""
    try:
        old = signal.signal(signal.SIGTERM, _handler)
    except ValueError:  # not the main thread
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)
