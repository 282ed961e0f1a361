"""Mode sim: the simulated fleet in ROS, checked with rostopic and plain rospy nodes.

A roscore of the test's own on a free loopback port, ``auranav ros bridge`` with an in-process
fleet paced at 2x the wall clock, and rospy nodes under Debian's Python. Rates are counted on
ROS time, which is the fleet's ``/clock``: they do not depend on how loaded the machine is.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from ros_harness import (
    ROBOT,
    TOPIC_TYPES,
    RosMaster,
    bridge_process,
    json_line,
    published_types,
    requires_ros,
    ros_node,
    rosservice_list,
    rostopic,
)

from auranav.sim.config import SimConfig

pytestmark = [pytest.mark.slow, requires_ros]


def test_topics_types_rates_and_frames(ros_master: RosMaster, tmp_path: Path) -> None:
    bridge = bridge_process(ros_master, tmp_path, "--robots", "1", "--speed", "2")
    try:
        published = published_types(rostopic(ros_master, "list", "-v"))
        for topic, kind in TOPIC_TYPES.items():
            assert published.get(topic) == kind, (topic, published.get(topic))
        assert {"/mission/submit", "/mission/status", "/mission/cancel"} <= rosservice_list(
            ros_master
        )
        probe = ros_node(ros_master, tmp_path, "topic_probe.py", ROBOT, "1.0", "10.0")
        report = json_line(probe, timeout_s=240)
    finally:
        bridge.stop()
    rates = SimConfig().rates
    expected = {
        f"/{ROBOT}/odom": rates.odom_hz,
        f"/{ROBOT}/pose": rates.tracking_hz,
        f"/{ROBOT}/proximity_ring/values": rates.ring_hz,
        f"/{ROBOT}/proximity_floor/values": rates.floor_publish_hz,
        f"/{ROBOT}/rfid_tag_list": rates.rfid_hz,
        "/tf": rates.odom_hz,
    }
    for topic, hz in expected.items():
        measured = report["rates_hz"][topic]
        assert abs(measured - hz) <= 0.1 * hz, f"{topic}: {measured:.2f} Hz, expected {hz} Hz"
    assert report["odom_frames"] == [f"{ROBOT}/odom", f"{ROBOT}/base_link"]
    assert report["tf_frames"] == [f"{ROBOT}/odom", f"{ROBOT}/base_link"]
    assert report["pose_frame"] == "map"
    assert report["ring_len"] == 8 and report["floor_len"] == 4


def test_simple_action_client_runs_move_to_target(ros_master: RosMaster, tmp_path: Path) -> None:
    # amiro1 stands on Stock 1 (tag 1000); the first leg towards Stock 2 (2000) leaves the
    # spur to its gateway, 1002: move_to_target succeeds there with ASCEND
    bridge = bridge_process(ros_master, tmp_path, "--robots", "1", "--speed", "2")
    try:
        client = ros_node(ros_master, tmp_path, "schema_client.py", ROBOT, "1000", "2000", "240")
        report = json_line(client, timeout_s=300)
    finally:
        bridge.stop()
    assert report["state_code"] == 3, report  # actionlib_msgs/GoalStatus.SUCCEEDED
    assert report["success"] is True
    assert report["event"] == "ascend" and report["tag_id"] == 1002, report
    assert report["next_leg_key"], report


def test_an_order_is_cancelled_over_ros(ros_master: RosMaster, tmp_path: Path) -> None:
    # amiro1 stands on Stock 1; its order to Stock 2 is cancelled once it runs
    bridge = bridge_process(ros_master, tmp_path, "--robots", "1", "--speed", "2")
    try:
        client = ros_node(ros_master, tmp_path, "order_cancel.py", ROBOT, "Stock 2", "240")
        report = json_line(client, timeout_s=300)
    finally:
        bridge.stop()
    assert report["before"] == "running", report
    assert report["cancelled"] == "cancelled" and "test" in report["reason"], report
    assert report["again"] == "cancelled" and report["final"] == "cancelled", report
    assert "9999" in report["unknown"], report
