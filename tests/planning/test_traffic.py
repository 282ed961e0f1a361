"""Traffic on the built-in Assembly Line: spurs one at a time, merge yield, parking."""

from __future__ import annotations

import math

import pytest

from auranav.bus.bus import Bus
from auranav.bus.clock import SimClock, seconds_to_ns
from auranav.bus.executor import Executor
from auranav.planning.config import TrafficConfig
from auranav.planning.messages import (
    TRAFFIC_PERMIT,
    PermitAnswer,
    PermitKind,
    PermitRequest,
)
from auranav.planning.traffic_manager import TrafficManager, serve_traffic
from auranav.planning.traffic_map import traffic_map_from_graph

LOOP_Y = 1.9647  # bottom edge of the transit loop
SPUR_ARC_TO_1002 = (1.2843, 1.9091)  # on the Stock 1 spur's arc, 0.14 m before gateway 1002


@pytest.fixture(scope="module")
def aal_map():
    from auranav.world.route_graph import build_route_graph
    from auranav.world.world import load_world

    return traffic_map_from_graph(build_route_graph(load_world("aal")))


@pytest.fixture
def clock():
    return SimClock()


@pytest.fixture
def manager(aal_map, clock):
    return TrafficManager(aal_map, TrafficConfig(), clock)


def ask(manager, robot, kind, tag):
    return manager.permit(PermitRequest(robot, kind, tag))


def later(clock, dt_s):
    clock.advance_to_ns(clock.now_ns() + seconds_to_ns(dt_s))


def test_the_map_knows_the_spurs_and_side_loops(aal_map):
    tracks = {t.station: t for t in aal_map.side_tracks}
    assert (tracks["Stock 1"].descent_tag, tracks["Stock 1"].gateway_tag) == (1001, 1002)
    assert tracks["Stock 1"].two_way and tracks["Stock 2"].two_way
    assert not any(tracks[s].two_way for s in ("Testing", "Assembly 1", "Assembly 2"))
    assert aal_map.length_m == pytest.approx(9.51, abs=0.02)


def test_two_robots_wanting_one_spur_one_holds_at_the_fork(manager, clock):
    manager.update_pose("amiro1", (0.95, LOOP_Y))
    manager.update_pose("amiro2", (0.80, LOOP_Y))
    assert ask(manager, "amiro1", PermitKind.ENTER_SPUR, 1001).granted
    second = ask(manager, "amiro2", PermitKind.ENTER_SPUR, 1001)
    assert not second.granted and second.reason == "spur of Stock 1 held by amiro1"
    # amiro1 drives down the spur to the station: still held
    later(clock, 5.0)
    manager.update_pose("amiro1", (1.2287, 1.30))
    assert not ask(manager, "amiro2", PermitKind.ENTER_SPUR, 1001).granted
    # a one-way side loop needs no permit
    assert ask(manager, "amiro2", PermitKind.ENTER_SPUR, 21).granted
    # amiro1 leaves the spur by the gateway and releases it: amiro2 may enter
    later(clock, 5.0)
    manager.update_pose("amiro1", (1.55, LOOP_Y))
    ask(manager, "amiro1", PermitKind.RELEASE, 1002)
    assert manager.spur_holder(1000) is None
    assert ask(manager, "amiro2", PermitKind.ENTER_SPUR, 1001).granted
    assert manager.spur_holder(1000) == "amiro2"


def test_a_robot_inside_the_spur_blocks_entry_and_first_come_first_served(manager):
    manager.update_pose("amiro3", (1.2287, 1.22))  # standing on Stock 1
    manager.update_pose("amiro1", (0.95, LOOP_Y))
    manager.update_pose("amiro2", (0.70, LOOP_Y))
    first = ask(manager, "amiro1", PermitKind.ENTER_SPUR, 1001)
    assert not first.granted and first.reason == "spur of Stock 1 occupied by amiro3"
    assert not ask(manager, "amiro2", PermitKind.ENTER_SPUR, 1001).granted
    manager.update_pose("amiro3", (1.60, LOOP_Y))  # left the spur (its release got lost)
    later_first = ask(manager, "amiro2", PermitKind.ENTER_SPUR, 1001)
    assert not later_first.granted and later_first.reason == "spur of Stock 1: amiro1 asked first"
    assert ask(manager, "amiro1", PermitKind.ENTER_SPUR, 1001).granted


def test_merge_yields_to_transit_traffic_from_behind(manager, clock):
    manager.update_pose("amiro1", (1.2287, 1.5))  # leaving Stock 1, still far from the gateway
    manager.update_pose("amiro2", (1.00, LOOP_Y))  # transit robot on the loop, moving
    assert ask(manager, "amiro1", PermitKind.MERGE, 1002).granted  # far away: drive on
    manager.update_pose("amiro1", SPUR_ARC_TO_1002)
    held = ask(manager, "amiro1", PermitKind.MERGE, 1002)
    assert not held.granted
    assert held.reason == "yielding to amiro2, 0.42 m behind the merge at 1002"
    later(clock, 0.5)
    manager.update_pose("amiro2", (1.50, LOOP_Y))  # beside the merge point
    assert not ask(manager, "amiro1", PermitKind.MERGE, 1002).granted
    later(clock, 0.5)
    manager.update_pose("amiro2", (1.60, LOOP_Y))  # past it
    assert ask(manager, "amiro1", PermitKind.MERGE, 1002).granted
    # committed: the grant holds until released at the gateway, whoever comes now
    manager.update_pose("amiro3", (1.10, LOOP_Y))
    assert ask(manager, "amiro1", PermitKind.MERGE, 1002).granted
    ask(manager, "amiro1", PermitKind.RELEASE, 1002)
    later(clock, 0.5)
    manager.update_pose("amiro3", (1.20, LOOP_Y))
    assert not ask(manager, "amiro1", PermitKind.MERGE, 1002).granted  # released: asks anew


def test_traffic_far_behind_or_stopped_does_not_block_a_merge(manager, clock):
    manager.update_pose("amiro1", SPUR_ARC_TO_1002)
    manager.update_pose("amiro2", (0.70, LOOP_Y))  # 0.72 m behind: outside the window
    assert ask(manager, "amiro1", PermitKind.RELEASE, 1002).granted
    assert ask(manager, "amiro1", PermitKind.MERGE, 1002).granted
    ask(manager, "amiro1", PermitKind.RELEASE, 1002)
    manager.update_pose("amiro3", (1.10, LOOP_Y))
    later(clock, 1.5)  # amiro3 has not moved for 1.5 s: stopped, it will not run into us
    manager.update_pose("amiro3", (1.10, LOOP_Y))
    assert ask(manager, "amiro1", PermitKind.MERGE, 1002).granted


def test_no_deadlock_between_the_spur_leaver_and_a_robot_waiting_at_the_fork(manager):
    manager.update_pose("amiro1", (1.2287, 1.22))  # in the spur, about to leave
    manager.update_pose("amiro2", (1.05, LOOP_Y))  # moving up to the descent fork 1001
    assert not ask(manager, "amiro2", PermitKind.ENTER_SPUR, 1001).granted
    manager.update_pose("amiro1", SPUR_ARC_TO_1002)
    # amiro2 is 0.37 m behind the merge, but it waits for the spur: amiro1 may merge
    assert ask(manager, "amiro1", PermitKind.MERGE, 1002).granted


def test_parking_spots_keep_clear_of_every_fork(aal_map, manager):
    config = TrafficConfig()
    spots = manager.spots
    assert len(spots) >= 5
    fork_s = [
        aal_map.loop_position(aal_map.tags_m[t])[0]
        for track in aal_map.side_tracks
        for t in (track.descent_tag, track.gateway_tag)
    ]
    along = [aal_map.loop_position(p)[0] for p in spots]
    L = aal_map.length_m
    for s in along:
        assert (
            min(min(abs(s - f), L - abs(s - f)) for f in fork_s) >= config.fork_clearance_m - 0.01
        )
    for i, a in enumerate(along):
        for b in along[i + 1 :]:
            assert min(abs(a - b), L - abs(a - b)) >= config.parking_spacing_m - 1e-9
    for p in spots:
        assert aal_map.loop_position(p)[1] < 0.005  # on the loop's centre line


def test_parking_choice(manager):
    manager.update_pose("amiro1", (1.81, 3.6171))  # on Assembly 2
    stay = manager.parking("amiro1", 20, needed={10})
    assert stay.stay and stay.reason == "stays on Assembly 2"
    manager.unpark("amiro1")
    moved = manager.parking("amiro1", 20, needed={20})  # someone else's order goes there
    assert not moved.stay and "its station is needed" in moved.reason
    manager.update_pose("amiro2", (1.2287, 1.22))  # on Stock 1, a two-way spur: never park there
    spur = manager.parking("amiro2", 1000, needed=set())
    assert not spur.stay and "in a spur" in spur.reason
    assert spur.position_m != moved.position_m  # one robot per spot
    assert spur.position_m in manager.spots and moved.position_m in manager.spots


def test_permits_as_a_bus_service(manager, clock):
    server_bus = Bus(clock=clock, node="traffic")
    client_bus = Bus(server_bus.transport, clock, node="amiro1_plan")
    serve_traffic(server_bus, manager)
    executor = Executor(server_bus, extra_buses=(client_bus,))
    client = client_bus.service_client(TRAFFIC_PERMIT, PermitRequest, PermitAnswer)
    manager.update_pose("amiro1", (0.95, LOOP_Y))
    future = client.call(PermitRequest("amiro1", PermitKind.ENTER_SPUR, 2001), timeout_s=0.5)
    assert executor.run_until_done(future.done, timeout_s=1.0)
    assert future.result().granted
    assert manager.decisions[-1][1:5] == ("amiro1", "enter_spur", 2001, True)
    assert math.isfinite(manager.decisions[-1][0])


def test_a_robot_coming_up_to_the_loop_at_full_speed_is_followed_not_passed_as_slow(manager, clock):
    # amiro2 drives up towards the loop (across it, as a robot leaving a spur does) at the
    # nominal 0.1 m/s: its speed along the loop is about 0, but it is not slow (the oval's
    # 6.5 mm order: amiro1 passed a robot merging in front of it, then ran beside it at 49 mm
    # when it drove off at full speed). amiro3 creeps along the loop at 0.04 m/s: slow.
    from auranav.planning.messages import PlanState

    for robot in ("amiro1", "amiro2", "amiro3"):
        state = PlanState(robot, "navigate_to_descent", 0, 1, "", -1, -1, -1, "", "", 0.0)
        manager._on_plan_state(state)
    for step in range(33):
        t = 0.1 * step
        manager.update_pose("amiro1", (2.30 + 0.1 * t, LOOP_Y))
        manager.update_pose("amiro2", (2.75, LOOP_Y - 0.30 + 0.1 * t))
        manager.update_pose("amiro3", (0.50 + 0.04 * t, LOOP_Y))
        later(clock, 0.1)
    motions = manager.motions()
    assert motions["amiro2"].slow_s == 0.0 and abs(motions["amiro2"].speed_mps) < 0.01
    assert motions["amiro3"].slow_s >= TrafficConfig().pass_after_slow_s
    advice = manager.advice()["amiro1"]
    assert advice.leader == "amiro2" and not advice.may_pass, advice


def test_issue_11_traffic_manager_and_metrics_agree_on_loop_positions(aal_map):
    # one polyline module behind both: the same arc length and distance for every point
    import numpy as np

    from auranav.scenario.metrics import LoopCoordinate

    loop = LoopCoordinate(aal_map.loop_m)
    rng = np.random.default_rng(11)
    along = rng.uniform(0.0, aal_map.length_m, 200)
    points = np.array([aal_map.point_at(s) for s in along]) + rng.normal(0.0, 0.05, (200, 2))
    s_metrics, d_metrics = loop.locate(points)
    for (x, y), s_m, d_m in zip(points, s_metrics, d_metrics, strict=True):
        s_traffic, d_traffic = aal_map.loop_position((float(x), float(y)))
        assert s_traffic == pytest.approx(s_m, abs=1e-9)
        assert d_traffic == pytest.approx(d_m, abs=1e-12)
    assert loop.length_m == pytest.approx(aal_map.length_m, abs=1e-12)
