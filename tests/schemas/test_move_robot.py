import math

import pytest

from auranav.bus import topics
from auranav.bus.messages import ActionKind, DriveCommand, Feedback, MotorAction
from auranav.schemas.config import SchemaConfig
from auranav.schemas.move_robot import MoveRobot
from auranav.schemas.path_curvature import PathCurvature, path_curvature_topic
from auranav.schemas.status import Status

ROBOT = "amiro1"


def make(rig, preset):
    cmds = rig.capture(topics.cmd_vel(ROBOT), DriveCommand)
    schema = MoveRobot(ROBOT, SchemaConfig.preset(preset))
    schema.attach(rig.bus)
    schema.start()
    return schema, cmds


def send(rig, sender, x, y, kind=ActionKind.COMMON):
    rig.publish(
        topics.interconnection(ROBOT),
        MotorAction,
        MotorAction(sender, x, y, kind, rig.clock.now_s()),
    )


def test_thesis_window_last_action_per_sender_and_split(rig):
    schema, cmds = make(rig, "thesis")
    rig.pose(0.0, 0.0, 0.0)
    send(rig, "move_to_target", 0.5, 0.0)
    send(rig, "move_to_target", 0.025, 0.0)  # replaces the first
    send(rig, "stay_on_path", 0.0, 0.025)
    rig.at(0.04)
    rig.pose(0.0, 0.0, 0.0)
    assert rig.tick(schema) is Status.RUNNING
    # sum (0.025, 0.025): |v| = 0.0354 m/s = 0.707 units, dphi = 45 deg
    units = math.hypot(0.025, 0.025) / 0.05
    assert cmds[-1].v_mps == pytest.approx(0.05 * units * 1.0)
    assert cmds[-1].omega_radps == pytest.approx((math.pi / 4) * 1.25)
    assert schema.last_sum.senders == ("move_to_target", "stay_on_path")
    # window passes: empty window stops the robot (and needs no pose)
    rig.at(0.2)
    assert rig.tick(schema) is Status.RUNNING
    assert (cmds[-1].v_mps, cmds[-1].omega_radps) == (0.0, 0.0)
    assert schema.feedback_message == "no motor action in the window"


def test_interrupt_stops_until_its_sender_sends_a_common_action(rig):
    schema, cmds = make(rig, "default")
    rig.pose(0.0, 0.0, 0.0)
    send(rig, "move_to_target", 0.1, 0.0)
    send(rig, "stay_on_path", 0.0, 0.0, ActionKind.INTERRUPT)
    rig.tick(schema)
    assert (cmds[-1].v_mps, cmds[-1].omega_radps) == (0.0, 0.0)
    assert "stay_on_path" in schema.feedback_message
    rig.at(0.5)
    rig.pose(0.0, 0.0, 0.0)
    send(rig, "move_to_target", 0.1, 0.0)
    rig.tick(schema)
    assert cmds[-1].v_mps == 0.0  # still latched
    send(rig, "stay_on_path", 0.0, 0.0)
    rig.tick(schema)
    assert cmds[-1].v_mps == pytest.approx(0.1)


def test_default_split_with_curvature_feedforward_and_facing_away(rig):
    schema, cmds = make(rig, "default")
    rig.pose(0.0, 0.0, 0.0)
    send(rig, "move_to_target", 0.1, 0.0)
    rig.publish(
        path_curvature_topic(ROBOT), PathCurvature, PathCurvature("move_to_target", 5.0, 0.0)
    )
    rig.tick(schema)
    assert cmds[-1].v_mps == pytest.approx(0.1)
    assert cmds[-1].omega_radps == pytest.approx(0.1 * 5.0)
    rig.at(0.01)
    rig.pose(0.0, 0.0, math.pi)  # now facing away from the action: turn on the spot
    send(rig, "move_to_target", 0.1, 0.0)
    rig.tick(schema)
    assert cmds[-1].v_mps == pytest.approx(0.0, abs=1e-12)
    assert abs(cmds[-1].omega_radps) == pytest.approx(4.0)


def test_feedback_factor_zero_stops_and_stop_commands_zero(rig):
    schema, cmds = make(rig, "default")
    rig.pose(0.0, 0.0, 0.0)
    rig.publish(topics.feedback(ROBOT), Feedback, Feedback("wait_for_obstacle", None, 0.0, 0.0))
    send(rig, "move_to_target", 0.1, 0.0)
    rig.tick(schema)
    assert cmds[-1].v_mps == 0.0
    rig.publish(topics.feedback(ROBOT), Feedback, Feedback("wait_for_obstacle", None, 1.0, 0.0))
    rig.tick(schema)
    assert cmds[-1].v_mps == pytest.approx(0.1)
    schema.stop()
    rig.spin()
    assert schema.status is Status.INVALID and cmds[-1].v_mps == 0.0


def test_stale_pose_with_actions_is_a_fault(rig):
    schema, cmds = make(rig, "default")
    send(rig, "move_to_target", 0.1, 0.0)
    assert rig.tick(schema) is Status.RUNNING  # just started: the first fix may be on its way
    assert schema.feedback_message == "waiting for the first message on /amiro1/pose"
    assert cmds == []
    rig.at(0.49)
    send(rig, "move_to_target", 0.1, 0.0)
    assert rig.tick(schema) is Status.RUNNING
    rig.at(0.51)
    send(rig, "move_to_target", 0.1, 0.0)
    assert rig.tick(schema) is Status.FAILURE
    assert "/amiro1/pose is stale: no message yet" in schema.failure_reason
    assert cmds[-1].v_mps == 0.0


def test_a_pose_older_than_the_start_is_waited_for_as_a_missing_one(rig):
    # a goal sent again after a lost link: the last fix the process holds is from before the
    # outage; it is not yet a fault, the first fix since the start may be on its way
    rig.pose(0.0, 0.0, 0.0)
    rig.at(7.0)
    schema, cmds = make(rig, "default")
    send(rig, "move_to_target", 0.1, 0.0)
    assert rig.tick(schema) is Status.RUNNING
    assert schema.feedback_message == "waiting for the first message on /amiro1/pose"
    rig.at(7.3)
    rig.pose(0.0, 0.0, 0.0)  # it arrives: the schema drives
    send(rig, "move_to_target", 0.1, 0.0)
    assert rig.tick(schema) is Status.RUNNING and cmds[-1].v_mps > 0.0
    rig.at(8.0)  # and goes stale again: a fault as ever
    send(rig, "move_to_target", 0.1, 0.0)
    assert rig.tick(schema) is Status.FAILURE
    assert "/amiro1/pose is stale: latest is 0.7" in schema.failure_reason
