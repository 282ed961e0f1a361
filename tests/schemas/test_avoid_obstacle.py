import math

import pytest

from auranav.bus import topics
from auranav.bus.messages import ActionKind, MotorAction
from auranav.schemas.avoid_obstacle import AvoidObstacle
from auranav.schemas.config import SchemaConfig
from auranav.schemas.status import Status

ROBOT = "amiro1"


@pytest.mark.parametrize("heading", [0.0, math.pi / 2, -2.5])
def test_publishes_world_frame_avoidance_right_of_front_left_left_of_front_right(rig, heading):
    out = rig.capture(topics.interconnection(ROBOT), MotorAction)
    schema = AvoidObstacle(ROBOT, SchemaConfig.preset("default"))
    schema.attach(rig.bus)
    schema.start()
    rig.pose(0.5, 0.5, heading)
    forward = (math.cos(heading), math.sin(heading))
    left = (-math.sin(heading), math.cos(heading))
    for ticks, side in (([0, 0, 0, 500, 0, 0, 0, 0], -1), ([0, 0, 0, 0, 500, 0, 0, 0], 1)):
        rig.ring(ticks)
        assert schema.tick() is Status.RUNNING
        rig.spin()
        action = out[-1]
        assert action.sender == "avoid_obstacle" and action.kind is ActionKind.COMMON
        v = (action.x_mps, action.y_mps)
        assert side * (v[0] * left[0] + v[1] * left[1]) > 0.01  # to the correct side
        assert v[0] * forward[0] + v[1] * forward[1] > 0  # never backwards
    # nothing near: only the forward vector
    rig.ring([0] * 8)
    schema.tick()
    rig.spin()
    assert (out[-1].x_mps, out[-1].y_mps) == pytest.approx((0.02 * forward[0], 0.02 * forward[1]))
