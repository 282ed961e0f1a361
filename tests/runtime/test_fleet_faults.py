"""The runtime across processes: launch, order, kill -9 of motor-schema processes, recovery.

One fleet (simulator, planner, amiro1's move-robot alone in one process and its other four
schemas in another) is launched once for the module with ``auranav launch`` on a random
loopback port, and stopped (SIGTERM, then SIGKILL) by the fixture whatever happens.
"""

from __future__ import annotations

import os
import signal
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from auranav.bus.messages import Odometry
from auranav.bus.zenoh_config import ZenohSettings, free_loopback_endpoint
from auranav.bus.zenoh_liveliness import ComponentId
from auranav.planning.messages import OrderStatus
from auranav.runtime.client import FleetClient
from auranav.runtime.launch_file import load_launch_file
from auranav.runtime.launcher import node_command
from auranav.runtime.nodes import REALTIME_SCENARIO
from auranav.runtime.processes import ManagedProcess, auranav_command

ROBOT = "amiro1"
OTHERS = "amiro1_schemas"
LAUNCH = """
scenario: {scenario}
robots: 1
data_dir: data
grace_s: 3
machines:
  local: {{hub: {hub}}}
nodes:
  - {{kind: sim}}
  - {{kind: planner}}
  - {{kind: controller, robot: amiro1, schemas: [move_robot]}}
  - {{kind: controller, robot: amiro1, name: amiro1_schemas,
      schemas: [wait_for_obstacle, avoid_obstacle, move_to_target, stay_on_path]}}
"""


class Fleet:
    def __init__(self, directory: Path, hub: str) -> None:
        self.directory = directory
        self.hub = hub
        self.file = directory / "fleet.yaml"
        self.file.write_text(LAUNCH.format(hub=hub, scenario=REALTIME_SCENARIO))
        self.launch = load_launch_file(self.file)
        self.launcher = ManagedProcess(
            "launcher",
            [
                sys.executable,
                "-m",
                "auranav.cli",
                "launch",
                str(self.file),
                "--log-dir",
                str(directory / "logs"),
            ],
        )
        self.extra: list[ManagedProcess] = []

    def spec(self, name: str):  # type: ignore[no-untyped-def]
        return next(s for _, s in self.launch.nodes if s.node_name == name)

    def log(self, name: str) -> str:
        return (self.directory / "logs" / f"{name}.log").read_text()

    def pid_of(self, name: str) -> int:
        for line in self.launcher.output:
            if line.startswith(f"[{name}] READY {name} pid "):
                return int(line.split()[-1])
        raise AssertionError(f"no pid line of {name}")


@pytest.fixture(scope="module")
def fleet(tmp_path_factory) -> Iterator[Fleet]:
    directory = tmp_path_factory.mktemp("fleet")
    fleet = Fleet(directory, free_loopback_endpoint())
    try:
        fleet.launcher.start()
        fleet.launcher.wait_for_line("fleet up", timeout_s=90)
        yield fleet
    finally:
        for extra in fleet.extra:
            extra.kill()
        fleet.launcher.stop(grace_s=10)


@pytest.fixture
def client(fleet: Fleet) -> Iterator[FleetClient]:
    client = FleetClient(ZenohSettings(hub=fleet.hub), name="test_client")
    try:
        yield client
    finally:
        client.close()


def _speed_watch(client: FleetClient):  # type: ignore[no-untyped-def]
    samples: list[tuple[float, float]] = []
    client.bus.subscribe(
        f"/{ROBOT}/odom", Odometry, lambda m: samples.append((time.monotonic(), abs(m.v_mps)))
    )
    return samples


def _moving(client: FleetClient, samples, timeout_s: float) -> bool:  # type: ignore[no-untyped-def]
    start = len(samples)
    return client.executor.run_until_done(
        lambda: any(v > 0.02 for _, v in samples[start:]), timeout_s=timeout_s
    )


def _stopped_after(samples, t0: float) -> float:  # type: ignore[no-untyped-def]
    """Return how long after t0 the odometry speed fell below 1 cm/s (a tenth of cruising)."""
    after = [(t, v) for t, v in samples if t >= t0]
    for index, (t, _) in enumerate(after):
        if all(v < 0.01 for _, v in after[index:]):
            return t - t0
    return float("inf")


@pytest.mark.timeout(120)
def test_fleet_up_order_runs_and_status(fleet: Fleet, client: FleetClient) -> None:
    components = client.components()
    for name in ("move_robot", "stay_on_path", "move_to_target", "plan_sequencer"):
        assert ComponentId(ROBOT, name) in components
    samples = _speed_watch(client)
    report = client.submit(ROBOT, "Assembly 2")
    assert report.order_id == 1 and report.status in (OrderStatus.QUEUED, OrderStatus.RUNNING)
    assert _moving(client, samples, timeout_s=20), "the robot never moved"
    assert client.status(1).status is OrderStatus.RUNNING
    states = client.plan_states([ROBOT])
    assert states[ROBOT].state.startswith("navigate")


@pytest.mark.timeout(120)
def test_kill_9_of_a_motor_schema_process_stops_the_robot_and_it_resumes(
    fleet: Fleet, client: FleetClient
) -> None:
    samples = _speed_watch(client)
    assert _moving(client, samples, timeout_s=20)
    killed_at = _kill(fleet, OTHERS)
    client.executor.run_for(1.5)
    stop_s = _stopped_after(samples, killed_at)
    print(f"motor schemas killed: robot below 1 cm/s after {stop_s:.3f} s")
    assert stop_s < 0.5
    planner_log = fleet.log("planner")
    assert "motor schema stay_on_path died" in planner_log
    assert "robot interrupted until it returns" in planner_log
    # the process comes back: the robot drives again
    _restart(fleet, OTHERS)
    assert _moving(client, samples, timeout_s=20), "the robot did not resume"
    assert "motor schema stay_on_path is back: 1 goal(s) sent again" in fleet.log("planner")
    assert client.status(1).status is OrderStatus.RUNNING  # the same order goes on


def fleet_children(fleet: Fleet) -> list[str]:
    return [spec.node_name for _, spec in fleet.launch.nodes]


def _kill(fleet: Fleet, name: str) -> float:
    pid = fleet.pid_of(name)
    for extra in fleet.extra:  # a restarted node: its own pid
        if extra.alive() and extra.name == name:
            pid = extra.pid or pid
    os.kill(pid, signal.SIGKILL)
    return time.monotonic()


def _restart(fleet: Fleet, name: str) -> ManagedProcess:
    # niced: the start-up burst (imports, route graph) must not starve the running fleet's
    # real-time processes on a small shared machine
    again = ManagedProcess(name, ["nice", "-n", "15", *node_command(fleet.spec(name), fleet.hub)])
    fleet.extra.append(again)
    again.start()
    again.wait_for_line("^READY ", 60)
    return again


@pytest.mark.timeout(120)
def test_kill_9_of_move_robot_the_watchdog_stops_the_robot(fleet: Fleet, client) -> None:
    samples = _speed_watch(client)
    assert _moving(client, samples, timeout_s=20)
    killed_at = _kill(fleet, "amiro1_move_robot")
    client.executor.run_for(1.5)
    stop_s = _stopped_after(samples, killed_at)
    print(f"move-robot killed: robot below 1 cm/s after {stop_s:.3f} s")
    assert stop_s < 0.5  # drive-command watchdog (0.3 s) plus the motors' lag
    assert "motor schema move_robot died" in fleet.log("planner")
    _restart(fleet, "amiro1_move_robot")
    assert _moving(client, samples, timeout_s=20), "the robot did not resume"
    assert client.status(1).status is OrderStatus.RUNNING


@pytest.mark.timeout(120)
def test_a_client_that_disconnects_mid_order_changes_nothing(fleet: Fleet, client) -> None:
    follower = ManagedProcess(
        "order",
        ["nice", "-n", "15", *auranav_command("order", ROBOT, "Testing", "--hub", fleet.hub)],
    )
    fleet.extra.append(follower)
    follower.start()
    line = follower.wait_for_line(r"^order \d+ amiro1 -> Testing: queued", 30)
    order_id = int(line.split()[1])
    follower.kill()  # mid-order, no goodbye
    samples = _speed_watch(client)
    client.executor.run_for(1.0)
    assert client.status(order_id).status is OrderStatus.QUEUED  # still there, behind order 1
    assert client.status(1).status is OrderStatus.RUNNING
    assert _moving(client, samples, timeout_s=10)


@pytest.mark.timeout(120)
def test_orders_survive_a_planner_restart_and_none_runs_twice(fleet: Fleet, client) -> None:
    before = client.orders()
    assert [o.order_id for o in before] == list(range(1, len(before) + 1))
    assert before[0].status is OrderStatus.RUNNING and len(before) >= 2
    _kill(fleet, "planner")
    client.executor.run_for(0.5)
    assert ComponentId("_fleet", "mission_planner") not in client.components()
    _restart(fleet, "planner")
    after = client.orders()
    assert [o.order_id for o in after] == [o.order_id for o in before]  # none lost, none new
    assert [(o.robot, o.station) for o in after] == [(o.robot, o.station) for o in before]
    assert after[0].status is OrderStatus.FAILED  # was running: never started again
    assert "restart of the mission planner" in after[0].reason
    assert after[0].started_s == before[0].started_s
    for old, new in zip(before[1:], after[1:], strict=True):
        assert new.submitted_s == old.submitted_s
        assert new.started_s < 0 or new.status is not OrderStatus.QUEUED
    fresh = client.submit(ROBOT, "Stock 2")
    assert fresh.order_id == len(before) + 1  # ids never reused


@pytest.mark.timeout(60)
def test_launcher_stops_every_node_on_sigterm(fleet: Fleet) -> None:
    assert fleet.launcher.stop(grace_s=15) == 0
    stopped = [line for line in fleet.launcher.output if "stopped (code" in line]
    assert len(stopped) == len(fleet.launch.nodes), fleet.launcher.output[-10:]
    assert "stopped (code 0)" in next(line for line in stopped if "node sim " in line)
    for name in fleet_children(fleet):  # every pid the launcher started is gone
        with pytest.raises(ProcessLookupError):
            os.kill(fleet.pid_of(name), 0)
