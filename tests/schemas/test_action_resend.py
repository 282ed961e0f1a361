"""A motor schema sends an unchanged action again only at half move-robot's window; stay-on-path
reuses its vector while the pose estimate is the same."""

import pytest

from auranav.bus import topics
from auranav.bus.messages import Feedback, MotorAction
from auranav.fields.vector_field import VectorField
from auranav.schemas.config import SchemaConfig
from auranav.schemas.messages import LegGoal
from auranav.schemas.status import Status
from auranav.schemas.stay_on_path import StayOnPath

ROBOT = "amiro1"


def _stay(rig, world):
    out = rig.capture(topics.interconnection(ROBOT), MotorAction)
    schema = StayOnPath(ROBOT, SchemaConfig.preset("default"), world)
    schema.attach(rig.bus)
    schema.start(LegGoal(1, 4, None))
    rig.pose(0.1, 0.205, 0.0)
    return schema, out


def test_unchanged_action_is_resent_at_half_the_window_and_a_change_goes_out_at_once(rig, world):
    schema, out = _stay(rig, world)
    assert SchemaConfig.preset("default").move_robot.window_s == pytest.approx(0.04)
    for i in range(9):  # 0 .. 80 ms, same pose: the same vector every tick
        rig.at(0.01 * i)
        assert rig.tick(schema) is Status.RUNNING
    stamps = [round(a.stamp_s, 3) for a in out]
    assert stamps == [0.0, 0.02, 0.04, 0.06, 0.08]
    assert len({(a.x_mps, a.y_mps) for a in out}) == 1 and abs(out[0].y_mps) > 0
    # a new pose: a new vector, sent at once (10 ms after the last one)
    rig.at(0.09)
    rig.pose(0.12, 0.195, 0.0)
    rig.tick(schema)
    assert round(out[-1].stamp_s, 3) == 0.09 and out[-1].y_mps * out[0].y_mps < 0
    # the gain changes what is sent: at once too
    rig.at(0.10)
    rig.publish(topics.feedback(ROBOT), Feedback, Feedback("traffic", None, 0.0, 0.1))
    rig.tick(schema)
    assert round(out[-1].stamp_s, 3) == 0.10 and out[-1].y_mps == 0.0
    # a restart sends its first action at once
    count = len(out)
    schema.start(LegGoal(1, 4, None))
    rig.at(0.11)
    rig.tick(schema)
    assert len(out) == count + 1


def test_stay_on_path_recomputes_only_for_a_new_estimate(rig, world, monkeypatch):
    schema, _ = _stay(rig, world)
    rig.at(0.0)
    rig.tick(schema)  # the leg arrives, first vector
    first = schema.output
    assert first is not None and abs(first[1]) > 0
    calls = []
    real = VectorField.at_xy

    def counting(field, x_m, y_m):
        calls.append((x_m, y_m))
        return real(field, x_m, y_m)

    monkeypatch.setattr(VectorField, "at_xy", counting)
    for i in range(1, 4):
        rig.at(0.01 * i)
        rig.tick(schema)
        assert schema.output == first
    assert calls == []  # the same estimate: no new sample
    rig.pose(0.11, 0.195, 0.0)  # the other side of the line
    rig.tick(schema)
    assert calls == [(pytest.approx(0.11), pytest.approx(0.195))]
    assert schema.output != first
