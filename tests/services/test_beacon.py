import pytest

from auranav.errors import InputError
from auranav.services.beacon import Beacon, UnknownTag
from auranav.services.beacon_messages import Waypoint
from auranav.services.topology import SimpleLeg, TableTopology, TagInfo, TagRole
from auranav.world.leg_kind import LegKind

# A drawn two-station world: stations 1000 and 2000 on spurs below a loop, forks 1001/1002 and
# 2001/2002, one line tag 3000 on the loop.
TAGS = [
    TagInfo(1000, TagRole.STATION, "stock 1"),
    TagInfo(1001, TagRole.FORK, "stock 1"),
    TagInfo(1002, TagRole.FORK, "stock 1"),
    TagInfo(2000, TagRole.STATION, "stock 2"),
    TagInfo(2001, TagRole.FORK, "stock 2"),
    TagInfo(2002, TagRole.FORK, "stock 2"),
    TagInfo(3000, TagRole.LINE, ""),
]
ROUTES = {
    (1000, 2000): [
        SimpleLeg(LegKind.LEAVE, 1000, 1002, "leave-1000-1002"),
        SimpleLeg(LegKind.TRANSIT, 1002, 2001, "transit-1002-2001"),
        SimpleLeg(LegKind.DESCEND, 2001, 2000, "descend-2001-2000"),
    ],
    (1000, 1000): [
        SimpleLeg(LegKind.LEAVE, 1000, 1002, "leave-1000-1002"),
        SimpleLeg(LegKind.TRANSIT, 1002, 1001, "transit-1002-1001"),
        SimpleLeg(LegKind.DESCEND, 1001, 1000, "descend-1001-1000"),
    ],
}


@pytest.fixture
def beacon():
    return Beacon(TableTopology(TAGS, ROUTES))


def test_identify(beacon):
    assert beacon.identify(2001).role is TagRole.FORK
    assert beacon.identify(1000).station == "stock 1"
    with pytest.raises(UnknownTag, match="unknown RFID tag 42"):
        beacon.identify(42)


def test_leg_for_initial_and_last_tags(beacon):
    first = beacon.leg(1000, 2000, None)
    assert (first.leg_key, first.kind, first.index, first.count) == (
        "leave-1000-1002",
        "LEAVE",
        0,
        3,
    )
    assert not first.last
    second = beacon.leg(1000, 2000, 1002)
    assert second.leg_key == "transit-1002-2001" and second.end_tag == 2001
    third = beacon.leg(1000, 2000, 2001)
    assert third.kind == "DESCEND" and third.last
    with pytest.raises(InputError, match="tag 2002 is not a waypoint"):
        beacon.leg(1000, 2000, 2002)
    with pytest.raises(InputError, match="no route from tag 2000 to tag 1000"):
        beacon.leg(2000, 1000, None)


def test_waypoints_along_a_route(beacon):
    script = [  # (last waypoint, tag read, event, reached, next key)
        (None, 1000, Waypoint.START, False, None),
        (None, 1001, Waypoint.TRANSIT, False, None),
        (None, 1002, Waypoint.ASCEND, True, "transit-1002-2001"),
        (1002, 1002, Waypoint.TRANSIT, False, None),
        (1002, 3000, Waypoint.TRANSIT, False, None),
        (1002, 2001, Waypoint.DESCEND, True, "descend-2001-2000"),
        (2001, 2002, Waypoint.TRANSIT, False, None),
        (2001, 2000, Waypoint.STOP, True, None),
    ]
    for last, tag, event, reached, key in script:
        answer = beacon.waypoint(1000, 2000, last, tag)
        assert (answer.event, answer.reached, answer.next_leg_key) == (event, reached, key), (
            last,
            tag,
        )


def test_full_lap_does_not_stop_at_the_start(beacon):
    assert beacon.waypoint(1000, 1000, None, 1000).event is Waypoint.START
    assert beacon.waypoint(1000, 1000, 1002, 1001).event is Waypoint.DESCEND
    assert beacon.waypoint(1000, 1000, 1001, 1000).event is Waypoint.STOP


def test_unknown_tag_read_is_an_error(beacon):
    with pytest.raises(UnknownTag):
        beacon.waypoint(1000, 2000, None, 7)
