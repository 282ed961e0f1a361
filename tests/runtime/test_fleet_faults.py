"""The runtime across processes: launch, order, kill -9 of motor-schema processes, recovery.

One fleet (simulator, planner, amiro1's plan sequencer in a process of its own, amiro1's
move-robot alone in one process and its other four schemas in another) is launched once for
the module with ``auranav launch`` on a random loopback port, and stopped (SIGTERM, then
SIGKILL) by the fixture whatever happens. The schema guard lives beside the plan sequencer
(its log is ``amiro1_sequencer``); a planner killed mid-order leaves the robot driving. See
``fleet_harness`` for what keeps it reliable on a loaded machine (priorities, sensor-age
limits, stop times measured on the simulator's stamps).
"""

from __future__ import annotations

import os
import time
from collections.abc import Iterator

import pytest
from fleet_harness import (
    FLEET_TEST_TIMEOUT_S,
    MOVING_WITHIN_S,
    Fleet,
    SpeedWatch,
    fleet_client,
    running_fleet,
    wait_until_alive,
)

from auranav.bus.zenoh_liveliness import ComponentId
from auranav.planning.messages import OrderStatus
from auranav.runtime.client import PLANNER, FleetClient

ROBOT = "amiro1"
OTHERS = "amiro1_schemas"
SEQUENCER = "amiro1_sequencer"
pytestmark = [pytest.mark.slow, pytest.mark.timeout(FLEET_TEST_TIMEOUT_S)]

# parking off: the faults are injected into the tests' own orders (numbered from 1); the planner
# would first park amiro1 off the spur of Stock 1 it starts in
LAUNCH = """
scenario: {scenario}
robots: 1
data_dir: data
grace_s: 10
parking: false
nice: -5
machines:
  local: {{hub: {hub}}}
nodes:
  - {{kind: sim, nice: -10}}
  - {{kind: planner}}
  - {{kind: sequencer, robot: amiro1}}
  - {{kind: controller, robot: amiro1, schemas: [move_robot]}}
  - {{kind: controller, robot: amiro1, name: amiro1_schemas,
      schemas: [wait_for_obstacle, avoid_obstacle, move_to_target, stay_on_path]}}
"""
CRUISING_MPS = 0.06
"""A kill comes once the robot drives at least this fast (the default preset cruises at 0.1)."""
STOP_WITHIN_S = 0.5
"""The issue's bar: a robot whose motor-schema process dies stops within this long."""
FOLLOW_UP_WATCH_S = 5.0
"""How long the order after the cancel is watched once the robot drives (bus seconds)."""
RESUMED_ORDER_WALL_S = 400.0
"""Longest wall time for the order the planner restart interrupted to arrive (real time)."""


@pytest.fixture(scope="module")
def fleet(tmp_path_factory) -> Iterator[Fleet]:
    yield from running_fleet(tmp_path_factory, "fleet", LAUNCH)


@pytest.fixture
def client(fleet: Fleet) -> Iterator[FleetClient]:
    yield from fleet_client(fleet)


def test_fleet_up_order_runs_and_status(fleet: Fleet, client: FleetClient) -> None:
    components = client.components()
    for name in ("move_robot", "stay_on_path", "move_to_target", "plan_sequencer"):
        assert ComponentId(ROBOT, name) in components
    watch = SpeedWatch(client, ROBOT, fleet.speed)
    report = client.submit(ROBOT, "Assembly 2")
    assert report.order_id == 1 and report.status in (OrderStatus.QUEUED, OrderStatus.RUNNING)
    assert watch.moving(timeout_s=MOVING_WITHIN_S), "the robot never moved"
    assert client.status(1).status is OrderStatus.RUNNING
    states = client.plan_states([ROBOT])
    assert states[ROBOT].state.startswith("navigate")


def test_kill_9_of_a_motor_schema_process_stops_the_robot_and_it_resumes(
    fleet: Fleet, client: FleetClient
) -> None:
    watch = SpeedWatch(client, ROBOT, fleet.speed)
    assert watch.moving(
        timeout_s=MOVING_WITHIN_S, faster_than_mps=CRUISING_MPS
    )  # not just starting
    killed_at = fleet.kill(OTHERS)
    stop_s = watch.stopped_after(killed_at)
    print(f"motor schemas killed: robot below 1 cm/s after {stop_s:.3f} s")
    assert stop_s < STOP_WITHIN_S
    guard_log = fleet.log(SEQUENCER)
    assert "motor schema stay_on_path died" in guard_log
    assert "robot interrupted until it returns" in guard_log
    # the process comes back: the robot drives again
    fleet.restart(OTHERS)
    assert watch.moving(timeout_s=MOVING_WITHIN_S), "the robot did not resume"
    assert "motor schema stay_on_path is back: 1 goal(s) sent again" in fleet.log(SEQUENCER)
    assert client.status(1).status is OrderStatus.RUNNING  # the same order goes on


def test_kill_9_of_move_robot_the_watchdog_stops_the_robot(fleet: Fleet, client) -> None:
    watch = SpeedWatch(client, ROBOT, fleet.speed)
    assert watch.moving(
        timeout_s=MOVING_WITHIN_S, faster_than_mps=CRUISING_MPS
    )  # not just starting
    killed_at = fleet.kill("amiro1_move_robot")
    stop_s = watch.stopped_after(killed_at)
    print(f"move-robot killed: robot below 1 cm/s after {stop_s:.3f} s")
    assert stop_s < STOP_WITHIN_S  # drive-command watchdog (0.3 s) plus the motors' lag
    assert "motor schema move_robot died" in fleet.log(SEQUENCER)
    fleet.restart("amiro1_move_robot")
    assert watch.moving(timeout_s=MOVING_WITHIN_S), "the robot did not resume"
    assert client.status(1).status is OrderStatus.RUNNING


def test_a_client_that_disconnects_while_its_order_waits_changes_nothing(
    fleet: Fleet, client: FleetClient
) -> None:
    follower = fleet.client_process("order", "order", ROBOT, "Testing")
    line = follower.wait_for_line(r"^order \d+ amiro1 -> Testing: queued", 120)
    order_id = int(line.split()[1])
    follower.kill()  # mid-order, no goodbye
    watch = SpeedWatch(client, ROBOT, fleet.speed)
    client.executor.run_for(1.0)
    assert client.status(order_id).status is OrderStatus.QUEUED  # still there, behind order 1
    assert client.status(1).status is OrderStatus.RUNNING
    assert watch.moving(timeout_s=MOVING_WITHIN_S)


def test_planner_kill_9_mid_order_resumes_the_order_from_the_live_pose(
    fleet: Fleet, client: FleetClient
) -> None:
    before = client.orders()
    assert [o.order_id for o in before] == list(range(1, len(before) + 1))
    assert before[0].status is OrderStatus.RUNNING and len(before) >= 2
    watch = SpeedWatch(client, ROBOT, fleet.speed)
    assert watch.moving(timeout_s=MOVING_WITHIN_S, faster_than_mps=CRUISING_MPS)  # mid-order
    fleet.kill("planner")
    down_at = time.monotonic()
    assert client.executor.run_until_done(
        lambda: PLANNER not in client.components(), timeout_s=30
    ), "the killed planner still looks alive"
    # the robot drives on without its planner (its plan sequencer lives in its own process),
    # unless its plan needs a permit just then: an unanswered permit request means "hold"
    drives = watch.moving(timeout_s=10.0, faster_than_mps=CRUISING_MPS)
    state = client.plan_states([ROBOT], wait_s=2.0).get(ROBOT)
    assert state is not None and state.state.startswith("navigate"), state
    assert drives or "no answer from the traffic manager" in state.hold, state
    assert watch.samples[-1][0] > down_at
    fleet.restart("planner")
    wait_until_alive(client, PLANNER)
    after = client.orders()
    assert [o.order_id for o in after] == [o.order_id for o in before]  # none lost, none new
    assert [(o.robot, o.station) for o in after] == [(o.robot, o.station) for o in before]
    assert after[0].status in (OrderStatus.RUNNING, OrderStatus.SUCCEEDED), after[0]
    assert after[0].started_s == before[0].started_s  # the same run, not started again
    log = fleet.log("planner")
    assert "amiro1: re-localised at" in log
    assert "order 1 amiro1 -> Assembly 2: resumed from where the robot stands (was in " in log
    assert _wait_for_status(client, 1, OrderStatus.SUCCEEDED, RESUMED_ORDER_WALL_S), client.status(
        1
    )
    done = client.status(1)
    assert done.reason == "" and done.started_s == before[0].started_s
    for old, new in zip(before[1:], client.orders()[1 : len(before)], strict=True):
        assert new.submitted_s == old.submitted_s  # the queued ones are still there
        assert new.status is not OrderStatus.FAILED, new
    fresh = client.submit(ROBOT, "Stock 2")
    assert fresh.order_id == len(before) + 1  # ids never reused


def _wait_for_status(
    client: FleetClient, order_id: int, status: OrderStatus, timeout_s: float = MOVING_WITHIN_S
) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if client.status(order_id).status is status:
            return True
        client.executor.run_for(0.5)
    return False


def test_order_cancel_stops_the_robot_and_a_new_order_starts_from_there(
    fleet: Fleet, client: FleetClient
) -> None:
    fresh = client.submit(ROBOT, "Assembly 1")
    for order in client.orders():  # the robot's other orders go first, queued or running
        if not order.status.terminal and order.order_id != fresh.order_id:
            assert client.cancel(order.order_id).status is OrderStatus.CANCELLED
    assert _wait_for_status(client, fresh.order_id, OrderStatus.RUNNING)
    watch = SpeedWatch(client, ROBOT, fleet.speed)
    assert watch.moving(timeout_s=MOVING_WITHIN_S, faster_than_mps=CRUISING_MPS)
    canceller = fleet.client_process(
        "cancel", "order", "--cancel", str(fresh.order_id), "--reason", "by the test"
    )
    assert canceller.wait(timeout_s=120) == 0, canceller.output
    assert f"order {fresh.order_id} amiro1 -> Assembly 1: cancelled: by the test" in (
        canceller.output
    )
    report = client.status(fresh.order_id)
    assert report.status is OrderStatus.CANCELLED and report.reason == "by the test"
    stop_s = watch.stopped_after(time.monotonic() - 1.0, settle_s=2.0)  # stands and stays
    assert stop_s < 3.0, stop_s
    again = fleet.client_process("again", "order", "--cancel", str(fresh.order_id))
    assert again.wait(timeout_s=120) == 0  # cancelled twice: the same report, nothing changed
    assert client.status(fresh.order_id) == report
    assert client.status(1).status is OrderStatus.SUCCEEDED
    late = fleet.client_process("late", "order", "--cancel", "1")
    assert late.wait(timeout_s=120) == 1  # it had succeeded: said so, nothing changed
    assert any("had already ended" in line for line in late.output), late.output
    assert client.status(1).status is OrderStatus.SUCCEEDED
    follow_up = client.submit(ROBOT, "Testing")  # planned from where the robot stopped
    assert _wait_for_status(client, follow_up.order_id, OrderStatus.RUNNING)
    assert watch.moving(timeout_s=MOVING_WITHIN_S), "the robot did not drive again"
    # on its own first leg: a leg from another pose (the start marks of the planner and of the
    # robot's sequencer process once disagreed after the planner's restart) fails at once,
    # 'left the tolerance band'
    client.executor.run_for(FOLLOW_UP_WATCH_S)
    report = client.status(follow_up.order_id)
    assert report.status in (OrderStatus.RUNNING, OrderStatus.SUCCEEDED), report


def test_launcher_stops_every_node_on_sigterm(fleet: Fleet) -> None:
    assert fleet.launcher.stop(grace_s=15) == 0
    stopped = [line for line in fleet.launcher.output if "stopped (code" in line]
    assert len(stopped) == len(fleet.launch.nodes), fleet.launcher.output[-10:]
    assert "stopped (code 0)" in next(line for line in stopped if "node sim " in line)
    for _, spec in fleet.launch.nodes:  # every pid the launcher started is gone
        with pytest.raises(ProcessLookupError):
            os.kill(fleet.launched_pid(spec.node_name), 0)
