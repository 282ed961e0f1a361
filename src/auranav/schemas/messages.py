"""Goals, feedback and results of the motor schemas' actions (plain data, bus messages)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from auranav.bus.messages import Message
from auranav.schemas.path_curvature import PathCurvature
from auranav.schemas.traffic_advice import TrafficAdvice
from auranav.services.beacon_messages import Waypoint


@dataclass(frozen=True, slots=True)
class LegGoal(Message):
    """Goal of move-to-target and stay-on-path: the route and the last waypoint passed.

    Parameters
    ----------
    initial_tag : int
        Tag where the route starts.
    target_tag : int
        Tag of the route's target station.
    last_tag : int or None
        Last waypoint passed (the start of the leg to drive); None at the route's start.
    """

    TYPE_NAME: ClassVar[str] = "schemas.LegGoal"
    initial_tag: int
    target_tag: int
    last_tag: int | None = None


@dataclass(frozen=True, slots=True)
class SchemaFeedback(Message):
    """Progress of a running schema, for humans.

    Parameters
    ----------
    schema : str
        Sender name of the schema.
    text : str
        Its ``feedback_message``.
    """

    TYPE_NAME: ClassVar[str] = "schemas.SchemaFeedback"
    schema: str
    text: str


@dataclass(frozen=True, slots=True)
class SchemaResult(Message):
    """How a schema's run ended (the result of its action).

    Parameters
    ----------
    schema : str
        Sender name of the schema.
    success : bool
        True when it reached its goal.
    reason : str
        Why it failed ("" on success).
    event : Waypoint or None
        move-to-target: the waypoint reached (ASCEND, DESCEND or STOP).
    tag_id : int or None
        move-to-target: the tag of that waypoint.
    next_leg_key : str or None
        move-to-target: the leg to drive next (None after STOP).
    """

    TYPE_NAME: ClassVar[str] = "schemas.SchemaResult"
    schema: str
    success: bool
    reason: str = ""
    event: Waypoint | None = None
    tag_id: int | None = None
    next_leg_key: str | None = None


SCHEMA_MESSAGE_TYPES: tuple[type[Message], ...] = (
    LegGoal,
    SchemaFeedback,
    SchemaResult,
    PathCurvature,
    TrafficAdvice,
)
"""Message types the schema layer adds to the bus registry."""
