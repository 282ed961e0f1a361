"""A child process that ends when the process that started it is gone.

:class:`~auranav.runtime.processes.ManagedProcess` puts its own pid into the child's
environment as :data:`PARENT_PID_ENV`. :func:`watch_parent`, called once at the child's start
(the command line does it), takes that variable out of the environment (so the child's own
children do not inherit it) and, if the child's parent really is that pid, starts a daemon
thread that polls the parent pid. When the parent is gone (a launcher killed with SIGKILL, a
test runner stopped by a timeout), the child sends itself SIGTERM, so it shuts down the way
it does when its launcher stops it; if it still runs after ``grace_s`` it exits at once.

Linux's ``PR_SET_PDEATHSIG`` is not used: it fires when the *thread* that forked the child
ends, and the launcher starts children from worker threads when it restarts them.
"""

from __future__ import annotations

import os
import signal
import threading
import time
from collections.abc import Callable

PARENT_PID_ENV = "AURANAV_PARENT_PID"
"""Environment variable naming the pid whose end should end this process."""
POLL_S = 0.5
"""Seconds between two looks at the parent pid."""
EXIT_GRACE_S = 10.0
"""Seconds between the SIGTERM a child sends itself and its hard exit."""
ORPHAN_EXIT_CODE = 128 + signal.SIGTERM
"""Exit code of a child that had to exit hard after its parent went."""


def terminate_self(grace_s: float = EXIT_GRACE_S) -> None:
    """Send SIGTERM to this process; exit hard if it still runs ``grace_s`` later.

    Parameters
    ----------
    grace_s : float
        Seconds the normal SIGTERM shutdown gets.
    """
    os.kill(os.getpid(), signal.SIGTERM)
    time.sleep(grace_s)
    os._exit(ORPHAN_EXIT_CODE)


def watch_parent(
    poll_s: float = POLL_S,
    on_orphaned: Callable[[], None] = terminate_self,
) -> threading.Thread | None:
    """Start a daemon thread that calls ``on_orphaned`` once this process's parent is gone.

    Parameters
    ----------
    poll_s : float
        Seconds between two looks at the parent pid.
    on_orphaned : callable
        Called (in the watch thread) when the parent has gone; the default sends SIGTERM to
        this process and exits hard after :data:`EXIT_GRACE_S`.

    Returns
    -------
    threading.Thread or None
        The watch thread; ``None`` if :data:`PARENT_PID_ENV` is not set, not a pid, or not
        this process's parent (a process started by someone else than a ManagedProcess).
    """
    value = os.environ.pop(PARENT_PID_ENV, None)
    if value is None or not value.isdigit():
        return None
    parent = int(value)
    if os.getppid() != parent:
        return None

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(poll_s)
        on_orphaned()

    thread = threading.Thread(target=watch, name="parent-watch", daemon=True)
    thread.start()
    return thread
