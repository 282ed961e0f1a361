"""The wait-for graph: cycles found, counted, and resolved by the traffic manager."""

from __future__ import annotations

import pytest

from auranav.bus.clock import SimClock, seconds_to_ns
from auranav.planning.config import TrafficConfig
from auranav.planning.messages import PermitKind, PermitRequest, PlanState
from auranav.planning.traffic_manager import TrafficManager
from auranav.planning.wait_for_graph import WaitEdge, WaitForWatch, find_cycle

LOOP_Y = 1.9647


@pytest.fixture(scope="module")
def aal_map():
    from auranav.planning.traffic_map import traffic_map_from_graph
    from auranav.world.route_graph import build_route_graph
    from auranav.world.world import load_world

    return traffic_map_from_graph(build_route_graph(load_world("aal")))


def plan_state(robot: str, state: str = "navigate_to_descent", hold: str = "") -> PlanState:
    return PlanState(robot, state, 0, 1, "TRANSIT", -1, -1, -1, hold, "", 0.0)


def test_find_cycle_is_deterministic_and_ignores_chains():
    chain = [WaitEdge("a", "b", "follow"), WaitEdge("b", "c", "queue")]
    assert find_cycle(chain) == ()
    ring = [*chain, WaitEdge("c", "a", "spur"), WaitEdge("d", "a", "follow")]
    assert [e.waiter for e in find_cycle(ring)] == ["a", "b", "c"]
    assert find_cycle(reversed(ring)) == find_cycle(ring)


def test_the_watch_counts_detected_resolved_and_unresolved():
    watch = WaitForWatch(unresolved_after_s=10.0)
    cycle = (WaitEdge("a", "b", "spur"), WaitEdge("b", "a", "spur"))
    assert watch.observe(0.0, cycle)  # new: resolve it
    assert not watch.observe(1.0, cycle)  # the same one: not new
    assert watch.observe(2.0, ()) is False
    assert watch.counts() == {"detected": 1, "resolved": 1, "unresolved": 0, "open": 0}
    assert watch.observe(3.0, cycle)
    watch.observe(14.0, cycle)
    assert watch.counts()["unresolved"] == 1


def test_two_robots_ordered_into_each_others_spur_cycle_is_detected_resolved_and_logged(aal_map):
    clock = SimClock()
    manager = TrafficManager(aal_map, TrafficConfig(), clock)
    stock1, stock2 = aal_map.tags_m[1000], aal_map.tags_m[2000]
    # amiro1 stands in the Stock 1 spur, amiro2 in the Stock 2 spur; each is ordered into the
    # other's spur and asks for it: each waits for the other
    manager.update_pose("amiro1", stock1)
    manager.update_pose("amiro2", stock2)
    for robot in ("amiro1", "amiro2"):
        manager._on_plan_state(plan_state(robot))
    aborted: list[tuple[str, str]] = []
    manager.abort_robot = lambda robot, reason: aborted.append((robot, reason))
    a = manager.permit(PermitRequest("amiro1", PermitKind.ENTER_SPUR, 2001))
    b = manager.permit(PermitRequest("amiro2", PermitKind.ENTER_SPUR, 1001))
    assert not a.granted and a.reason == "spur of Stock 2 occupied by amiro2"
    assert not b.granted and b.reason == "spur of Stock 1 occupied by amiro1"
    manager.check_wait_for()
    assert manager.wait_for.counts()["detected"] == 1
    assert aborted == [("amiro1", "gave way to resolve a wait-for cycle")]
    # amiro1's plan ends (it gives way, and parks); its waits are dropped: the cycle is gone
    clock.advance_to_ns(clock.now_ns() + seconds_to_ns(1.0))
    manager._on_plan_state(plan_state("amiro1", "failed"))
    manager.check_wait_for()
    assert manager.wait_for.counts() == {"detected": 1, "resolved": 1, "unresolved": 0, "open": 0}
    texts = [d[5] for d in manager.decisions if d[2] == "wait_for"]
    assert texts[0].startswith("wait-for cycle detected: amiro1 -(spur)-> amiro2")
    assert any("resolved" in t for t in texts)


def test_a_follow_cycle_is_resolved_by_a_pass(aal_map):
    clock = SimClock()
    manager = TrafficManager(aal_map, TrafficConfig(), clock)
    manager.update_pose("amiro1", (2.0, LOOP_Y))
    manager.update_pose("amiro2", (2.25, LOOP_Y))
    for robot in ("amiro1", "amiro2"):
        manager._on_plan_state(plan_state(robot, hold="following"))
    clock.advance_to_ns(seconds_to_ns(2.0))
    for robot, x in (("amiro1", 2.0), ("amiro2", 2.25)):
        manager.update_pose(robot, (x, LOOP_Y))
    manager.last_advice = manager.advice()
    assert not manager.last_advice["amiro1"].may_pass  # amiro2 is held ("following")
    # amiro2 waits for amiro1 through a merge it asked for (made up: a cycle on purpose)
    manager._waits["amiro2"] = ("merge", ("amiro1",))
    manager.check_wait_for()
    assert manager.wait_for.counts()["detected"] == 1
    assert manager.advice()["amiro1"].may_pass  # told to pass to break the cycle
