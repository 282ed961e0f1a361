"""A short-lived client of a running fleet (``auranav order``, ``auranav status``).

It joins the hub as a member, calls the mission planner's services and reads liveliness and
plan states; it holds no state the fleet depends on, so it may disconnect at any time.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import TypeVar

from auranav.bus.bus import Bus
from auranav.bus.clock import WallClock
from auranav.bus.codec import Codec
from auranav.bus.errors import ServiceError
from auranav.bus.executor import Executor
from auranav.bus.future import Future
from auranav.bus.messages import Message
from auranav.bus.zenoh_config import ZenohSettings
from auranav.bus.zenoh_liveliness import FLEET, ComponentId
from auranav.bus.zenoh_transport import ZenohTransport
from auranav.errors import AuranavError
from auranav.planning.messages import (
    MISSION_CANCEL,
    MISSION_STATUS,
    MISSION_SUBMIT,
    CancelOrder,
    OrderQuery,
    OrderReport,
    PlanState,
    SubmitOrder,
    plan_state_topic,
)
from auranav.runtime.registry import runtime_registry

T = TypeVar("T", bound=Message)

PLANNER = ComponentId(FLEET, "mission_planner")
"""The liveliness id of the mission planner."""
CALL_TIMEOUT_S = 2.0
"""Timeout of one service call, seconds."""
ALIVE_QUERY_TIMEOUT_S = 2.0
"""Longest wait for the answers of a liveliness query (it ends as soon as the hub has answered;
a short limit made a client starved on a loaded machine report a running planner missing)."""


class FleetClientError(AuranavError):
    """The fleet cannot be reached or answered with an error."""


class FleetClient:
    """Talk to a running fleet through its hub.

    Parameters
    ----------
    settings : ZenohSettings
        How to reach the hub.
    name : str
        Node name of this client.
    speed : float
        The fleet's wall-clock speed factor (its launch file's ``speed``), so that this
        client's bus time agrees with the fleet's message stamps.
    """

    def __init__(self, settings: ZenohSettings, name: str = "client", speed: float = 1.0) -> None:
        self.transport = ZenohTransport.open(settings, Codec(runtime_registry()), sender=name)
        self.bus = Bus(self.transport, WallClock(speed, start_ns=0), node=name)
        self.transport.add_type_source(self.bus.topic_type)
        self.executor = Executor(self.bus)
        self._submit = self.bus.service_client(MISSION_SUBMIT, SubmitOrder, OrderReport)
        self._status = self.bus.service_client(MISSION_STATUS, OrderQuery, OrderReport)
        self._cancel = self.bus.service_client(MISSION_CANCEL, CancelOrder, OrderReport)

    def components(self) -> set[ComponentId]:
        """Return the components alive now.

        Returns
        -------
        set of ComponentId
            From their liveliness tokens.
        """
        return self.transport.alive_now(timeout_s=ALIVE_QUERY_TIMEOUT_S)

    def _require_planner(self) -> None:
        if PLANNER not in self.components():
            raise FleetClientError("no mission planner is running (see 'auranav status')")
        self.transport.wait_for_subscribers(MISSION_SUBMIT + "/request", timeout_s=2.0)

    def _call(self, future: Future[T], what: str) -> T:
        if not self.executor.run_until_done(future.done, timeout_s=CALL_TIMEOUT_S + 1):
            raise FleetClientError(f"{what}: no answer")
        try:
            return future.result()
        except ServiceError as exc:
            raise FleetClientError(f"{what}: {exc.reason}") from None

    def submit(self, robot: str, station: str, time_limit_s: float = 0.0) -> OrderReport:
        """Submit an order to the mission planner.

        Parameters
        ----------
        robot : str
            Robot name.
        station : str
            Station name or tag id.
        time_limit_s : float
            Longest run once started (0: the planner's default).

        Returns
        -------
        OrderReport
            QUEUED, or FAILED with the reason.
        """
        self._require_planner()
        future = self._submit.call(SubmitOrder(robot, station, time_limit_s), CALL_TIMEOUT_S)
        return self._call(future, "submit")

    def status(self, order_id: int) -> OrderReport:
        """Return the report of order ``order_id``.

        Parameters
        ----------
        order_id : int
            The id from :meth:`submit`.

        Returns
        -------
        OrderReport
            The current report.
        """
        future = self._status.call(OrderQuery(order_id), CALL_TIMEOUT_S)
        return self._call(future, f"status of order {order_id}")

    def cancel(self, order_id: int, reason: str = "") -> OrderReport:
        """Cancel order ``order_id`` (the robot stops where it stands).

        Parameters
        ----------
        order_id : int
            The id from :meth:`submit`.
        reason : str
            Why, for the report.

        Returns
        -------
        OrderReport
            CANCELLED, or the unchanged report of an order that had already ended.
        """
        self._require_planner()
        future = self._cancel.call(CancelOrder(order_id, reason), CALL_TIMEOUT_S)
        return self._call(future, f"cancel of order {order_id}")

    def orders(self) -> list[OrderReport]:
        """Return every order the planner's store holds, oldest first.

        Returns
        -------
        list of OrderReport
            Asked one id after the other until the planner knows no more.
        """
        self._require_planner()
        found: list[OrderReport] = []
        while True:
            future = self._status.call(OrderQuery(len(found) + 1), CALL_TIMEOUT_S)
            if not self.executor.run_until_done(future.done, timeout_s=CALL_TIMEOUT_S + 1):
                raise FleetClientError("status: no answer")
            if future.exception() is not None:
                return found
            found.append(future.result())

    def plan_states(self, robots: list[str], wait_s: float = 0.8) -> dict[str, PlanState]:
        """Return the latest plan state of each robot heard within ``wait_s``.

        Parameters
        ----------
        robots : list of str
            Robot names.
        wait_s : float
            Listening time, seconds (the planner repeats the states at 2 Hz).

        Returns
        -------
        dict
            Robot -> PlanState (robots not heard are missing).
        """
        latest = {r: self.bus.latest(plan_state_topic(r), PlanState) for r in robots}
        self.executor.run_until_done(
            lambda: all(x.value is not None for x in latest.values()), timeout_s=wait_s
        )
        return {r: x.value for r, x in latest.items() if x.value is not None}

    def follow(
        self,
        order_id: int,
        on_change: Callable[[OrderReport], None],
        *,
        poll_s: float = 0.5,
        timeout_s: float | None = None,
    ) -> OrderReport:
        """Poll an order until it ends, calling ``on_change`` at every status change.

        Parameters
        ----------
        order_id : int
            The order.
        on_change : callable
            Called with each new report.
        poll_s : float
            Real seconds between polls.
        timeout_s : float or None
            Give up after this long (None: never).

        Returns
        -------
        OrderReport
            The last report.
        """
        deadline = None if timeout_s is None else time.monotonic() + timeout_s
        last: OrderReport | None = None
        while True:
            report = self.status(order_id)
            if last is None or (report.status, report.reason) != (last.status, last.reason):
                on_change(report)
            last = report
            if report.status.terminal or (deadline is not None and time.monotonic() > deadline):
                return report
            self.executor.run_for(poll_s)

    def close(self) -> None:
        """Leave the fleet."""
        self.transport.close()
