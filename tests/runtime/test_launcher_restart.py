"""``auranav launch --restart``: a node that dies is started again, with backoff and readiness.

A small fleet (the simulator and amiro1's move-robot, one robot) runs under ``auranav launch
--restart``. The simulator is killed with SIGKILL: the launcher reports it, starts it again
after the first backoff (1 s) and reports it ready once it prints ``READY``; its liveliness token
and its odometry return. The launcher's SIGTERM still stops every node, the restarted one
included. (The backoff doubling while a node keeps dying is tested on scripted processes in
``test_launcher_backoff``.)
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterator

import pytest
from fleet_harness import (
    FLEET_TEST_TIMEOUT_S,
    STARTUP_S,
    Fleet,
    fleet_client,
    running_fleet,
    wait_until_alive,
)

from auranav.bus.messages import Odometry
from auranav.bus.zenoh_liveliness import FLEET, ComponentId
from auranav.runtime.client import FleetClient

pytestmark = [pytest.mark.slow, pytest.mark.timeout(FLEET_TEST_TIMEOUT_S)]

LAUNCH = """
scenario: {scenario}
robots: 1
data_dir: data
grace_s: 10
nice: -5
machines:
  local: {{hub: {hub}}}
nodes:
  - {{kind: sim, nice: -10}}
  - {{kind: controller, robot: amiro1, schemas: [move_robot]}}
"""
SIMULATOR = ComponentId(FLEET, "simulator")


@pytest.fixture(scope="module")
def fleet(tmp_path_factory) -> Iterator[Fleet]:
    yield from running_fleet(tmp_path_factory, "restart", LAUNCH, ("--restart",))


@pytest.fixture
def client(fleet: Fleet) -> Iterator[FleetClient]:
    yield from fleet_client(fleet)


def _wait_for_output(fleet: Fleet, pattern: str, start: int) -> str:
    return fleet.launcher.wait_for_line(pattern, STARTUP_S, start=start)


def test_a_killed_node_is_restarted_with_backoff_and_counts_once_ready(
    fleet: Fleet, client: FleetClient
) -> None:
    wait_until_alive(client, SIMULATOR)
    stamps: list[float] = []
    client.bus.subscribe("/amiro1/odom", Odometry, lambda m: stamps.append(m.stamp_s))
    for restart, backoff_s in ((1, 1.0),):
        mark = len(fleet.launcher.output)
        old_pid = fleet.launched_pid("sim")
        back_after = (fleet.kill("sim") + backoff_s) * fleet.speed  # bus time, restarted
        _wait_for_output(fleet, r"node sim ended with code -9", mark)
        _wait_for_output(fleet, rf"node sim: restart in {backoff_s:g} s", mark)
        _wait_for_output(fleet, rf"restarting sim \(restart {restart}\)", mark)
        _wait_for_output(fleet, rf"node sim ready again \(restart {restart}\)", mark)
        assert fleet.launched_pid("sim") != old_pid
        wait_until_alive(client, SIMULATOR)
        # the new simulator drives the robot's topics again
        assert client.executor.run_until_done(
            lambda after=back_after: any(t > after for t in stamps), timeout_s=STARTUP_S
        ), "no odometry from the restarted simulator"


def test_sigterm_stops_every_node_restarted_ones_too(fleet: Fleet) -> None:
    pids = {spec.node_name: fleet.launched_pid(spec.node_name) for _, spec in fleet.launch.nodes}
    assert fleet.launcher.stop(grace_s=30) == 0
    for pid in pids.values():
        with pytest.raises(ProcessLookupError):
            os.kill(pid, 0)
    text = "\n".join(fleet.launcher.output)
    assert len(re.findall(r"node \S+ stopped \(code", text)) == len(pids), text[-2000:]
