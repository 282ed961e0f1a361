"""Mode robot: auranav drives a robot that lives in ROS through whole orders.

The robot is a rospy node of its own (``nodes/robot_node.py``: auranav's AMiRo model integrates
the Twist and produces odometry, ring, floor, RFID and a map pose, on the wall clock); orders go
in through ROS's ``/mission/submit``. The scenario allows 3 s of sensor age (the tests share two
cores with other work); a stale input is still a fault.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from ros_harness import RosMaster, bridge_process, json_line, requires_ros, ros_node

from auranav.runtime.processes import ManagedProcess

pytestmark = [pytest.mark.slow, requires_ros]

SCENARIO = str(Path(__file__).parent / "robot_scenario.yaml")
ROBOT = "amiro1"  # stands on Stock 1
ORDER_TIMEOUT_S = 240.0


def robot_node(master: RosMaster, directory: Path, *flags: str) -> ManagedProcess:
    """The ROS robot, under auranav's interpreter (it needs the sensor models)."""
    import sys

    process = master.start_process(
        "robot_node",
        [sys.executable, str(Path(__file__).parent / "nodes" / "robot_node.py"), SCENARIO, ROBOT]
        + list(flags),
        directory,
    )
    process.wait_for_line("^READY robot_node", 180)
    return process


def order(master: RosMaster, directory: Path, station: str, *flags: str) -> dict:
    client = ros_node(master, directory, "order_client.py", ROBOT, station, "240", *flags)
    try:
        return json_line(client, ORDER_TIMEOUT_S + 60)
    finally:
        client.stop()


def start_bridge(master: RosMaster, directory: Path, *flags: str) -> ManagedProcess:
    bridge = bridge_process(
        master, directory, "--mode", "robot", "--scenario", SCENARIO, "--robots", ROBOT, *flags
    )
    bridge.wait_for_line(f"{ROBOT} localised at tag 1000", 120)
    return bridge


def test_an_order_through_ros_and_sigterm_sends_a_zero_twist(
    ros_master: RosMaster, tmp_path: Path
) -> None:
    robot = robot_node(ros_master, tmp_path)
    bridge = start_bridge(ros_master, tmp_path)
    try:
        done = order(ros_master, tmp_path, "Stock 2")
        assert done["status"] == "succeeded", done
        assert done["target_tag"] == 2000
        assert any(line == "TAG 2000" for line in robot.output), "the robot never read 2000"
        running = order(ros_master, tmp_path, "Testing", "--until-running")
        assert running["status"] == "running", running
        robot.wait_for_line("^TAG ", 60, start=len(robot.output))  # moving along the line
        mark = len(robot.output)
        bridge.terminate()
        assert bridge.wait(60) == 0
        zero = robot.wait_for_line("^ZERO_TWIST", 30, start=mark)
        assert zero
        assert any("zero Twist sent (bridge stopping)" in line for line in bridge.output)
    finally:
        bridge.stop()
        robot.stop()


def test_without_rfid_pose_from_tf_and_a_dead_robot_fails_its_order_as_stale(
    ros_master: RosMaster, tmp_path: Path
) -> None:
    # no RFID reader: legs switch by the map pose; that pose comes from tf (map -> base_link)
    robot = robot_node(ros_master, tmp_path, "--no-rfid", "--pose-tf")
    bridge = start_bridge(ros_master, tmp_path, "--no-rfid", "--pose-source", "tf")
    try:
        done = order(ros_master, tmp_path, "Stock 2")
        assert done["status"] == "succeeded", done  # legs switched by the map pose
        assert not any(line.startswith("TAG ") for line in robot.output)
        running = order(ros_master, tmp_path, "Testing", "--until-running")
        assert running["status"] == "running", running
        robot.kill()
        status = ros_node(ros_master, tmp_path, "order_status.py", str(running["order_id"]), "120")
        report = json_line(status, 180)
        assert report["status"] == "failed", report
        assert "is stale" in report["reason"], report  # the tf pose stopped with the robot
    finally:
        bridge.stop()
        robot.stop()
