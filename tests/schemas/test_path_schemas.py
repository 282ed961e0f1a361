"""move-to-target and stay-on-path on a drawn route (fields from the real field functions)."""

import numpy as np
import pytest

from auranav.bus import topics
from auranav.bus.messages import ActionKind, MotorAction
from auranav.errors import InputError
from auranav.fields.grid_frame import GridFrame
from auranav.fields.vector_field import VectorField
from auranav.schemas.config import SchemaConfig
from auranav.schemas.messages import LegGoal
from auranav.schemas.move_to_target import MoveToTarget
from auranav.schemas.path_curvature import PathCurvature, along_curvature, path_curvature_topic
from auranav.schemas.status import Status
from auranav.schemas.stay_on_path import StayOnPath
from auranav.services.beacon_messages import Waypoint
from auranav.world.leg_kind import LegKind

ROBOT = "amiro1"
WHITE = (35000, 35000, 35000, 35000)
CROSSBAR = (35000, 5000, 5000, 35000)


def started(rig, cls, fields, goal, preset="default"):
    out = rig.capture(topics.interconnection(ROBOT), MotorAction)
    schema = cls(ROBOT, SchemaConfig.preset(preset), fields)
    schema.attach(rig.bus)
    schema.start(goal)
    return schema, out


def feed(rig, x, y, theta=0.0, tags=(), floor=WHITE):
    rig.pose(x, y, theta)
    rig.rfid(tags)
    rig.floor(floor)


def test_move_to_target_follows_the_along_field_and_reports_the_gateway(rig, world):
    curv = rig.capture(path_curvature_topic(ROBOT), PathCurvature)
    schema, out = started(rig, MoveToTarget, world, LegGoal(1, 4, None))
    feed(rig, 0.1, 0.2, tags=(1,))
    assert rig.tick(schema) is Status.RUNNING  # the beacon answered while the topics were fed
    assert out[-1].sender == "move_to_target"
    t = 0.0
    for x, y in ((0.1, 0.2), (0.15, 0.21), (0.2, 0.19)):
        t += 0.01
        rig.at(t)
        feed(rig, x, y, tags=(1,) if x < 0.12 else ())
        assert rig.tick(schema) is Status.RUNNING
        action = out[-1]
        assert action.kind is ActionKind.COMMON
        assert (action.x_mps, action.y_mps) == pytest.approx((0.1, 0.0), abs=0.005)
    assert "leg 1/3 to tag 2" in schema.feedback_message
    assert curv[-1].curvature_per_m == pytest.approx(0.0, abs=1.0)
    rig.at(0.1)
    feed(rig, 0.29, 0.2, tags=(2,))
    assert rig.tick(schema) is Status.RUNNING  # waypoint query in flight
    rig.at(0.11)
    feed(rig, 0.295, 0.2, tags=(2,))
    assert rig.tick(schema) is Status.SUCCESS
    assert schema.result.event is Waypoint.ASCEND and schema.result.tag_id == 2
    assert schema.result.next_leg_key == "transit-2-3"
    assert rig.tick(schema) is Status.SUCCESS  # stays done, publishes nothing more
    n = len(out)
    rig.tick(schema)
    assert len(out) == n


def test_move_to_target_on_the_descent_turns_and_needs_tag_and_crossbar(rig, world):
    schema, out = started(rig, MoveToTarget, world, LegGoal(1, 4, 3))
    feed(rig, 0.5, 0.15, theta=-np.pi / 2)
    rig.tick(schema)
    rig.at(0.01)
    feed(rig, 0.5, 0.15, theta=-np.pi / 2)
    assert rig.tick(schema) is Status.RUNNING
    assert np.hypot(out[-1].x_mps, out[-1].y_mps) == pytest.approx(0.1)
    assert out[-1].y_mps < -0.095  # down the side track
    rig.at(0.02)
    feed(rig, 0.5, 0.07, theta=-np.pi / 2, tags=(4,))  # station tag read, no crossbar yet
    rig.tick(schema)
    rig.at(0.03)
    feed(rig, 0.5, 0.065, theta=-np.pi / 2, tags=(4,))
    assert rig.tick(schema) is Status.RUNNING
    assert "looking for the crossbar" in schema.feedback_message
    rig.at(0.04)
    feed(rig, 0.5, 0.06, theta=-np.pi / 2, tags=(4,), floor=(35000, 5000, 20000, 35000))
    assert rig.tick(schema) is Status.RUNNING  # only one wheel sensor on the bar
    rig.at(0.05)
    feed(rig, 0.5, 0.055, theta=-np.pi / 2, tags=(4,), floor=CROSSBAR)
    assert rig.tick(schema) is Status.SUCCESS
    assert schema.result.event is Waypoint.STOP and schema.result.next_leg_key is None


def test_crossbar_without_the_station_tag_is_not_the_goal(rig, world):
    schema, _ = started(rig, MoveToTarget, world, LegGoal(1, 4, 3))
    for k in range(5):
        rig.at(0.01 * k)
        feed(rig, 0.5, 0.1, theta=-np.pi / 2, tags=(), floor=CROSSBAR)
        assert rig.tick(schema) is Status.RUNNING


def test_stay_on_path_points_back_and_stops_outside_the_band(rig, world):
    schema, out = started(rig, StayOnPath, world, LegGoal(1, 4, None))
    feed(rig, 0.1, 0.2)
    assert rig.tick(schema) is Status.RUNNING
    rig.at(0.01)
    feed(rig, 0.1, 0.215)  # 15 mm left of the line: pulled down (toward y = 0.2)
    assert rig.tick(schema) is Status.RUNNING
    above = out[-1]
    assert above.y_mps < -0.02 and abs(above.x_mps) < 0.2 * abs(above.y_mps)
    rig.at(0.02)
    feed(rig, 0.1, 0.185)
    assert rig.tick(schema) is Status.RUNNING
    assert out[-1].y_mps > 0.02
    rig.at(0.03)
    feed(rig, 0.1, 0.197)  # nearer the line: weaker pull (linear profile)
    rig.tick(schema)
    assert 0 < out[-1].y_mps < 0.5 * abs(above.y_mps)
    rig.at(0.04)
    feed(rig, 0.1, 0.25)  # 5 cm off a 3 cm band
    assert rig.tick(schema) is Status.FAILURE
    assert out[-1].kind is ActionKind.INTERRUPT
    assert "left the tolerance band (+-0.030 m) of leg leave-1-2 at (0.100, 0.250) m" in (
        schema.failure_reason
    )


def test_unknown_leg_key_fails_with_the_reason(rig, world_fields):
    from auranav.services.beacon import Beacon, serve_beacon
    from auranav.services.field_server import FieldServer
    from auranav.services.topology import SimpleLeg, TableTopology, TagInfo, TagRole

    tags = [TagInfo(1, TagRole.STATION, "A"), TagInfo(4, TagRole.STATION, "B")]
    serve_beacon(
        rig.bus, Beacon(TableTopology(tags, {(1, 4): [SimpleLeg(LegKind.LEAVE, 1, 4, "gone")]}))
    )
    schema, out = started(rig, StayOnPath, FieldServer(world_fields), LegGoal(1, 4, None))
    feed(rig, 0.1, 0.2)
    rig.tick(schema)
    assert rig.tick(schema) is Status.FAILURE
    assert "no fields for leg key 'gone'" in schema.failure_reason
    assert not out


def test_beacon_error_and_timeout_are_reported_not_hung(rig, world):
    schema, _ = started(rig, MoveToTarget, world, LegGoal(1, 99, None))
    feed(rig, 0.1, 0.2)
    rig.tick(schema)
    assert rig.tick(schema) is Status.FAILURE
    assert "unknown RFID tag 99" in schema.failure_reason


def test_service_timeout_is_reported(rig, world_fields):
    from auranav.services.field_server import FieldServer

    schema, _ = started(rig, MoveToTarget, FieldServer(world_fields), LegGoal(1, 4, None))
    statuses = []
    for k in range(8):  # no beacon running: the call times out after 0.5 s of bus time
        rig.at(0.1 * k)
        feed(rig, 0.1, 0.2)
        statuses.append(rig.tick(schema))
    assert statuses[:5] == [Status.RUNNING] * 5
    assert Status.FAILURE in statuses
    assert "gave no reply within 0.5 s" in schema.failure_reason


def test_a_start_mark_may_start_the_route_but_never_be_its_target(rig, world):
    # start marks (robots placed on the line between tags) have negative ids
    schema = MoveToTarget(ROBOT, SchemaConfig.preset("default"), world)
    schema.attach(rig.bus)
    schema.start(LegGoal(-1, 4, None))
    assert schema.status is Status.RUNNING
    with pytest.raises(InputError, match="target tag id must be >= 0"):
        schema.start(LegGoal(1, -2, None))


@pytest.mark.parametrize("radius_m, sense", [(0.3, 1.0), (0.5, 1.0), (0.3, -1.0), (0.19, 1.0)])
def test_along_curvature_on_an_arc_is_one_over_its_radius_with_the_turn_sign(radius_m, sense):
    # a field tangent to circles round (0.7, 0.7): counter-clockwise (left turn) for sense 1
    res = 0.0025
    frame = GridFrame(560, 560, res)
    rows, cols = np.indices(frame.shape)
    xy = frame.to_world(rows, cols)
    rel = xy - 0.7
    r = np.hypot(rel[..., 0], rel[..., 1])
    vectors = (
        sense * np.stack([-rel[..., 1], rel[..., 0]], axis=-1) / np.maximum(r, 1e-9)[..., None]
    )
    mask = np.abs(r - radius_m) < 0.04
    field = VectorField(vectors.astype(np.float32), mask, frame)
    lookahead = 0.02
    for angle in (0.0, 1.0, 2.5, -2.0):
        x, y = 0.7 + radius_m * np.cos(angle), 0.7 + radius_m * np.sin(angle)
        curvature = along_curvature(field, x, y, lookahead)
        assert curvature == pytest.approx(sense / radius_m, rel=0.03), (angle, curvature)
    # off the field (outside its mask) there is no curvature
    assert along_curvature(field, 0.7, 0.7, lookahead) == 0.0
