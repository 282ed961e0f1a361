"""The runtime across processes: launch, order, kill -9 of motor-schema processes, recovery.

One fleet (simulator, planner, amiro1's move-robot alone in one process and its other four
schemas in another) is launched once for the module with ``auranav launch`` on a random
loopback port, and stopped (SIGTERM, then SIGKILL) by the fixture whatever happens. See
``fleet_harness`` for what keeps it reliable on a loaded machine (priorities, sensor-age
limits, stop times measured on the simulator's stamps).
"""

from __future__ import annotations

import os
from collections.abc import Iterator

import pytest
from fleet_harness import Fleet, SpeedWatch, fleet_client, restart_planner, running_fleet

from auranav.bus.zenoh_liveliness import ComponentId
from auranav.planning.messages import OrderStatus
from auranav.runtime.client import FleetClient

pytestmark = pytest.mark.slow  # whole fleet runs: deselect with -m 'not slow'

ROBOT = "amiro1"
OTHERS = "amiro1_schemas"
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
  - {{kind: planner}}
  - {{kind: controller, robot: amiro1, schemas: [move_robot]}}
  - {{kind: controller, robot: amiro1, name: amiro1_schemas,
      schemas: [wait_for_obstacle, avoid_obstacle, move_to_target, stay_on_path]}}
"""
CRUISING_MPS = 0.06
"""A kill comes once the robot drives at least this fast (the default preset cruises at 0.1)."""
STOP_WITHIN_S = 0.5
"""The issue's bar: a robot whose motor-schema process dies stops within this long."""


@pytest.fixture(scope="module")
def fleet(tmp_path_factory) -> Iterator[Fleet]:
    yield from running_fleet(tmp_path_factory, "fleet", LAUNCH)


@pytest.fixture
def client(fleet: Fleet) -> Iterator[FleetClient]:
    yield from fleet_client(fleet)


@pytest.mark.timeout(120)
def test_fleet_up_order_runs_and_status(fleet: Fleet, client: FleetClient) -> None:
    components = client.components()
    for name in ("move_robot", "stay_on_path", "move_to_target", "plan_sequencer"):
        assert ComponentId(ROBOT, name) in components
    watch = SpeedWatch(client, ROBOT, fleet.speed)
    report = client.submit(ROBOT, "Assembly 2")
    assert report.order_id == 1 and report.status in (OrderStatus.QUEUED, OrderStatus.RUNNING)
    assert watch.moving(timeout_s=20), "the robot never moved"
    assert client.status(1).status is OrderStatus.RUNNING
    states = client.plan_states([ROBOT])
    assert states[ROBOT].state.startswith("navigate")


@pytest.mark.timeout(120)
def test_kill_9_of_a_motor_schema_process_stops_the_robot_and_it_resumes(
    fleet: Fleet, client: FleetClient
) -> None:
    watch = SpeedWatch(client, ROBOT, fleet.speed)
    assert watch.moving(timeout_s=20, faster_than_mps=CRUISING_MPS)  # not just starting
    killed_at = fleet.kill(OTHERS)
    stop_s = watch.stopped_after(killed_at)
    print(f"motor schemas killed: robot below 1 cm/s after {stop_s:.3f} s")
    assert stop_s < STOP_WITHIN_S
    planner_log = fleet.log("planner")
    assert "motor schema stay_on_path died" in planner_log
    assert "robot interrupted until it returns" in planner_log
    # the process comes back: the robot drives again
    fleet.restart(OTHERS)
    assert watch.moving(timeout_s=20), "the robot did not resume"
    assert "motor schema stay_on_path is back: 1 goal(s) sent again" in fleet.log("planner")
    assert client.status(1).status is OrderStatus.RUNNING  # the same order goes on


@pytest.mark.timeout(120)
def test_kill_9_of_move_robot_the_watchdog_stops_the_robot(fleet: Fleet, client) -> None:
    watch = SpeedWatch(client, ROBOT, fleet.speed)
    assert watch.moving(timeout_s=20, faster_than_mps=CRUISING_MPS)  # not just starting
    killed_at = fleet.kill("amiro1_move_robot")
    stop_s = watch.stopped_after(killed_at)
    print(f"move-robot killed: robot below 1 cm/s after {stop_s:.3f} s")
    assert stop_s < STOP_WITHIN_S  # drive-command watchdog (0.3 s) plus the motors' lag
    assert "motor schema move_robot died" in fleet.log("planner")
    fleet.restart("amiro1_move_robot")
    assert watch.moving(timeout_s=20), "the robot did not resume"
    assert client.status(1).status is OrderStatus.RUNNING


@pytest.mark.timeout(120)
def test_a_client_that_disconnects_while_its_order_waits_changes_nothing(
    fleet: Fleet, client: FleetClient
) -> None:
    follower = fleet.client_process("order", "order", ROBOT, "Testing")
    line = follower.wait_for_line(r"^order \d+ amiro1 -> Testing: queued", 30)
    order_id = int(line.split()[1])
    follower.kill()  # mid-order, no goodbye
    watch = SpeedWatch(client, ROBOT, fleet.speed)
    client.executor.run_for(1.0)
    assert client.status(order_id).status is OrderStatus.QUEUED  # still there, behind order 1
    assert client.status(1).status is OrderStatus.RUNNING
    assert watch.moving(timeout_s=10)


@pytest.mark.timeout(120)
def test_orders_survive_a_planner_restart_and_none_runs_twice(fleet: Fleet, client) -> None:
    before = client.orders()
    assert [o.order_id for o in before] == list(range(1, len(before) + 1))
    assert before[0].status is OrderStatus.RUNNING and len(before) >= 2
    restart_planner(fleet, client)
    after = client.orders()
    assert [o.order_id for o in after] == [o.order_id for o in before]  # none lost, none new
    assert [(o.robot, o.station) for o in after] == [(o.robot, o.station) for o in before]
    assert after[0].status is OrderStatus.FAILED  # was running: never started again
    assert "restart of the mission planner" in after[0].reason
    assert after[0].started_s == before[0].started_s
    for old, new in zip(before[1:], after[1:], strict=True):
        assert new.submitted_s == old.submitted_s
        if old.started_s >= 0:  # had started before the restart: not started a second time
            assert new.started_s == old.started_s
        elif new.status is OrderStatus.QUEUED:  # still waiting: never started
            assert new.started_s < 0
        else:  # started once, after the restart (so after the order that was running)
            assert new.started_s > before[0].started_s
    fresh = client.submit(ROBOT, "Stock 2")
    assert fresh.order_id == len(before) + 1  # ids never reused


@pytest.mark.timeout(60)
def test_launcher_stops_every_node_on_sigterm(fleet: Fleet) -> None:
    assert fleet.launcher.stop(grace_s=15) == 0
    stopped = [line for line in fleet.launcher.output if "stopped (code" in line]
    assert len(stopped) == len(fleet.launch.nodes), fleet.launcher.output[-10:]
    assert "stopped (code 0)" in next(line for line in stopped if "node sim " in line)
    for _, spec in fleet.launch.nodes:  # every pid the launcher started is gone
        with pytest.raises(ProcessLookupError):
            os.kill(fleet.launched_pid(spec.node_name), 0)
