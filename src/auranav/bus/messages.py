"""The message types of the bus: frozen dataclasses of plain data in SI units.

A message is a frozen dataclass deriving from :class:`Message` that names itself on the wire
with the class variables ``TYPE_NAME`` (unique within a
:class:`~auranav.bus.registry.MessageRegistry`) and ``VERSION`` (the schema version, raised
whenever a field changes). Fields are plain data only: ``float``, ``int``, ``str``, ``bool``, an
:class:`enum.Enum`, ``X | None``, ``tuple[X, ...]``, a nested frozen dataclass (a leg key, a
:class:`Pose2D`) or ``Message`` (any registered message, used by the service and action
envelopes). Never arrays, never live objects: every message survives :mod:`auranav.bus.codec`
and so a trip to another process. Vector fields travel by their leg key, never as arrays.

Defining a message elsewhere (the schema and service layers do this)::

    @dataclass(frozen=True, slots=True)
    class StayOnPathGoal(Message):
        TYPE_NAME: ClassVar[str] = "StayOnPathGoal"
        VERSION: ClassVar[int] = 1
        leg_key: str

and list the type in the registry of the bus (``bus_registry().extended(StayOnPathGoal)``).

Units: metres, seconds, radians, m/s, rad/s. ``stamp_s`` is the time of the bus's clock at which
the value was true (for sensors: measured), in seconds.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import ClassVar

RING_SENSOR_COUNT = 8
"""Number of proximity ring sensors of an AMiRo (index 0 at 157.5 deg, counter-clockwise)."""
FLOOR_SENSOR_COUNT = 4
"""Number of floor sensors of an AMiRo (FRONT_RIGHT, WHEEL_RIGHT, WHEEL_LEFT, FRONT_LEFT)."""
RAW_TICKS_MAX = 65535
"""Largest raw reading of a VCNL4020 proximity sensor."""


class Message:
    """Base of every message type (a frozen dataclass of plain data).

    Subclasses set ``TYPE_NAME`` (their unique wire name) and ``VERSION`` (schema version).
    """

    __slots__ = ()
    TYPE_NAME: ClassVar[str] = ""
    VERSION: ClassVar[int] = 1


_isfinite = math.isfinite


def _check_finite(type_name: str, **values: float) -> None:
    """Raise ``ValueError`` naming the first non-finite value.

    Callers test ``math.isfinite`` of each value first and call this only when one fails, so
    the keyword dictionary is built on the error path only.
    """
    for name, value in values.items():
        if not math.isfinite(value):
            raise ValueError(f"{type_name}.{name} must be finite, got {value!r}")


def _check_ticks(type_name: str, ticks: tuple[int, ...], count: int) -> None:
    """Raise ``ValueError`` unless ``ticks`` holds ``count`` raw readings in 0..65535."""
    if len(ticks) != count:
        raise ValueError(f"{type_name}.ticks must hold {count} readings, got {len(ticks)}")
    for index, tick in enumerate(ticks):
        if not 0 <= tick <= RAW_TICKS_MAX:
            raise ValueError(
                f"{type_name}.ticks[{index}] must be in 0..{RAW_TICKS_MAX}, got {tick!r}"
            )


class ActionKind(enum.Enum):
    """How move-robot treats a motor action."""

    COMMON = "common"
    """Summed with the other schemas' actions of the window."""
    INTERRUPT = "interrupt"
    """Stops the robot for this window, whatever the others say."""


@dataclass(frozen=True, slots=True)
class MotorAction(Message):
    """One motor schema's output: a desired planar velocity in the world (map) frame.

    Parameters
    ----------
    sender : str
        Id of the motor schema (the value of its schema-id enum member).
    x_mps, y_mps : float
        Desired velocity components along the map's x (right) and y (up) axes, in m/s.
    kind : ActionKind
        ``COMMON`` (summed) or ``INTERRUPT`` (stop).
    stamp_s : float
        Time the action was computed, in seconds of the bus clock.
    """

    TYPE_NAME: ClassVar[str] = "MotorAction"
    sender: str
    x_mps: float
    y_mps: float
    kind: ActionKind
    stamp_s: float

    def __post_init__(self) -> None:
        if not (_isfinite(self.x_mps) and _isfinite(self.y_mps) and _isfinite(self.stamp_s)):
            _check_finite("MotorAction", x_mps=self.x_mps, y_mps=self.y_mps, stamp_s=self.stamp_s)


@dataclass(frozen=True, slots=True)
class Feedback(Message):
    """A gain one schema sets on another (the thesis's *Feedback* topic).

    Parameters
    ----------
    sender : str
        Id of the schema that sends the factor.
    recipient : str or None
        Id of the schema addressed, ``None`` for all schemas.
    factor : float
        Gain applied to the recipient's output (0 inhibits, 1 is neutral, > 1 amplifies).
    stamp_s : float
        Time of sending, in seconds of the bus clock.
    """

    TYPE_NAME: ClassVar[str] = "Feedback"
    sender: str
    recipient: str | None
    factor: float
    stamp_s: float

    def __post_init__(self) -> None:
        if not (_isfinite(self.factor) and _isfinite(self.stamp_s)):
            _check_finite("Feedback", factor=self.factor, stamp_s=self.stamp_s)

    def addresses(self, schema_id: str) -> bool:
        """Return whether this feedback applies to the schema ``schema_id``.

        Parameters
        ----------
        schema_id : str
            Id of the schema asking.

        Returns
        -------
        bool
            True when addressed to that schema or to all.
        """
        return self.recipient is None or self.recipient == schema_id


@dataclass(frozen=True, slots=True)
class DriveCommand(Message):
    """The velocity command of a differential-drive robot (``/R/cmd_vel``).

    Parameters
    ----------
    v_mps : float
        Forward speed in m/s (negative drives backwards).
    omega_radps : float
        Turn rate in rad/s, counter-clockwise positive.
    stamp_s : float
        Time of the command, in seconds of the bus clock.
    """

    TYPE_NAME: ClassVar[str] = "DriveCommand"
    v_mps: float
    omega_radps: float
    stamp_s: float

    def __post_init__(self) -> None:
        if not (_isfinite(self.v_mps) and _isfinite(self.omega_radps) and _isfinite(self.stamp_s)):
            _check_finite(
                "DriveCommand", v_mps=self.v_mps, omega_radps=self.omega_radps, stamp_s=self.stamp_s
            )


@dataclass(frozen=True, slots=True)
class Pose2D(Message):
    """A planar pose (a value nested in :class:`PoseFix` and :class:`Odometry`).

    Parameters
    ----------
    x_m, y_m : float
        Position in metres in the frame of the enclosing message.
    theta_rad : float
        Heading in radians, counter-clockwise from the x axis (not wrapped: odometry may
        accumulate turns).
    """

    TYPE_NAME: ClassVar[str] = "Pose2D"
    x_m: float
    y_m: float
    theta_rad: float

    def __post_init__(self) -> None:
        if not (_isfinite(self.x_m) and _isfinite(self.y_m) and _isfinite(self.theta_rad)):
            _check_finite("Pose2D", x_m=self.x_m, y_m=self.y_m, theta_rad=self.theta_rad)


@dataclass(frozen=True, slots=True)
class PoseFix(Message):
    """An absolute pose fix, e.g. from the tracking cameras (``/R/pose``, 15 Hz, with noise).

    Parameters
    ----------
    pose : Pose2D
        The measured pose.
    stamp_s : float
        Time of the measurement, in seconds of the bus clock.
    frame : str
        Frame of ``pose``, ``"map"`` (world frame, origin at the map's lower-left corner).
    """

    TYPE_NAME: ClassVar[str] = "PoseFix"
    pose: Pose2D
    stamp_s: float
    frame: str = "map"

    def __post_init__(self) -> None:
        if not _isfinite(self.stamp_s):
            _check_finite("PoseFix", stamp_s=self.stamp_s)


@dataclass(frozen=True, slots=True)
class Odometry(Message):
    """Wheel odometry (``/R/odom``): a drifting pose in the odometry frame plus velocities.

    Parameters
    ----------
    pose : Pose2D
        Integrated pose in the ``frame`` frame (starts where the robot started, drifts).
    v_mps : float
        Measured forward speed in m/s.
    omega_radps : float
        Measured turn rate in rad/s, counter-clockwise positive.
    stamp_s : float
        Time of the measurement, in seconds of the bus clock.
    frame : str
        Frame of ``pose``, ``"odom"``.
    """

    TYPE_NAME: ClassVar[str] = "Odometry"
    pose: Pose2D
    v_mps: float
    omega_radps: float
    stamp_s: float
    frame: str = "odom"

    def __post_init__(self) -> None:
        if not (_isfinite(self.v_mps) and _isfinite(self.omega_radps) and _isfinite(self.stamp_s)):
            _check_finite(
                "Odometry", v_mps=self.v_mps, omega_radps=self.omega_radps, stamp_s=self.stamp_s
            )


@dataclass(frozen=True, slots=True)
class RingValues(Message):
    """Raw readings of the 8 proximity ring sensors (``/R/proximity_ring/values``).

    Parameters
    ----------
    ticks : tuple of 8 int
        Raw VCNL4020 values in 0..65535 (larger is closer), by sensor index.
    stamp_s : float
        Time of the measurement, in seconds of the bus clock.
    """

    TYPE_NAME: ClassVar[str] = "RingValues"
    ticks: tuple[int, ...]
    stamp_s: float

    def __post_init__(self) -> None:
        _check_ticks("RingValues", self.ticks, RING_SENSOR_COUNT)
        if not _isfinite(self.stamp_s):
            _check_finite("RingValues", stamp_s=self.stamp_s)


@dataclass(frozen=True, slots=True)
class FloorValues(Message):
    """Raw readings of the 4 floor sensors (``/R/proximity_floor/values``).

    Parameters
    ----------
    ticks : tuple of 4 int
        Raw values in 0..65535 (black line low, white floor high), by sensor index
        (0 FRONT_RIGHT, 1 WHEEL_RIGHT, 2 WHEEL_LEFT, 3 FRONT_LEFT).
    stamp_s : float
        Time of the measurement, in seconds of the bus clock.
    """

    TYPE_NAME: ClassVar[str] = "FloorValues"
    ticks: tuple[int, ...]
    stamp_s: float

    def __post_init__(self) -> None:
        _check_ticks("FloorValues", self.ticks, FLOOR_SENSOR_COUNT)
        if not _isfinite(self.stamp_s):
            _check_finite("FloorValues", stamp_s=self.stamp_s)


@dataclass(frozen=True, slots=True)
class RfidReading(Message):
    """The RFID tags in reading range (``/R/rfid_tag_list``), possibly none.

    Parameters
    ----------
    tag_ids : tuple of int
        Ids of the tags in range, nearest first.
    stamp_s : float
        Time of the reading, in seconds of the bus clock.
    """

    TYPE_NAME: ClassVar[str] = "RfidReading"
    tag_ids: tuple[int, ...]
    stamp_s: float

    def __post_init__(self) -> None:
        if not _isfinite(self.stamp_s):
            _check_finite("RfidReading", stamp_s=self.stamp_s)


@dataclass(frozen=True, slots=True)
class Empty(Message):
    """A message without content (a service request or reply that needs no data)."""

    TYPE_NAME: ClassVar[str] = "Empty"


# --- envelopes of services and actions (used by auranav.bus itself) -----------------------------


@dataclass(frozen=True, slots=True)
class ServiceRequest(Message):
    """A service call on the wire (topic ``<service>/request``).

    Parameters
    ----------
    request_id : str
        Unique id of the call (``<node>/<number>``).
    reply_topic : str
        Topic the reply goes to.
    payload : Message
        The request.
    stamp_s : float
        Time of the call, in seconds of the caller's clock.
    """

    TYPE_NAME: ClassVar[str] = "ServiceRequest"
    request_id: str
    reply_topic: str
    payload: Message
    stamp_s: float


@dataclass(frozen=True, slots=True)
class ServiceReply(Message):
    """A service reply on the wire: the reply, or the error text when the handler failed.

    Parameters
    ----------
    request_id : str
        Id of the call answered.
    payload : Message or None
        The reply; ``None`` when ``error`` is set.
    error : str or None
        The handler's failure (exception type and text), ``None`` on success.
    stamp_s : float
        Time of the reply, in seconds of the server's clock.
    """

    TYPE_NAME: ClassVar[str] = "ServiceReply"
    request_id: str
    payload: Message | None
    error: str | None
    stamp_s: float


class GoalStatus(enum.Enum):
    """The status of an action goal."""

    PENDING = "pending"
    """Sent, not yet accepted by a server."""
    ACTIVE = "active"
    """Accepted and being pursued."""
    SUCCEEDED = "succeeded"
    """The server reached the goal."""
    ABORTED = "aborted"
    """The server gave up (the text says why)."""
    CANCELED = "canceled"
    """Cancelled on the client's request."""
    PREEMPTED = "preempted"
    """Replaced by a newer goal on the same action."""
    LOST = "lost"
    """No server accepted the goal in time (none running?)."""

    @property
    def terminal(self) -> bool:
        """Whether the goal has ended (no further status changes)."""
        return self not in (GoalStatus.PENDING, GoalStatus.ACTIVE)


@dataclass(frozen=True, slots=True)
class ActionGoal(Message):
    """A new goal for an action (topic ``<action>/goal``).

    Parameters
    ----------
    goal_id : str
        Unique id of the goal (``<node>/<number>``).
    goal : Message
        The goal itself.
    stamp_s : float
        Time of sending, in seconds of the client's clock.
    """

    TYPE_NAME: ClassVar[str] = "ActionGoal"
    goal_id: str
    goal: Message
    stamp_s: float


@dataclass(frozen=True, slots=True)
class ActionCancel(Message):
    """A request to cancel a goal (topic ``<action>/cancel``).

    Parameters
    ----------
    goal_id : str
        Id of the goal to cancel.
    stamp_s : float
        Time of sending, in seconds of the client's clock.
    """

    TYPE_NAME: ClassVar[str] = "ActionCancel"
    goal_id: str
    stamp_s: float


@dataclass(frozen=True, slots=True)
class ActionStatus(Message):
    """A non-terminal status change of a goal, e.g. accepted (topic ``<action>/status``).

    Parameters
    ----------
    goal_id : str
        Id of the goal.
    status : GoalStatus
        The new status.
    text : str
        Human-readable detail.
    stamp_s : float
        Time of the change, in seconds of the server's clock.
    """

    TYPE_NAME: ClassVar[str] = "ActionStatus"
    goal_id: str
    status: GoalStatus
    text: str
    stamp_s: float


@dataclass(frozen=True, slots=True)
class ActionFeedback(Message):
    """Progress of an active goal (topic ``<action>/feedback``).

    Parameters
    ----------
    goal_id : str
        Id of the goal.
    feedback : Message
        The action's feedback message.
    stamp_s : float
        Time of sending, in seconds of the server's clock.
    """

    TYPE_NAME: ClassVar[str] = "ActionFeedback"
    goal_id: str
    feedback: Message
    stamp_s: float


@dataclass(frozen=True, slots=True)
class ActionResult(Message):
    """The end of a goal (topic ``<action>/result``): terminal status and optional result.

    Parameters
    ----------
    goal_id : str
        Id of the goal.
    status : GoalStatus
        Terminal status (SUCCEEDED, ABORTED, CANCELED or PREEMPTED).
    result : Message or None
        The action's result message, if the server gave one.
    text : str
        Human-readable detail (the reason of an abort).
    stamp_s : float
        Time of the end, in seconds of the server's clock.
    """

    TYPE_NAME: ClassVar[str] = "ActionResult"
    goal_id: str
    status: GoalStatus
    result: Message | None
    text: str
    stamp_s: float

    def __post_init__(self) -> None:
        if not self.status.terminal:
            raise ValueError(f"ActionResult.status must be terminal, got {self.status.name}")


BUS_MESSAGE_TYPES: tuple[type[Message], ...] = (
    MotorAction,
    Feedback,
    DriveCommand,
    Pose2D,
    PoseFix,
    Odometry,
    RingValues,
    FloorValues,
    RfidReading,
    Empty,
    ServiceRequest,
    ServiceReply,
    ActionGoal,
    ActionCancel,
    ActionStatus,
    ActionFeedback,
    ActionResult,
)
"""Every message type defined here, in a fixed order (the base of every registry)."""
