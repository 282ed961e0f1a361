"""Stop a long-running command cleanly on SIGTERM or SIGINT (Ctrl-C).

A process manager (``auranav launch``, systemd, a test harness) stops a command with SIGTERM; a
user with Ctrl-C. Either should end the command's loop the way its own end does (files written,
the transport closed), never with a ``KeyboardInterrupt`` raised at a random line.
"""

from __future__ import annotations

import signal
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from types import FrameType

STOP_SIGNALS = (signal.SIGTERM, signal.SIGINT)
"""The signals that ask a command to stop."""


@contextmanager
def stopped_by_signals(stop: Callable[[], None]) -> Iterator[None]:
    """Call ``stop()`` on SIGTERM or SIGINT while the block runs; restore the handlers after.

    Parameters
    ----------
    stop : callable
        Asks the command's loop to end (it must be safe from a signal handler, e.g.
        :meth:`~auranav.bus.executor.Executor.stop` or ``threading.Event.set``).

    Yields
    ------
    None
        In the main thread only (Python's rule for signal handlers).
    """

    def on_signal(signum: int, frame: FrameType | None) -> None:
        stop()

    previous = {signum: signal.signal(signum, on_signal) for signum in STOP_SIGNALS}
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
