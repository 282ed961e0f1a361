"""A bus on a simulated clock, with helpers to feed topics and capture what schemas publish."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from auranav.bus import topics
from auranav.bus.bus import Bus
from auranav.bus.clock import SimClock, seconds_to_ns
from auranav.bus.messages import (
    FloorValues,
    Odometry,
    Pose2D,
    PoseFix,
    RfidReading,
    RingValues,
)
from auranav.fields.path_fields import along_path_field, toward_path_field
from auranav.services.beacon import Beacon, serve_beacon
from auranav.services.field_server import FieldServer, LegFields
from auranav.services.topology import SimpleLeg, TableTopology, TagInfo, TagRole
from auranav.world.leg_kind import LegKind

ROBOT = "amiro1"
RES_M = 0.005


class Rig:
    def __init__(self) -> None:
        self.clock = SimClock()
        self.bus = Bus(clock=self.clock, node="test")
        self.captured: dict[str, list] = {}

    def at(self, t_s: float) -> None:
        """Move the clock to t_s and deliver everything pending."""
        self.clock.advance_to_ns(seconds_to_ns(t_s))
        self.bus.spin_once()

    def spin(self) -> None:
        for _ in range(5):
            self.bus.spin_once()

    def tick(self, schema):
        """Tick a schema and deliver what it published."""
        status = schema.tick()
        self.spin()
        return status

    def capture(self, topic: str, msg_type) -> list:
        out: list = []
        self.bus.subscribe(topic, msg_type, out.append)
        self.captured[topic] = out
        return out

    def publish(self, topic: str, msg_type, message) -> None:
        self.bus.publisher(topic, msg_type).publish(message)
        self.bus.spin_once()

    def ring(self, ticks, robot: str = ROBOT) -> None:
        t = self.clock.now_s()
        self.publish(
            topics.proximity_ring(robot), RingValues, RingValues(tuple(int(v) for v in ticks), t)
        )

    def floor(self, ticks, robot: str = ROBOT) -> None:
        t = self.clock.now_s()
        self.publish(topics.proximity_floor(robot), FloorValues, FloorValues(tuple(ticks), t))

    def rfid(self, tags, robot: str = ROBOT) -> None:
        t = self.clock.now_s()
        self.publish(topics.rfid_tag_list(robot), RfidReading, RfidReading(tuple(tags), t))

    def pose(self, x, y, theta, robot: str = ROBOT, odom=(0.0, 0.0, 0.0)) -> None:
        """Publish matching odometry and a fix (odometry frame offset by ``odom``)."""
        t = self.clock.now_s()
        ox, oy, oth = odom
        self.publish(
            topics.odom(robot),
            Odometry,
            Odometry(Pose2D(x - ox, y - oy, theta - oth), 0.0, 0.0, t),
        )
        self.publish(topics.pose(robot), PoseFix, PoseFix(Pose2D(x, y, theta), t))


@pytest.fixture
def rig() -> Rig:
    return Rig()


# --- a drawn two-station world ---------------------------------------------------------------
# 0.6 m x 0.4 m at 5 mm/px, a straight line at y = 0.2 m: station A (tag 1) at x = 0.05, its
# gateway tag 2 at x = 0.25, descent fork tag 3 at x = 0.43, a line tag 9 at (0.55, 0.2); the
# descent bends down at x = 0.5 to station B (tag 4) at (0.5, 0.06). Legs overlap by at least
# 0.15 m past their end tags (an RFID tag reads 0.10 m early).

TAGS = [
    TagInfo(1, TagRole.STATION, "A"),
    TagInfo(2, TagRole.FORK, "A"),
    TagInfo(3, TagRole.FORK, "B"),
    TagInfo(4, TagRole.STATION, "B"),
    TagInfo(9, TagRole.LINE, ""),
]
LEGS = [
    SimpleLeg(LegKind.LEAVE, 1, 2, "leave-1-2"),
    SimpleLeg(LegKind.TRANSIT, 2, 3, "transit-2-3"),
    SimpleLeg(LegKind.DESCEND, 3, 4, "descend-3-4"),
]
WIDTH_PX, HEIGHT_PX = 120, 80


def _mask(points_m) -> np.ndarray:
    img = np.zeros((HEIGHT_PX, WIDTH_PX), np.uint8)
    px = [(int(round(x / RES_M)), int(round(HEIGHT_PX - y / RES_M))) for x, y in points_m]
    for a, b in zip(px[:-1], px[1:], strict=True):
        cv2.line(img, a, b, 255, thickness=4)
    return img > 0


def _leg_fields(points_m, band_m: float) -> LegFields:
    mask = _mask(points_m)
    along = along_path_field(mask, resolution_m=RES_M, start_m=points_m[0])
    toward = toward_path_field(mask, resolution_m=RES_M, band_m=band_m)
    return LegFields(along.cropped(), toward.cropped(), band_m)


@pytest.fixture(scope="session")
def world_fields() -> dict[str, LegFields]:
    return {
        "leave-1-2": _leg_fields([(0.03, 0.2), (0.40, 0.2)], 0.03),
        "transit-2-3": _leg_fields([(0.10, 0.2), (0.57, 0.2)], 0.05),
        "descend-3-4": _leg_fields([(0.28, 0.2), (0.5, 0.2), (0.5, 0.04)], 0.03),
    }


@pytest.fixture
def world(rig: Rig, world_fields):
    """Serve the beacon on the rig's bus; return the field server."""
    beacon = Beacon(TableTopology(TAGS, {(1, 4): LEGS}))
    serve_beacon(rig.bus, beacon)
    return FieldServer(world_fields)
