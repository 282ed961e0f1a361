"""Bus messages of the planning layer: plan state, transport orders, traffic permits, reservations.

Plain data in SI units (see :mod:`auranav.bus.messages`); extend the bus registry with
:data:`PLANNING_MESSAGE_TYPES` to send them to another process.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import ClassVar

from auranav.bus import topics
from auranav.bus.messages import Message


class OrderStatus(enum.Enum):
    """Where a transport order stands."""

    QUEUED = "queued"
    """Accepted, waiting for the robot's earlier orders."""
    RUNNING = "running"
    """The robot's plan sequencer is driving it."""
    SUCCEEDED = "succeeded"
    """The robot stands on the target station."""
    FAILED = "failed"
    """Ended without reaching the station; ``reason`` says why."""
    CANCELLED = "cancelled"
    """Cancelled by a client (``/mission/cancel``); a running robot stopped where it stood."""

    @property
    def terminal(self) -> bool:
        """Whether the order has ended."""
        return self in (OrderStatus.SUCCEEDED, OrderStatus.FAILED, OrderStatus.CANCELLED)


class PermitKind(enum.Enum):
    """What a plan sequencer asks the traffic manager."""

    ENTER_SPUR = "enter_spur"
    """May I drive into the two-way spur whose descent fork is ``tag_id``?"""
    MERGE = "merge"
    """May I drive on towards the gateway ``tag_id`` and join the loop there?"""
    RELEASE = "release"
    """I have passed ``tag_id`` (a gateway): free what I held there."""
    PARK = "park"
    """I have no more orders: where do I park? (``tag_id`` is the last waypoint passed)."""


@dataclass(frozen=True, slots=True)
class PlanState(Message):
    """The observable state of one robot's plan sequencer (topic ``/R/plan_state``).

    Parameters
    ----------
    robot : str
        Robot name.
    state : str
        Id of the current state of the plan machine (``navigate_to_gateway``, ...).
    leg_index, leg_count : int
        Position of the current leg in the plan (``-1``/``0`` without a plan).
    leg_kind : str
        ``LegKind.name`` of the current leg (``LEAVE``, ``TRANSIT``, ``DESCEND``), "" without one.
    start_tag, end_tag : int
        Waypoint tags of the current leg (``-1`` without one).
    target_tag : int
        The plan's target station tag (``-1`` without one).
    hold : str
        Why the robot waits ("" while it drives): ``queue`` (wait-for-obstacle) or the
        traffic manager's reason.
    detail : str
        Last event or failure reason, for humans.
    stamp_s : float
        Bus time of the change, in seconds.
    leg_key : str
        ``str(LegKey)`` of the current leg ("" without one), so a viewer can draw it.
    """

    TYPE_NAME: ClassVar[str] = "planning.PlanState"
    VERSION: ClassVar[int] = 2
    robot: str
    state: str
    leg_index: int
    leg_count: int
    leg_kind: str
    start_tag: int
    end_tag: int
    target_tag: int
    hold: str
    detail: str
    stamp_s: float
    leg_key: str = ""


@dataclass(frozen=True, slots=True)
class SubmitOrder(Message):
    """Request of the mission planner's ``submit`` service: robot -> station.

    Parameters
    ----------
    robot : str
        Robot name.
    station : str
        Station name (any case; spaces, ``_``, ``-`` alike) or tag id as text.
    time_limit_s : float
        Longest run of the order once started, in seconds; ``0`` for the planner's default.
    """

    TYPE_NAME: ClassVar[str] = "planning.SubmitOrder"
    robot: str
    station: str
    time_limit_s: float = 0.0


@dataclass(frozen=True, slots=True)
class OrderQuery(Message):
    """Request of the mission planner's ``status`` service: the order asked about."""

    TYPE_NAME: ClassVar[str] = "planning.OrderQuery"
    order_id: int


@dataclass(frozen=True, slots=True)
class CancelOrder(Message):
    """Request of the mission planner's ``cancel`` service.

    Parameters
    ----------
    order_id : int
        The order to cancel.
    reason : str
        Why, for the report ("" for a plain cancel).
    """

    TYPE_NAME: ClassVar[str] = "planning.CancelOrder"
    order_id: int
    reason: str = ""


@dataclass(frozen=True, slots=True)
class OrderReport(Message):
    """Status of one transport order (reply of ``submit`` and ``status``).

    Parameters
    ----------
    order_id : int
        Number of the order (from 1, in submission order).
    robot : str
        Robot name.
    station : str
        Station as given.
    target_tag : int
        The station's tag (``-1`` if the station is unknown).
    status : OrderStatus
        Queued, running, succeeded, failed or cancelled.
    reason : str
        Why it failed ("" otherwise).
    submitted_s, started_s, ended_s : float
        Bus times in seconds (``-1`` for what has not happened yet).
    """

    TYPE_NAME: ClassVar[str] = "planning.OrderReport"
    order_id: int
    robot: str
    station: str
    target_tag: int
    status: OrderStatus
    reason: str
    submitted_s: float
    started_s: float
    ended_s: float

    @property
    def duration_s(self) -> float:
        """Run time from start to end in seconds (``-1`` while not ended or never started)."""
        if self.started_s < 0 or self.ended_s < 0:
            return -1.0
        return self.ended_s - self.started_s


def order_line(report: OrderReport) -> str:
    """Return an order's status as the one line ``auranav order`` and the web view show.

    Parameters
    ----------
    report : OrderReport
        The report.

    Returns
    -------
    str
        E.g. ``"order 3 amiro1 -> Stock 9: failed: unknown station 'Stock 9'; stations: ..."``.
    """
    reason = f": {report.reason}" if report.reason else ""
    return (
        f"order {report.order_id} {report.robot} -> {report.station}: {report.status.value}{reason}"
    )


@dataclass(frozen=True, slots=True)
class PermitRequest(Message):
    """A plan sequencer's question to the traffic manager.

    Parameters
    ----------
    robot : str
        Who asks.
    kind : PermitKind
        What for.
    tag_id : int
        The fork or gateway tag concerned.
    """

    TYPE_NAME: ClassVar[str] = "planning.PermitRequest"
    robot: str
    kind: PermitKind
    tag_id: int


@dataclass(frozen=True, slots=True)
class PermitAnswer(Message):
    """The traffic manager's answer.

    Parameters
    ----------
    granted : bool
        True: go on. False: hold where you are and ask again.
    reason : str
        Why the robot must hold (e.g. ``"spur of Stock 1 held by amiro2"``), "" when granted.
    x_m, y_m : float
        For PARK: the parking spot (world frame, metres); NaN-free ``0`` otherwise.
    stay : bool
        For PARK: True when the robot parks where it is (its station is not needed).
    """

    TYPE_NAME: ClassVar[str] = "planning.PermitAnswer"
    granted: bool
    reason: str = ""
    x_m: float = 0.0
    y_m: float = 0.0
    stay: bool = False


@dataclass(frozen=True, slots=True)
class Reservation(Message):
    """A shared place the traffic manager has granted to a robot.

    Parameters
    ----------
    place : str
        What is held, for humans (``"spur of Stock 1"``).
    robot : str
        Who holds it.
    """

    TYPE_NAME: ClassVar[str] = "planning.Reservation"
    place: str
    robot: str


@dataclass(frozen=True, slots=True)
class TrafficReservations(Message):
    """Every shared place held now (topic :data:`TRAFFIC_RESERVATIONS`, published at a low rate).

    Parameters
    ----------
    held : tuple of Reservation
        The places and their holders (empty: nothing is held).
    stamp_s : float
        Bus time of the state, seconds.
    """

    TYPE_NAME: ClassVar[str] = "planning.TrafficReservations"
    held: tuple[Reservation, ...]
    stamp_s: float


PLANNING_MESSAGE_TYPES: tuple[type[Message], ...] = (
    PlanState,
    SubmitOrder,
    OrderQuery,
    CancelOrder,
    OrderReport,
    PermitRequest,
    PermitAnswer,
    Reservation,
    TrafficReservations,
)
"""Message types the planning layer adds to the bus registry."""

MISSION_SUBMIT = "/mission/submit"
"""Service: SubmitOrder -> OrderReport (the new order, QUEUED, or FAILED if unknown)."""
MISSION_STATUS = "/mission/status"
"""Service: OrderQuery -> OrderReport."""
MISSION_CANCEL = "/mission/cancel"
"""Service: CancelOrder -> OrderReport (CANCELLED, or the report of an order that had ended)."""
TRAFFIC_PERMIT = "/traffic/permit"
"""Service: PermitRequest -> PermitAnswer."""
TRAFFIC_RESERVATIONS = "/traffic/reservations"
"""Topic: TrafficReservations, the traffic manager's held places (for the view and recorder)."""
TRAFFIC_SENDER = "traffic"
"""Sender name of the traffic hold on ``/R/feedback`` (factor 0 holds, 1 releases)."""
ESCAPE_SENDER = "escape"
"""Sender name of the escape behaviour's noise vector on ``/R/interconnection``."""


def plan_state_topic(robot: str) -> str:
    """Return ``/R/plan_state`` (PlanState), the plan sequencer's current state.

    Parameters
    ----------
    robot : str
        Robot name.

    Returns
    -------
    str
        The topic name.
    """
    return topics.join(robot, "plan_state")
