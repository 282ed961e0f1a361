"""The mission planner with its orders in an :class:`~auranav.runtime.order_store.OrderStore`.

:class:`PersistentMissionPlanner` wraps a :class:`~auranav.planning.mission_planner.MissionPlanner`
without changing it: every order is written to the store before the client hears of it and
carries the store's id on the bus; the planner's reports update the store (RUNNING once, then
the end), and :meth:`PersistentMissionPlanner.record_steps` keeps each running order's step
(plan state, leg, last waypoint). After a restart the caller re-localises every robot from its
live pose (a station it stands on, or a start mark on the line) and adds it to the planner;
:meth:`PersistentMissionPlanner.restore` then resumes each order that was running from where
its robot stands (an order whose robot stands on its target station has arrived: it succeeds,
it is not driven again) and queues the stored QUEUED orders again, all in submission order:
nothing lost, nothing run twice. It serves ``/mission/submit``,
``/mission/status`` and ``/mission/cancel`` with store ids, like ``serve_mission_planner`` does
with the planner's own.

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
    MISSION_CANCEL,
    MISSION_STATUS,
    MISSION_SUBMIT,
    CancelOrder,
    OrderQuery,
    OrderReport,
    OrderStatus,
    SubmitOrder,
)
from auranav.planning.mission_planner import MissionPlanner
from auranav.runtime.order_store import OrderStep, OrderStore, StoredOrder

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
        self._planner_id: dict[int, int] = {}  # store id -> planner's order id
        self._targets: dict[int, int] = {}  # store id -> target tag
        self._resumed: set[int] = set()  # store ids of interrupted orders driven on
        self._steps: dict[int, tuple[str, int, int, int | None]] = {}  # store id -> last step
        planner.on_report.append(self._on_report)

    def restore(self) -> list[StoredOrder]:
        """Resume the interrupted orders and queue the QUEUED ones again, oldest first.

        Call once the robots are added to the planner at their re-localised places.

        Returns
        -------
        list of StoredOrder
            The orders handed over to the planner (an interrupted order whose robot stands on
            its target is marked succeeded instead, and not returned).
        """
        steps = {order.order_id: step for order, step in self.store.interrupted()}
        pending = self.store.orders(statuses=("running", "queued"))
        handed: list[StoredOrder] = []
        now = self.planner.clock.now_s()
        for order in pending:
            if order.order_id in steps:
                where = self.planner.location(order.robot)
                step = steps[order.order_id]
                if where is not None and where == self._target(order):
                    self.store.finish(order.order_id, "succeeded", "", ended_s=now)
                    _log.info(
                        "order %d %s -> %s: arrived while the planner was down (%s)",
                        order.order_id,
                        order.robot,
                        order.station,
                        _describe(step),
                    )
                    continue
                self._resumed.add(order.order_id)
                _log.info(
                    "order %d %s -> %s: resumed from where the robot stands (was %s)",
                    order.order_id,
                    order.robot,
                    order.station,
                    _describe(step),
                )
            self._hand_over(order)
            handed.append(order)
        if pending:
            _log.info(
                "restored %d order(s) from %s (%d resumed)",
                len(handed),
                self.store.path,
                len(self._resumed),
            )
        return handed

    def record_steps(self) -> None:
        """Store the step of every running order that moved on (schedule it, e.g. at 10 Hz)."""
        now = self.planner.clock.now_s()
        for robot in self.planner.robots:
            planner_id = self.planner.running(robot)
            order_id = None if planner_id is None else self._store_id.get(planner_id)
            if order_id is None:
                continue
            plan_state = self.planner.sequencer(robot).plan_state()
            last = plan_state.start_tag if plan_state.leg_index > 0 else None
            step = (plan_state.state, plan_state.leg_index, plan_state.leg_count, last)
            if self._steps.get(order_id) == step:
                continue
            self._steps[order_id] = step
            state, leg_index, leg_count, last_tag = step
            self.store.set_step(
                order_id,
                state=state,
                leg_index=leg_index,
                leg_count=leg_count,
                last_tag=last_tag,
                now_s=now,
            )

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

    def cancel(self, order_id: int, reason: str = "") -> OrderReport:
        """Cancel stored order ``order_id`` (see :meth:`MissionPlanner.cancel`).

        Parameters
        ----------
        order_id : int
            A store id.
        reason : str
            Why ("" for a plain cancel).

        Returns
        -------
        OrderReport
            From the store: CANCELLED, or unchanged if it had ended.
        """
        order = self.store.get(order_id)  # unknown id: OrderStoreError, the client's answer
        planner_id = self._planner_id.get(order.order_id)
        if planner_id is not None and not order.terminal:
            self.planner.cancel(planner_id, reason)  # the report reaches the store
        return self.status(order_id)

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
        """Serve ``/mission/submit``, ``/mission/status``, ``/mission/cancel`` on ``bus``.

        Parameters
        ----------
        bus : Bus
            The planner's bus.

        Returns
        -------
        list of ServiceServer
            The three servers.
        """
        return [
            bus.serve(
                MISSION_SUBMIT,
                SubmitOrder,
                OrderReport,
                lambda q: self.submit(q.robot, q.station, q.time_limit_s),
            ),
            bus.serve(MISSION_STATUS, OrderQuery, OrderReport, lambda q: self.status(q.order_id)),
            bus.serve(
                MISSION_CANCEL,
                CancelOrder,
                OrderReport,
                lambda q: self.cancel(q.order_id, q.reason),
            ),
        ]

    def _hand_over(self, order: StoredOrder) -> None:
        next_id = len(self.planner.orders) + 1
        self._store_id[next_id] = order.order_id
        self._planner_id[order.order_id] = next_id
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
            if order_id not in self._resumed:  # a resumed order started before the restart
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


def _describe(step: OrderStep | None) -> str:
    if step is None:
        return "no step stored"
    tag = f", last waypoint {step.last_tag}" if step.last_tag >= 0 else ""
    return f"in {step.state}, leg {step.leg_index + 1} of {step.leg_count}{tag}"
