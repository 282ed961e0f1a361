"""The mission planner with its orders in an :class:`~auranav.runtime.order_store.OrderStore`.

:class:`PersistentMissionPlanner` wraps a :class:`~auranav.planning.mission_planner.MissionPlanner`
without changing it: every order is written to the store before the client hears of it and
carries the store's id on the bus; the planner's reports update the store (RUNNING once, then
the end). After a restart :meth:`PersistentMissionPlanner.restore` fails what was running (at
most once, see :mod:`auranav.runtime.order_store`), forgets where those robots stand (their plan
died mid-way, so their next orders fail honestly with "position unknown" rather than drive from
a wrong place) and queues the stored QUEUED orders again. It serves ``/mission/submit`` and
``/mission/status`` with store ids, like ``serve_mission_planner`` does with the planner's own.

A client that disconnects mid-order changes nothing: the order lives in the store and the
planner, not in the client (``auranav order`` only polls ``/mission/status``).
"""

from __future__ import annotations

import logging
from typing import Any

from auranav.bus.bus import Bus
from auranav.bus.services import ServiceServer
from auranav.errors import AuranavError, InputError
from auranav.planning.messages import (
    MISSION_STATUS,
    MISSION_SUBMIT,
    OrderQuery,
    OrderReport,
    OrderStatus,
    SubmitOrder,
)
from auranav.planning.mission_planner import MissionPlanner
from auranav.runtime.order_store import OrderStore, StoredOrder

_log = logging.getLogger(__name__)


class PersistentMissionPlanner:
    """Keep a mission planner's orders in a store (see the module docstring).

    Parameters
    ----------
    planner : MissionPlanner
        The planner, with its robots added.
    store : OrderStore
        The store.
    """

    def __init__(self, planner: MissionPlanner, store: OrderStore) -> None:
        self.planner = planner
        self.store = store
        self._store_id: dict[int, int] = {}  # planner's order id -> store id
        self._targets: dict[int, int] = {}  # store id -> target tag
        planner.on_report.append(self._on_report)

    @staticmethod
    def start_locations(store: OrderStore, now_s: float) -> tuple[dict[str, int], set[str]]:
        """Recover the store before the robots are added: known locations, robots lost.

        Parameters
        ----------
        store : OrderStore
            The store.
        now_s : float
            Clock time, seconds.

        Returns
        -------
        locations : dict
            Robot -> last known tag, for robots whose position is known.
        lost : set of str
            Robots whose order was interrupted by the restart (position unknown).
        """
        running = store.orders(statuses=("running",))
        store.recover(now_s=now_s)
        lost = {order.robot for order in running}
        locations = {r: t for r, t in store.locations().items() if r not in lost}
        return locations, lost

    def restore(self) -> list[StoredOrder]:
        """Queue the stored QUEUED orders on the planner again, oldest first.

        Returns
        -------
        list of StoredOrder
            The orders handed over.
        """
        queued = self.store.orders(statuses=("queued",))
        for order in queued:
            self._hand_over(order)
        if queued:
            _log.info("restored %d queued order(s) from %s", len(queued), self.store.path)
        return queued

    def submit(self, robot: str, station: str, time_limit_s: float = 0.0) -> OrderReport:
        """Store a new order and queue it on the planner.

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
            With the store id (QUEUED, or FAILED at once with the reason).
        """
        order = self.store.add(
            robot, station, submitted_s=self.planner.clock.now_s(), time_limit_s=time_limit_s
        )
        self._hand_over(order)
        return self.status(order.order_id)

    def status(self, order_id: int) -> OrderReport:
        """Return the report of stored order ``order_id``.

        Parameters
        ----------
        order_id : int
            A store id.

        Returns
        -------
        OrderReport
            From the store.
        """
        order = self.store.get(order_id)
        return OrderReport(
            order.order_id,
            order.robot,
            order.station,
            self._target(order),
            OrderStatus(order.status),
            order.reason,
            order.submitted_s,
            order.started_s,
            order.ended_s,
        )

    def _target(self, order: StoredOrder) -> int:
        """Return the order's target tag (resolved again after a restart; -1 if unknown)."""
        found = self._targets.get(order.order_id)
        if found is None:
            try:
                found = self.planner.path_sequencer.resolve(order.station)
            except AuranavError:
                found = -1
            self._targets[order.order_id] = found
        return found

    def serve(self, bus: Bus) -> list[ServiceServer[Any, Any]]:
        """Serve ``/mission/submit`` and ``/mission/status`` (store ids) on ``bus``.

        Parameters
        ----------
        bus : Bus
            The planner's bus.

        Returns
        -------
        list of ServiceServer
            The two servers.
        """
        return [
            bus.serve(
                MISSION_SUBMIT,
                SubmitOrder,
                OrderReport,
                lambda q: self.submit(q.robot, q.station, q.time_limit_s),
            ),
            bus.serve(MISSION_STATUS, OrderQuery, OrderReport, lambda q: self.status(q.order_id)),
        ]

    def _hand_over(self, order: StoredOrder) -> None:
        next_id = len(self.planner.orders) + 1
        self._store_id[next_id] = order.order_id
        report = self.planner.submit(order.robot, order.station, order.time_limit_s or None)
        if report.order_id != next_id:  # pragma: no cover - the planner numbers 1, 2, ...
            raise InputError(f"mission planner numbered an order {report.order_id}, not {next_id}")

    def _on_report(self, report: OrderReport) -> None:
        order_id = self._store_id.get(report.order_id)
        if order_id is None:
            return  # an order submitted to the planner directly (not persisted)
        if report.target_tag >= 0:
            self._targets[order_id] = report.target_tag
        if report.status is OrderStatus.RUNNING:
            self.store.mark_running(order_id, started_s=report.started_s)
        elif report.status.terminal:
            self.store.finish(order_id, report.status.value, report.reason, ended_s=report.ended_s)
            location = (
                self.planner.location(report.robot) if report.robot in self._robots() else None
            )
            if location is not None:
                self.store.set_location(report.robot, location)

    def _robots(self) -> tuple[str, ...]:
        return self.planner.robots
