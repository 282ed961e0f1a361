"""Hand work from rospy's threads to the thread that owns the bus (the executor's)."""

from __future__ import annotations

import logging
import queue
from collections.abc import Callable

_log = logging.getLogger(__name__)


class Inbox:
    """A thread-safe queue of calls, run by :meth:`drain` in the bus's thread.

    rospy calls subscribers, action and service handlers in threads of its own; the bus is
    not thread-safe, so those handlers only :meth:`put` a call here and an executor job
    drains the inbox.
    """

    def __init__(self) -> None:
        self._calls: queue.SimpleQueue[Callable[[], None]] = queue.SimpleQueue()

    def put(self, call: Callable[[], None]) -> None:
        """Queue ``call`` (safe from any thread).

        Parameters
        ----------
        call : callable
            Run later, without arguments, in the bus's thread.
        """
        self._calls.put(call)

    def drain(self) -> int:
        """Run every queued call (in the bus's thread); a failing call is logged, not raised.

        Returns
        -------
        int
            Calls run.
        """
        count = 0
        while True:
            try:
                call = self._calls.get_nowait()
            except queue.Empty:
                return count
            count += 1
            try:
                call()
            except Exception:  # one bad message must not stop the bridge
                _log.exception("ROS input failed")
