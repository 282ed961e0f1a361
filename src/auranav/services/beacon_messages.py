"""Bus messages of the beacon's services (the thesis's beacon_node): requests, answers, names.

Plain data (see :mod:`auranav.bus.messages`), apart from the server in
:mod:`auranav.services.beacon`, so that clients (the motor schemas, the plan sequencer, the ROS
bridge) map and send them without importing the server. Extend the bus registry with
:data:`BEACON_MESSAGE_TYPES` to send them to another process.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from typing import ClassVar

from auranav.bus.messages import Message
from auranav.services.topology import TagRole


class Waypoint(Enum):
    """The beacon's answer to a tag read on a leg."""

    START = "start"
    ASCEND = "ascend"
    DESCEND = "descend"
    TRANSIT = "transit"
    STOP = "stop"


@dataclass(frozen=True, slots=True)
class TagQuery(Message):
    """Request of ``identify``: the tag asked about."""

    TYPE_NAME: ClassVar[str] = "beacon.TagQuery"
    tag_id: int


@dataclass(frozen=True, slots=True)
class TagAnswer(Message):
    """Reply of ``identify``: the tag's role and station ("" if none)."""

    TYPE_NAME: ClassVar[str] = "beacon.TagAnswer"
    tag_id: int
    role: TagRole
    station: str


@dataclass(frozen=True, slots=True)
class LegQuery(Message):
    """Request of ``leg``: route ends and the last waypoint passed (None at the start)."""

    TYPE_NAME: ClassVar[str] = "beacon.LegQuery"
    initial_tag: int
    target_tag: int
    last_tag: int | None


@dataclass(frozen=True, slots=True)
class LegAnswer(Message):
    """Reply of ``leg``: the leg driven now, its key and its position in the route."""

    TYPE_NAME: ClassVar[str] = "beacon.LegAnswer"
    leg_key: str
    kind: str
    start_tag: int
    end_tag: int
    index: int
    count: int

    @property
    def last(self) -> bool:
        """True for the final leg of the route (its end is the target)."""
        return self.index == self.count - 1


@dataclass(frozen=True, slots=True)
class WaypointQuery(Message):
    """Request of ``waypoint``: route ends, last waypoint passed and the tag just read."""

    TYPE_NAME: ClassVar[str] = "beacon.WaypointQuery"
    initial_tag: int
    target_tag: int
    last_tag: int | None
    tag_id: int


@dataclass(frozen=True, slots=True)
class WaypointAnswer(Message):
    """Reply of ``waypoint``: what the tag means, and the leg to load next if one was reached."""

    TYPE_NAME: ClassVar[str] = "beacon.WaypointAnswer"
    tag_id: int
    event: Waypoint
    reached: bool
    next_leg_key: str | None


BEACON_MESSAGE_TYPES: tuple[type[Message], ...] = (
    TagQuery,
    TagAnswer,
    LegQuery,
    LegAnswer,
    WaypointQuery,
    WaypointAnswer,
)
"""Message types of the beacon's services (extend the bus registry with these)."""


# --- the service names ---------------------------------------------------------------------

BEACON_IDENTIFY = "/beacon/identify"
"""Service: TagQuery -> TagAnswer."""
BEACON_LEG = "/beacon/leg"
"""Service: LegQuery -> LegAnswer."""
BEACON_WAYPOINT = "/beacon/waypoint"
"""Service: WaypointQuery -> WaypointAnswer."""
