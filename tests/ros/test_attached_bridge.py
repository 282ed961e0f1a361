"""The bridge as a process between zenoh and a ROS master: attached to an ``auranav launch`` fleet.

``auranav launch`` runs a small fleet over zenoh on a free loopback port (the runtime tests'
harness and scenario, one robot: the simulator, the planner, amiro1's schema controller, each a
process of its own); a roscore of the test's own runs on another free loopback port, and
``auranav ros bridge --attach --hub ...`` joins the fleet as one more zenoh member. Everything
the ROS side sees comes through zenoh: the topics (types; rates counted against the fleet's
clock, which the bridge publishes on ``/clock``), amiro1's motor schemas (a rospy
SimpleActionClient runs ``/amiro1/call_move_to_target`` to success on the controller process)
and the mission planner's services (an order submitted, cancelled, queried). Mode robot: a
fleet of amiro1's controller and the planner, no simulator; the robot is a rospy node
(``nodes/robot_node.py``) and the attached bridge carries its sensors onto zenoh and the
controller's drive commands back to ROS, through a whole order submitted over ROS.

Robust on a loaded machine: the fleet and the bridge run at raised priority (the harness's
niceness; the tests run as root), every wait is long and ends as soon as its event comes, and
rates are counted on message stamps (the fleet's clock), so a slow scheduler does not change
them.
"""

from __future__ import annotations

import sys
from collections.abc import Iterator
from pathlib import Path

import pytest
from ros_harness import (
    ROBOT,
    START_TIMEOUT_S,
    TOPIC_TYPES,
    RosMaster,
    check_cancelled_order,
    check_leg_to_gateway,
    check_probe_report,
    json_line,
    published_types,
    requires_ros,
    ros_node,
    rosservice_list,
    rostopic,
    running_master,
)

sys.path.insert(0, str(Path(__file__).parents[1] / "runtime"))
from fleet_harness import SCENARIO, STARTUP_S, Fleet  # noqa: E402

from auranav.bus.zenoh_config import free_loopback_endpoint  # noqa: E402
from auranav.runtime.processes import ManagedProcess, auranav_command  # noqa: E402

pytestmark = [pytest.mark.slow, requires_ros, pytest.mark.timeout(600)]

FLEET_OF_ONE = """
scenario: {scenario}
robots: 1
speed: 1.0
data_dir: data
grace_s: 10
parking: false
nice: -5
machines:
  local: {{hub: {hub}}}
nodes:
  - {{kind: planner}}
  - {{kind: controller, robot: all}}
"""
"""amiro1 alone (on Stock 1): the planner and its schema controller, at real time. Parking
off: the ROS client drives amiro1 itself (move_to_target out of Stock 1's spur), and a
planner that parks robots without orders sends it off the spur too, preempting the client's
goal (seen in the landing CI run of 3fa9586: 'preempted by goal planner/90')."""
LAUNCH = FLEET_OF_ONE + "  - {{kind: sim, nice: -10}}\n"
"""Mode sim: the fleet of one with its simulator."""
ROBOT_LAUNCH = FLEET_OF_ONE
"""Mode robot: no simulator: the robot lives in ROS and the bridge publishes its sensors on
zenoh for the controller and the planner (its plan sequencer)."""
BRIDGE_NICE = -5
"""The bridge's niceness: the fleet's (a starved bridge delays every ROS message)."""
CLIENT_TIMEOUT_S = 240.0
"""Longest wall time of one ROS client's task (about 10 s on an idle machine)."""


@pytest.fixture(scope="module")
def master(tmp_path_factory: pytest.TempPathFactory) -> Iterator[RosMaster]:
    with running_master(tmp_path_factory.mktemp("attached_ros")) as ros_master:
        yield ros_master


@pytest.fixture(scope="module")
def fleet(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Fleet]:
    fleet = Fleet(tmp_path_factory.mktemp("attached"), free_loopback_endpoint(), LAUNCH)
    try:
        yield fleet
    finally:
        fleet.close()


def start_attached(fleet: Fleet, master: RosMaster, *mode: str) -> ManagedProcess:
    """Start the launcher and, once its hub is up, the bridge attached to it; wait for both.

    The bridge starts beside the fleet's nodes (in mode robot the planner and the controller
    are READY only once the bridge feeds them).
    """
    fleet.launcher.start()
    fleet.launcher.wait_for_line("hub on ", STARTUP_S)
    process = master.start_process(
        "bridge",
        auranav_command(
            *("ros", "bridge", *mode, "--attach", "--hub", fleet.hub),
            *("--scenario", str(SCENARIO), "--robots", "1"),
        ),
        fleet.directory,
        nice=BRIDGE_NICE,
    )
    fleet.launcher.wait_for_line("fleet up", STARTUP_S)
    process.wait_for_line(r"^READY ros_bridge", START_TIMEOUT_S)
    return process


@pytest.fixture(scope="module")
def bridge(fleet: Fleet, master: RosMaster) -> ManagedProcess:
    return start_attached(fleet, master)


def test_topics_types_and_rates_on_the_fleet_clock(
    fleet: Fleet, master: RosMaster, bridge: ManagedProcess
) -> None:
    published = published_types(rostopic(master, "list", "-v"))
    for topic, kind in TOPIC_TYPES.items():
        assert published.get(topic) == kind, (topic, published.get(topic))
    assert {"/mission/submit", "/mission/status", "/mission/cancel"} <= rosservice_list(master)
    probe = ros_node(master, fleet.directory, "topic_probe.py", ROBOT, "1.0", "10.0")
    report = json_line(probe, timeout_s=CLIENT_TIMEOUT_S)
    check_probe_report(report)


def test_simple_action_client_runs_move_to_target_through_zenoh(
    fleet: Fleet, master: RosMaster, bridge: ManagedProcess
) -> None:
    # amiro1 stands on Stock 1 (tag 1000); the leg towards Stock 2 (2000) leaves the spur at
    # its gateway, 1002: the controller process's move_to_target succeeds there with ASCEND
    client = ros_node(
        master, fleet.directory, "schema_client.py", ROBOT, "1000", "2000", str(CLIENT_TIMEOUT_S)
    )
    report = json_line(client, timeout_s=CLIENT_TIMEOUT_S + 60)
    check_leg_to_gateway(report)


def test_mission_services_reach_the_fleet_planner(
    fleet: Fleet, master: RosMaster, bridge: ManagedProcess
) -> None:
    # wherever amiro1 stands now, its order to Stock 2 runs (the planner locates it by its
    # live pose) and is cancelled while it runs
    client = ros_node(
        master, fleet.directory, "order_cancel.py", ROBOT, "Stock 2", str(CLIENT_TIMEOUT_S)
    )
    report = json_line(client, timeout_s=CLIENT_TIMEOUT_S + 60)
    check_cancelled_order(report)
    assert f"{ROBOT} -> Stock 2: cancelled test" in fleet.log("planner")  # over zenoh


def test_mode_robot_attached_drives_a_ros_robot_through_an_order(
    tmp_path_factory: pytest.TempPathFactory,
) -> None:
    directory = tmp_path_factory.mktemp("attached_robot")
    with running_master(directory / "ros") as ros_master:
        robot = ros_master.start_process(
            "robot_node",
            [sys.executable, str(Path(__file__).parent / "nodes" / "robot_node.py")]
            + [str(SCENARIO), ROBOT],
            directory,
        )
        robot.wait_for_line("^READY robot_node", START_TIMEOUT_S)
        fleet = Fleet(directory, free_loopback_endpoint(), ROBOT_LAUNCH)
        try:
            start_attached(fleet, ros_master, "--mode", "robot")
            client = ros_node(
                ros_master, directory, "order_client.py", ROBOT, "Stock 2", str(CLIENT_TIMEOUT_S)
            )
            done = json_line(client, CLIENT_TIMEOUT_S + 60)
            assert done["status"] == "succeeded", done
            assert done["target_tag"] == 2000
            assert any(line == "TAG 2000" for line in robot.output), "the robot never read 2000"
            assert "amiro1: re-localised at" in fleet.log("planner")  # its pose came over zenoh
        finally:
            fleet.close()
