"""The mission planner (thesis 4.2.1): orders in, statuses out, the last stage of exceptions.

Orders ``robot -> station`` queue per robot and run one at a time on the robot's plan
sequencer. Every order ends: it succeeds when the robot stands on the station, fails with the
plan sequencer's reason when the plan gave up, fails at once when it cannot be planned (unknown
robot or station, no route), fails when its time limit passes (the plan is aborted), or is
cancelled (:meth:`MissionPlanner.cancel`: a queued order leaves the queue, a running one's plan
is aborted, so the robot stops where it stands, and its next order starts from there). The
planner never waits on anything: :meth:`MissionPlanner.tick` checks limits and starts queued
orders on the bus's clock.

On the bus (so a client in another process can use it): ``/mission/submit``
(SubmitOrder -> OrderReport), ``/mission/status`` (OrderQuery -> OrderReport) and
``/mission/cancel`` (CancelOrder -> OrderReport).
"""

from __future__ import annotations

import logging
import math
from collections import deque
from collections.abc import Callable, Iterable
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any, Protocol

from auranav.bus.bus import Bus
from auranav.bus.clock import Clock
from auranav.bus.executor import Executor, Job
from auranav.errors import InputError
from auranav.planning.config import PlanningConfig
from auranav.planning.messages import (
    MISSION_CANCEL,
    MISSION_STATUS,
    MISSION_SUBMIT,
    CancelOrder,
    OrderQuery,
    OrderReport,
    OrderStatus,
    PlanState,
    SubmitOrder,
)
from auranav.planning.path_sequencer import PathSequencer, Plan, PlanningError
from auranav.planning.plan_sequencer import FinishedCallback, PlanOutcome

if TYPE_CHECKING:
    from auranav.bus.services import ServiceServer

_log = logging.getLogger(__name__)

LOCATE_WAIT_S = 10.0
"""Bus seconds an order waits for a live pose of its robot (with ``locate``) before it starts
from the last waypoint known."""


def order_leg_keys(
    path_sequencer: PathSequencer, start_tag: int, targets: Iterable[str | int]
) -> list[str]:
    """Return the leg keys of a robot's orders, driven one after another from ``start_tag``.

    What a run's field cache can load before its clock starts (re-plans and parking moves may
    still need other legs). An order that cannot be planned is skipped, and the next one
    starts where the robot then still stands.

    Parameters
    ----------
    path_sequencer : PathSequencer
        Turns orders into plans.
    start_tag : int
        Where the robot starts (a station or a start mark).
    targets : iterable of str or int
        The orders' target stations, in order (names or tag ids).

    Returns
    -------
    list of str
        Leg keys (``str(LegKey)``) in driving order; repeats are kept.
    """
    keys: list[str] = []
    at = start_tag
    for target in targets:
        try:
            tag = path_sequencer.resolve(target)
            plan = path_sequencer.plan(at, tag)
        except PlanningError:
            continue
        keys.extend(leg.key for leg in plan.legs)
        at = tag
    return keys


class PlanDriver(Protocol):
    """What the mission planner uses of a robot's plan sequencer.

    A :class:`~auranav.planning.plan_sequencer.PlanSequencer` in the same process, or a handle
    on one in another process (:class:`auranav.runtime.remote_sequencer.RemoteSequencer`).
    """

    @property
    def robot(self) -> str:
        """Robot name."""

    @property
    def state(self) -> str:
        """Id of the current state of the plan machine."""

    @property
    def hold(self) -> str:
        """Why the robot waits on purpose ("" while it may drive)."""

    def plan_state(self) -> PlanState:
        """Return the current plan state."""

    def start(self, plan: Plan, on_finished: FinishedCallback | None = None) -> None:
        """Drive ``plan``; call ``on_finished`` once with the outcome."""

    def abort(self, reason: str) -> None:
        """End the running plan (harmless when none runs)."""


@dataclass
class _Robot:
    sequencer: PlanDriver
    location_tag: int | None
    queue: deque[int]
    running: int | None = None
    unlocated_since_s: float | None = None
    """Bus time since which ``locate`` found no live pose for the order at the queue's head."""


class MissionPlanner:
    """Queue transport orders per robot and report their statuses.

    Parameters
    ----------
    path_sequencer : PathSequencer
        Turns orders into plans.
    clock : Clock
        The bus's clock (times of the reports, time limits).
    config : PlanningConfig
        ``time_limit_s`` is the default limit of an order.
    """

    def __init__(self, path_sequencer: PathSequencer, clock: Clock, config: PlanningConfig) -> None:
        self.path_sequencer = path_sequencer
        self.clock = clock
        self.config = config
        self._robots: dict[str, _Robot] = {}
        self._orders: dict[int, OrderReport] = {}
        self._limits_s: dict[int, float] = {}
        self.on_report: list[Any] = []
        """Callables ``f(report)`` called at every status change (e.g. a log or a metric)."""
        self.locate: Callable[[str], int | None] | None = None
        """``locate(robot)``: where the robot stands now (a station or start-mark tag; None if
        not known), asked before each order starts; a distributed planner locates robots by
        their live poses. None (default): each order starts where the last one left the robot
        (the last waypoint it passed). Without a live pose the order waits up to
        :data:`LOCATE_WAIT_S`, then starts from the last waypoint known."""

    # --- robots ---------------------------------------------------------------------------------

    def add_robot(self, sequencer: PlanDriver, location: str | int | None) -> None:
        """Put a robot under the planner's command.

        Parameters
        ----------
        sequencer : PlanDriver
            The robot's plan sequencer (attached to its bus), or a handle on a remote one.
        location : str, int or None
            The station it stands on (name or tag), or the tag of the last waypoint it passed;
            None if unknown (its orders then fail with that reason).
        """
        robot = sequencer.robot
        if robot in self._robots:
            raise InputError(f"robot {robot!r} is already under the mission planner")
        tag: int | None
        if location is None:
            tag = None
        elif isinstance(location, int) and location in self.path_sequencer.topology.tags:
            tag = location
        else:
            tag = self.path_sequencer.resolve(location)
        self._robots[robot] = _Robot(sequencer, tag, deque())

    @property
    def robots(self) -> tuple[str, ...]:
        """Names of the robots, in the order added."""
        return tuple(self._robots)

    def location(self, robot: str) -> int | None:
        """Return the tag where ``robot`` stands or last passed (None if unknown).

        Parameters
        ----------
        robot : str
            Robot name.

        Returns
        -------
        int or None
        """
        return self._robots[robot].location_tag

    def running(self, robot: str) -> int | None:
        """Return the id of ``robot``'s running order (None if it runs none).

        Parameters
        ----------
        robot : str
            Robot name.

        Returns
        -------
        int or None
        """
        return self._robots[robot].running

    def sequencer(self, robot: str) -> PlanDriver:
        """Return ``robot``'s plan sequencer.

        Parameters
        ----------
        robot : str
            Robot name.

        Returns
        -------
        PlanDriver
        """
        return self._robots[robot].sequencer

    def relocate(self, robot: str, tag: int) -> None:
        """Set where ``robot`` stands (a start mark at its live pose, say) while it is idle.

        Its next order is planned from there (after a failed order the robot may stand well
        past the last waypoint it passed).

        Parameters
        ----------
        robot : str
            Robot name.
        tag : int
            A tag or start mark of the path sequencer's topology.

        Raises
        ------
        InputError
            The robot runs an order, or the tag is unknown.
        """
        entry = self._robots[robot]
        if entry.running is not None:
            raise InputError(f"cannot relocate {robot}: order {entry.running} is running")
        if tag not in self.path_sequencer.topology.tags:
            raise InputError(f"cannot relocate {robot}: unknown tag {tag}")
        entry.location_tag = tag

    def idle(self, robot: str) -> bool:
        """Return whether ``robot`` has neither a running nor a queued order.

        Parameters
        ----------
        robot : str
            Robot name.

        Returns
        -------
        bool
        """
        entry = self._robots[robot]
        return entry.running is None and not entry.queue

    # --- orders ---------------------------------------------------------------------------------

    def submit(
        self, robot: str, station: str | int, time_limit_s: float | None = None
    ) -> OrderReport:
        """Accept the order ``robot -> station``; return its report (QUEUED, or FAILED at once).

        Parameters
        ----------
        robot : str
            Robot name.
        station : str or int
            Station name or tag id.
        time_limit_s : float or None
            Longest run once started, in seconds (default ``config.time_limit_s``).

        Returns
        -------
        OrderReport
            QUEUED; FAILED with the reason for an unknown robot or station.
        """
        order_id = len(self._orders) + 1
        now = self.clock.now_s()
        limit = self.config.time_limit_s if not time_limit_s else float(time_limit_s)
        report = OrderReport(
            order_id, robot, str(station), -1, OrderStatus.QUEUED, "", now, -1.0, -1.0
        )
        reason = ""
        if not (math.isfinite(limit) and limit > 0):
            reason = f"time limit must be a positive number of seconds, got {time_limit_s!r}"
        elif robot not in self._robots:
            known = ", ".join(self._robots) or "none"
            reason = f"unknown robot {robot!r}; robots: {known}"
        else:
            try:
                report = replace(report, target_tag=self.path_sequencer.resolve(station))
            except PlanningError as exc:
                reason = str(exc)
        self._orders[order_id] = report
        self._limits_s[order_id] = limit
        if reason:
            return self._end(order_id, OrderStatus.FAILED, reason)
        self._robots[robot].queue.append(order_id)
        self._notify(report)
        return report

    def status(self, order_id: int) -> OrderReport:
        """Return the report of order ``order_id``.

        Parameters
        ----------
        order_id : int
            From :meth:`submit`.

        Returns
        -------
        OrderReport

        Raises
        ------
        InputError
            Unknown order id.
        """
        report = self._orders.get(order_id)
        if report is None:
            raise InputError(f"unknown order {order_id}; orders 1..{len(self._orders)} exist")
        return report

    def cancel(self, order_id: int, reason: str = "") -> OrderReport:
        """Cancel order ``order_id``: out of the queue, or its plan aborted (the robot stops).

        Parameters
        ----------
        order_id : int
            From :meth:`submit`.
        reason : str
            Why (the report's reason; "" for a plain cancel).

        Returns
        -------
        OrderReport
            CANCELLED; an order that had already ended is returned unchanged.

        Raises
        ------
        InputError
            Unknown order id.
        """
        return self._end_from_outside(order_id, OrderStatus.CANCELLED, reason)

    def fail(self, order_id: int, reason: str) -> OrderReport:
        """Fail order ``order_id`` with ``reason`` (e.g. its robot's link is lost for too long).

        As :meth:`cancel`, but the order ends FAILED: a queued order leaves the queue, a running
        one's plan is aborted.

        Parameters
        ----------
        order_id : int
            From :meth:`submit`.
        reason : str
            Why.

        Returns
        -------
        OrderReport
            FAILED; an order that had already ended is returned unchanged.
        """
        return self._end_from_outside(order_id, OrderStatus.FAILED, reason)

    def _end_from_outside(self, order_id: int, status: OrderStatus, reason: str) -> OrderReport:
        report = self.status(order_id)
        if report.status.terminal:
            return report
        entry = self._robots[report.robot]
        if entry.running == order_id:
            self._stop(entry, order_id, status, reason)
        else:
            entry.queue.remove(order_id)
            self._end(order_id, status, reason)
        return self._orders[order_id]

    @property
    def orders(self) -> tuple[OrderReport, ...]:
        """Every order's report, in submission order."""
        return tuple(self._orders.values())

    def all_ended(self) -> bool:
        """Return whether every order submitted so far has ended.

        Returns
        -------
        bool
        """
        return all(r.status.terminal for r in self._orders.values())

    # --- running --------------------------------------------------------------------------------

    def tick(self) -> None:
        """Fail orders past their time limit; start each idle robot's next order."""
        now = self.clock.now_s()
        for entry in self._robots.values():
            if entry.running is not None:
                order_id = entry.running
                report = self._orders[order_id]
                limit = self._limits_s[order_id]
                if now - report.started_s >= limit:
                    sequencer = entry.sequencer
                    hold = sequencer.hold or ("queue" if sequencer.plan_state().hold else "")
                    waiting = f", holding: {hold}" if hold else ""
                    reason = f"time limit of {limit:g} s exceeded in {sequencer.state}{waiting}"
                    self._stop(entry, order_id, OrderStatus.FAILED, reason)
            if entry.running is None and entry.queue:
                self._start(entry, entry.queue.popleft())

    def add_to(self, executor: Executor, rate_hz: float = 10.0) -> Job:
        """Schedule :meth:`tick`.

        Parameters
        ----------
        executor : Executor
            The executor of the planner's bus.
        rate_hz : float
            Tick rate in Hz.

        Returns
        -------
        Job
        """
        return executor.add(self.tick, rate_hz, name="mission_planner")

    def _start(self, entry: _Robot, order_id: int) -> None:
        report = self._orders[order_id]
        if self.locate is not None:
            found = self.locate(report.robot)
            if found is not None:
                entry.location_tag = found
                entry.unlocated_since_s = None
            else:
                # no live pose (a loaded machine delays them): the last waypoint known may lie
                # far behind (a cancelled plan in another process reports none), so wait a while
                now = self.clock.now_s()
                if entry.unlocated_since_s is None:
                    entry.unlocated_since_s = now
                if now - entry.unlocated_since_s < LOCATE_WAIT_S:
                    entry.queue.appendleft(order_id)
                    return
                _log.warning(
                    "order %d %s: no live pose for %.0f s: starting from the last waypoint known",
                    order_id,
                    report.robot,
                    now - entry.unlocated_since_s,
                )
                entry.unlocated_since_s = None
        if entry.location_tag is None:
            self._end(order_id, OrderStatus.FAILED, f"position of {report.robot} is unknown")
            return
        try:
            plan = self.path_sequencer.plan(entry.location_tag, report.target_tag)
        except PlanningError as exc:
            self._end(order_id, OrderStatus.FAILED, str(exc))
            return
        entry.running = order_id
        self._orders[order_id] = replace(
            report, status=OrderStatus.RUNNING, started_s=self.clock.now_s()
        )
        self._notify(self._orders[order_id])
        entry.sequencer.start(plan, lambda outcome: self._plan_finished(entry, order_id, outcome))

    def _plan_finished(self, entry: _Robot, order_id: int, outcome: PlanOutcome) -> None:
        if outcome.last_tag is not None:
            entry.location_tag = outcome.last_tag
        elif not outcome.success:
            pass  # never left the start: still there
        if entry.running != order_id:
            return  # already ended (time limit, cancel)
        status = OrderStatus.SUCCEEDED if outcome.success else OrderStatus.FAILED
        self._finish(entry, order_id, status, outcome.reason)

    def _stop(self, entry: _Robot, order_id: int, status: OrderStatus, reason: str) -> None:
        """End a running order from outside its plan: abort the plan, then report.

        The plan's outcome (the last waypoint passed, so where the robot's next order starts)
        arrives during the abort, before the report, so a listener that stores the robot's
        location with the report stores the new one.
        """
        entry.running = None
        entry.sequencer.abort(reason or status.value)
        self._end(order_id, status, reason)

    def _finish(self, entry: _Robot, order_id: int, status: OrderStatus, reason: str) -> None:
        entry.running = None
        self._end(order_id, status, reason)

    def _end(self, order_id: int, status: OrderStatus, reason: str) -> OrderReport:
        report = replace(
            self._orders[order_id], status=status, reason=reason, ended_s=self.clock.now_s()
        )
        self._orders[order_id] = report
        level = logging.WARNING if status is OrderStatus.FAILED else logging.INFO
        _log.log(
            level,
            "order %d %s -> %s: %s %s",
            order_id,
            report.robot,
            report.station,
            status.value,
            reason,
        )
        self._notify(report)
        return report

    def _notify(self, report: OrderReport) -> None:
        for callback in self.on_report:
            callback(report)


def serve_mission_planner(bus: Bus, planner: MissionPlanner) -> list[ServiceServer[Any, Any]]:
    """Serve ``/mission/submit``, ``/mission/status`` and ``/mission/cancel`` on ``bus``.

    Parameters
    ----------
    bus : Bus
        The planner's bus.
    planner : MissionPlanner
        The planner.

    Returns
    -------
    list of ServiceServer
        The three servers (``close()`` them to stop).
    """
    return [
        bus.serve(
            MISSION_SUBMIT,
            SubmitOrder,
            OrderReport,
            lambda q: planner.submit(q.robot, q.station, q.time_limit_s or None),
        ),
        bus.serve(MISSION_STATUS, OrderQuery, OrderReport, lambda q: planner.status(q.order_id)),
        bus.serve(
            MISSION_CANCEL,
            CancelOrder,
            OrderReport,
            lambda q: planner.cancel(q.order_id, q.reason),
        ),
    ]
