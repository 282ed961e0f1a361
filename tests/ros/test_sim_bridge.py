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
    check_cancelled_order,
    check_leg_to_gateway,
    check_probe_report,
    json_line,
    published_types,
    requires_ros,
    ros_node,
    rosservice_list,
    rostopic,
)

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
    check_probe_report(report)


def test_simple_action_client_runs_move_to_target(ros_master: RosMaster, tmp_path: Path) -> None:
    # amiro1 stands on Stock 1 (tag 1000); the first leg towards Stock 2 (2000) leaves the
    # spur to its gateway, 1002: move_to_target succeeds there with ASCEND
    bridge = bridge_process(ros_master, tmp_path, "--robots", "1", "--speed", "2")
    try:
        client = ros_node(ros_master, tmp_path, "schema_client.py", ROBOT, "1000", "2000", "240")
        report = json_line(client, timeout_s=300)
    finally:
        bridge.stop()
    check_leg_to_gateway(report)


def test_an_order_is_cancelled_over_ros(ros_master: RosMaster, tmp_path: Path) -> None:
    # amiro1 stands on Stock 1; its order to Stock 2 is cancelled once it runs
    bridge = bridge_process(ros_master, tmp_path, "--robots", "1", "--speed", "2")
    try:
        client = ros_node(ros_master, tmp_path, "order_cancel.py", ROBOT, "Stock 2", "240")
        report = json_line(client, timeout_s=300)
    finally:
        bridge.stop()
    check_cancelled_order(report)
