"""Follow every order of a running fleet without blocking: the mission planner's status, polled.

The mission planner answers ``/mission/status`` for one order id at a time (ids count from 1,
never reused). An :class:`OrderPoller` on a client's executor asks, every ``period_s``, for each
order not yet ended and for the next id after the highest known (a new order), each call a
non-blocking service call whose reply is stored when it arrives. A known order whose status
query fails keeps its last report. Used by ``auranav record`` and ``auranav view`` on a
distributed fleet.
"""

from __future__ import annotations

import math

from auranav.bus.bus import Bus
from auranav.bus.executor import Executor, Job
from auranav.bus.future import Future
from auranav.planning.messages import MISSION_STATUS, OrderQuery, OrderReport

POLL_PERIOD_S = 1.0
"""Default seconds between two polls."""
CALL_TIMEOUT_S = 2.0
"""Timeout of one status call, seconds."""


class OrderPoller:
    """Keep the latest report of every order of a running mission planner.

    Parameters
    ----------
    bus : Bus
        A client's bus on the fleet.
    period_s : float
        Seconds between two polls.
    """

    def __init__(self, bus: Bus, *, period_s: float = POLL_PERIOD_S) -> None:
        if not (math.isfinite(period_s) and period_s > 0):
            raise ValueError(f"period_s must be finite and > 0, got {period_s!r}")
        self.period_s = period_s
        self._status = bus.service_client(MISSION_STATUS, OrderQuery, OrderReport)
        self._reports: dict[int, OrderReport] = {}
        self._in_flight: set[int] = set()

    def add_to(self, executor: Executor) -> Job:
        """Schedule :meth:`poll` every ``period_s`` on ``executor``.

        Parameters
        ----------
        executor : Executor
            The client's executor.

        Returns
        -------
        Job
        """
        return executor.add(self.poll, rate_hz=1.0 / self.period_s, name="order-poller")

    def poll(self) -> None:
        """Ask for every open order and for the next new id (calls still out are not repeated)."""
        wanted = [i for i, r in self._reports.items() if not r.status.terminal]
        wanted.append(max(self._reports, default=0) + 1)
        for order_id in wanted:
            self._ask(order_id)

    def _ask(self, order_id: int) -> None:
        if order_id in self._in_flight:
            return
        self._in_flight.add(order_id)
        future = self._status.call(OrderQuery(order_id), CALL_TIMEOUT_S)
        future.add_done_callback(lambda f: self._on_reply(order_id, f))

    def _on_reply(self, order_id: int, future: Future[OrderReport]) -> None:
        self._in_flight.discard(order_id)
        if future.exception() is not None:
            return  # unknown id (no such order yet) or no answer: asked again at the next poll
        new = order_id not in self._reports
        self._reports[order_id] = future.result()
        if new:
            self._ask(order_id + 1)  # orders come in bursts: find the rest now

    def note(self, report: OrderReport) -> None:
        """Store a report heard elsewhere (the reply of a submit or cancel).

        Parameters
        ----------
        report : OrderReport
            The report.
        """
        self._reports[report.order_id] = report

    def orders(self) -> tuple[OrderReport, ...]:
        """Return every order known, oldest first.

        Returns
        -------
        tuple of OrderReport
        """
        return tuple(self._reports[i] for i in sorted(self._reports))
