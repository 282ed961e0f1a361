"""A fleet of 3 robots completes a round of orders across processes; planner kill -9 and restart.

``auranav launch`` starts the simulator (at real time on the wall clock), the planner and
one schema controller per robot, each its own process, on a random loopback port. The three
robots start on Stock 1, Testing and Assembly 1 and each drives to the next station
counter-clockwise (Stock 2, Assembly 1 once amiro3 has left it, Assembly 2): about 40 s of
simulated time. amiro1's order goes through ``auranav order``, killed (SIGKILL) while the order
runs: the order completes all the same. ``auranav status`` shows the round. Then the planner is
killed with ``kill -9`` and started again: the three orders are still there, unchanged (none
lost, none run twice), and a new order through ``auranav order`` runs to success from where the
restarted planner knows amiro1 stands. Every process is stopped by the fixture.
"""

from __future__ import annotations

import re
import time
from collections.abc import Iterator

import pytest
from fleet_harness import (
    FLEET_TEST_TIMEOUT_S,
    Fleet,
    fleet_client,
    restart_planner,
    running_fleet,
)

from auranav.planning.messages import OrderReport, OrderStatus
from auranav.runtime.client import FleetClient

pytestmark = [pytest.mark.slow, pytest.mark.timeout(FLEET_TEST_TIMEOUT_S)]

# parking off: the tests need each robot to stay where its order left it (amiro3 in the spur of
# Stock 2 while amiro2 waits for it; the planner would park it away, test_fleet_view shows that)
LAUNCH = """
scenario: {scenario}
speed: 1.0
data_dir: data
grace_s: 10
parking: false
nice: -5
machines:
  local: {{hub: {hub}}}
nodes:
  - {{kind: sim, nice: -10}}
  - {{kind: planner}}
  - {{kind: controller, robot: all}}
"""
ROUND = {"amiro2": "Assembly 1", "amiro3": "Assembly 2", "amiro1": "Stock 2"}
"""Each robot's order, in the order they are submitted (amiro1's by ``auranav order``)."""
ROUND_WALL_S = 300.0
"""Longest wall time for the round (about 40 s on an idle machine). Real time, not faster: at 2x
the round's processes need twice the CPU, and with every process of several such fleets at the
same high priority on 2 cores a sensor topic once went 3 s (6 s of bus time) without a message."""


@pytest.fixture(scope="module")
def fleet(tmp_path_factory) -> Iterator[Fleet]:
    yield from running_fleet(tmp_path_factory, "round", LAUNCH)


@pytest.fixture
def client(fleet: Fleet) -> Iterator[FleetClient]:
    yield from fleet_client(fleet)


def _wait_all_ended(client: FleetClient, count: int, timeout_s: float) -> list[OrderReport]:
    deadline = time.monotonic() + timeout_s
    while True:
        orders = client.orders()
        if len(orders) == count and all(o.status.terminal for o in orders):
            return orders
        if time.monotonic() > deadline:
            return orders
        client.executor.run_for(0.5)


def test_a_fleet_of_3_completes_a_round_of_orders(fleet: Fleet, client: FleetClient) -> None:
    for robot, station in list(ROUND.items())[:2]:
        assert client.submit(robot, station).status is not OrderStatus.FAILED
    follower = fleet.client_process("order", "order", "amiro1", ROUND["amiro1"])
    follower.wait_for_line(r"^order 3 amiro1 -> Stock 2: running", 120)
    follower.kill()  # the client disconnects mid-order, without a goodbye
    assert client.status(3).status is OrderStatus.RUNNING
    orders = _wait_all_ended(client, 3, ROUND_WALL_S)
    assert [(o.robot, o.station) for o in orders] == list(ROUND.items())
    for order in orders:
        assert order.status is OrderStatus.SUCCEEDED, order
        print(
            f"order {order.order_id} {order.robot} -> {order.station}: "
            f"{order.ended_s - order.started_s:.1f} s of bus time"
        )
    status = fleet.client_process("status", "status")
    assert status.wait(timeout_s=120) == 0, status.output
    text = "\n".join(status.output)
    assert re.search(r"fleet: .*mission_planner", text) and "simulator" in text, text
    for robot in ROUND:
        assert re.search(rf"^  {robot}: state \S+; .*move_robot", text, re.M), text
    assert "orders (3):" in text
    for index, (robot, station) in enumerate(ROUND.items(), start=1):
        assert f"{index:>3} {robot} -> {station}: succeeded" in text, text


def test_planner_kill_9_and_restart_no_order_lost_or_run_twice(
    fleet: Fleet, client: FleetClient
) -> None:
    before = client.orders()
    assert [o.status for o in before] == [OrderStatus.SUCCEEDED] * 3, before
    restart_planner(fleet, client)
    after = client.orders()
    assert after == before  # every field: none lost, none new, none started again
    follower = fleet.client_process("order", "order", "amiro1", "Testing", "--timeout", "300")
    follower.wait_for_line(r"^order 4 amiro1 -> Testing: (succeeded|failed)", 300)
    assert follower.wait(timeout_s=60) == 0, follower.output
    seen = [line.split(": ")[1] for line in follower.output if line.startswith("order 4 ")]
    # every change it polled, in order (a poll can miss the short queued phase)
    assert seen in (["queued", "running", "succeeded"], ["running", "succeeded"]), seen
    final = client.orders()
    assert final[:3] == before and len(final) == 4
    assert final[3].status is OrderStatus.SUCCEEDED


def _plan_hold(client: FleetClient, robot: str) -> str:
    states = client.plan_states([robot], wait_s=2.0)
    return states[robot].hold if robot in states else ""


def _wait_for(client: FleetClient, check, timeout_s: float) -> bool:  # type: ignore[no-untyped-def]
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if check():
            return True
        client.executor.run_for(0.5)
    return False


def test_planner_restart_while_one_robot_holds_a_spur_and_another_waits_for_it(
    fleet: Fleet, client: FleetClient
) -> None:
    # amiro3 (on Assembly 2) drives into the two-way spur of Stock 2 and stays there (it holds
    # the spur); amiro2 (on Assembly 1) follows it and waits at the spur's descent fork
    first = client.submit("amiro3", "Stock 2")
    assert _wait_for(client, lambda: client.status(first.order_id).status.terminal, ROUND_WALL_S), (
        client.status(first.order_id)
    )
    assert client.status(first.order_id).status is OrderStatus.SUCCEEDED
    waiting = client.submit("amiro2", "Stock 2")
    assert _wait_for(client, lambda: "amiro3" in _plan_hold(client, "amiro2"), ROUND_WALL_S), (
        client.status(waiting.order_id),
        _plan_hold(client, "amiro2"),
    )
    restart_planner(fleet, client)
    log = fleet.log("planner")
    assert "amiro3 stands in the spur of Stock 2: reservation held again" in log, log[-3000:]
    assert f"order {waiting.order_id} amiro2 -> Stock 2: resumed" in log
    # the resumed amiro2 asks for the spur again and is held: amiro3 is still in it
    assert _wait_for(client, lambda: "amiro3" in _plan_hold(client, "amiro2"), 120), (
        client.status(waiting.order_id),
        _plan_hold(client, "amiro2"),
    )
    assert client.status(waiting.order_id).status is OrderStatus.RUNNING
    leaving = client.submit("amiro3", "Stock 1")  # amiro3 leaves: the spur is free again
    ids = [waiting.order_id, leaving.order_id]
    assert _wait_for(
        client, lambda: all(client.status(i).status.terminal for i in ids), ROUND_WALL_S
    )
    for order_id in ids:
        report = client.status(order_id)
        assert report.status is OrderStatus.SUCCEEDED, report
