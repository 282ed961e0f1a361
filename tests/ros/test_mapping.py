"""The bus <-> ROS message mapping, converted once at the edge (needs Debian's ROS messages)."""

from __future__ import annotations

import math

import pytest
from ros_harness import requires_ros

from auranav.bus.messages import (
    DriveCommand,
    FloorValues,
    Odometry,
    Pose2D,
    PoseFix,
    RfidReading,
    RingValues,
)
from auranav.errors import InputError
from auranav.ros.mapping import TimeMap, quaternion_to_yaw, yaw_to_quaternion

pytestmark = requires_ros


@pytest.fixture(scope="module")
def mapping():
    from auranav.ros.mapping import RosMapping
    from auranav.ros.ros_modules import load_ros_modules

    return RosMapping(load_ros_modules(), TimeMap(0.0))


@pytest.mark.parametrize("yaw", [0.0, 0.3, -1.2, math.pi - 1e-9, 3.0])
def test_yaw_survives_the_quaternion(yaw: float) -> None:
    x, y, z, w = yaw_to_quaternion(yaw)
    assert (x, y) == (0.0, 0.0) and math.isclose(z * z + w * w, 1.0)
    assert math.isclose(quaternion_to_yaw(x, y, z, w), yaw, abs_tol=1e-9)


def test_odometry_becomes_odometry_and_tf_in_the_robots_frames(mapping) -> None:
    odom = Odometry(Pose2D(1.25, 2.5, 0.75), 0.1, -0.2, 12.345)
    (topic, ros_odom), (tf_topic, tf) = mapping.to_ros("/amiro2/odom", odom)
    assert topic == "/amiro2/odom" and tf_topic == "/tf"
    assert ros_odom.header.frame_id == "amiro2/odom"
    assert ros_odom.child_frame_id == "amiro2/base_link"
    assert math.isclose(ros_odom.header.stamp.to_sec(), 12.345, abs_tol=1e-6)
    assert ros_odom.pose.pose.position.x == 1.25 and ros_odom.pose.pose.position.y == 2.5
    assert ros_odom.twist.twist.linear.x == 0.1 and ros_odom.twist.twist.angular.z == -0.2
    transform = tf.transforms[0]
    assert (transform.header.frame_id, transform.child_frame_id) == (
        "amiro2/odom",
        "amiro2/base_link",
    )
    back = mapping.bus_odometry(ros_odom, 12.345)
    assert math.isclose(back.pose.theta_rad, 0.75) and back.v_mps == 0.1


def test_sensors_and_pose_round_trip(mapping) -> None:
    ring = RingValues((1, 2, 3, 4, 5, 6, 7, 65535), 1.0)
    floor = FloorValues((5000, 30000, 31000, 4000), 1.0)
    rfid = RfidReading((1002, 2001), 1.0)
    fix = PoseFix(Pose2D(0.5, 0.25, -2.0), 3.0)
    [(_, ros_ring)] = mapping.to_ros("/amiro1/proximity_ring/values", ring)
    [(_, ros_floor)] = mapping.to_ros("/amiro1/proximity_floor/values", floor)
    [(_, ros_rfid)] = mapping.to_ros("/amiro1/rfid_tag_list", rfid)
    [(_, ros_pose)] = mapping.to_ros("/amiro1/pose", fix)
    assert mapping.readings(ros_ring, RingValues, 1.0, "ring") == ring
    assert mapping.readings(ros_floor, FloorValues, 1.0, "floor") == floor
    assert mapping.rfid_reading(ros_rfid, 1.0) == rfid
    assert ros_pose.header.frame_id == "map"
    back = mapping.bus_pose_fix(ros_pose, 3.0)
    assert math.isclose(back.pose.theta_rad, -2.0) and back.pose.x_m == 0.5


def test_twist_and_drive_command(mapping) -> None:
    [(_, twist)] = mapping.to_ros("/amiro1/cmd_vel", DriveCommand(0.08, 0.5, 2.0))
    assert twist.linear.x == 0.08 and twist.angular.z == 0.5
    assert mapping.drive_command(twist, 4.0) == DriveCommand(0.08, 0.5, 4.0)


def test_bad_ros_input_is_one_clear_error(mapping) -> None:
    ros = mapping.ros
    with pytest.raises(InputError, match="expected 8 readings, got 3"):
        mapping.readings(ros.std_msgs.UInt16MultiArray(data=[1, 2, 3]), RingValues, 0.0, "/a/ring")
    pose = ros.geometry_msgs.PoseStamped()
    pose.header.frame_id = "amiro1/odom"
    pose.pose.orientation.w = 1.0
    with pytest.raises(InputError, match="must be in frame 'map', got 'amiro1/odom'"):
        mapping.bus_pose_fix(pose, 0.0)


def test_leg_goal_and_results(mapping) -> None:
    from auranav.schemas.messages import LegGoal, SchemaResult
    from auranav.services.beacon_messages import Waypoint

    msgs = mapping.ros.auranav_msgs
    assert mapping.leg_goal(msgs.LegSchemaGoal(1000, 2000, -1)) == LegGoal(1000, 2000, None)
    assert mapping.leg_goal(msgs.LegSchemaGoal(1000, 2000, 1002)) == LegGoal(1000, 2000, 1002)
    result = mapping.schema_result(
        SchemaResult("move_to_target", True, "", Waypoint.ASCEND, 1002, "leg/x"),
        msgs.LegSchemaResult,
    )
    assert (result.event, result.tag_id, result.next_leg_key) == ("ascend", 1002, "leg/x")
    empty = mapping.schema_result(SchemaResult("move_robot", False, "why"), msgs.SchemaResult)
    assert (empty.success, empty.reason, empty.tag_id, empty.event) == (False, "why", -1, "")


def test_plan_state_and_order_report_keep_every_field(mapping) -> None:
    from auranav.planning.messages import OrderReport, OrderStatus, PlanState

    state = PlanState("amiro1", "driving", 1, 3, "transit", 1002, 2003, 2000, "", "", 4.5, "k")
    [(topic, ros_state)] = mapping.to_ros("/amiro1/plan_state", state)
    assert topic == "/amiro1/plan_state"
    assert (ros_state.robot, ros_state.leg_index, ros_state.leg_count) == ("amiro1", 1, 3)
    assert (ros_state.start_tag, ros_state.end_tag, ros_state.target_tag) == (1002, 2003, 2000)
    assert (ros_state.leg_kind, ros_state.stamp_s) == ("transit", 4.5)
    report = OrderReport(7, "amiro2", "Stock 2", 2000, OrderStatus.FAILED, "stale", 1.0, 2.0, 9.5)
    ros_report = mapping.order_report(report)
    assert (ros_report.order_id, ros_report.robot, ros_report.station) == (7, "amiro2", "Stock 2")
    assert (ros_report.status, ros_report.reason) == ("failed", "stale")
    assert (ros_report.submitted_s, ros_report.started_s, ros_report.ended_s) == (1.0, 2.0, 9.5)
