"""Every message of the schema and service layers survives the codec (another process)."""

from auranav.bus.codec import Codec
from auranav.bus.inprocess import InProcessTransport
from auranav.bus.registry import bus_registry
from auranav.schemas.messages import SCHEMA_MESSAGE_TYPES, LegGoal, SchemaFeedback, SchemaResult
from auranav.schemas.path_curvature import PathCurvature
from auranav.services.beacon_messages import (
    BEACON_MESSAGE_TYPES,
    LegAnswer,
    LegQuery,
    TagAnswer,
    TagQuery,
    Waypoint,
    WaypointAnswer,
    WaypointQuery,
)
from auranav.services.field_server import FIELD_MESSAGE_TYPES, FieldAnswer, FieldQuery
from auranav.services.topology import TagRole


def test_round_trip_through_the_codec():
    registry = bus_registry().extended(
        *SCHEMA_MESSAGE_TYPES, *BEACON_MESSAGE_TYPES, *FIELD_MESSAGE_TYPES
    )
    transport = InProcessTransport(codec=Codec(registry))
    messages = [
        LegGoal(1, 4, None),
        LegGoal(1, 4, 2),
        SchemaFeedback("stay_on_path", "on leg x"),
        SchemaResult("move_to_target", True, "", Waypoint.ASCEND, 2, "transit-2-3"),
        PathCurvature("move_to_target", 1.5, 0.25),
        TagQuery(3),
        TagAnswer(3, TagRole.FORK, "B"),
        LegQuery(1, 4, None),
        LegAnswer("k", "LEAVE", 1, 2, 0, 3),
        WaypointQuery(1, 4, None, 2),
        WaypointAnswer(2, Waypoint.STOP, True, None),
        FieldQuery("k"),
        FieldAnswer("k", 0.03, 1024),
    ]
    received = []
    transport.subscribe("/t", received.append)
    for message in messages:
        transport.publish("/t", message)
    transport.deliver()
    assert received == messages
