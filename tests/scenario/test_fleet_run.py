"""End to end on the built-in Assembly Line: orders, traffic, parking, failures (issue 6).

Every run is the whole stack (simulator, schemas, planners, traffic manager) on a SimClock.
Wall times measured on the shared 2-core machine: all 20 pairs about 35 s, the fleet run about
6 s, the others about 2 s each.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from auranav.planning.config import PlanningConfig
from auranav.scenario.runner import FleetRun
from auranav.scenario.spec import load_scenario, parse_scenario
from auranav.scenario.summary import RunSummary

pytestmark = pytest.mark.slow  # whole fleet runs: deselect with -m 'not slow'

STATIONS = ["Stock 1", "Stock 2", "Testing", "Assembly 1", "Assembly 2"]
LOOP_Y_M = 1.9647  # bottom edge of the transit loop (travel +x)


def euler_chain(start: str) -> list[str]:
    """Return stations visiting every ordered pair once (Hierholzer on the complete digraph)."""
    out = {s: [t for t in STATIONS if t != s] for s in STATIONS}
    stack, path = [start], []
    while stack:
        if out[stack[-1]]:
            stack.append(out[stack[-1]].pop(0))
        else:
            path.append(stack.pop())
    return path[::-1]


def run(data: dict, **kwargs) -> tuple[FleetRun, RunSummary]:
    fleet = FleetRun(parse_scenario(data, name="test"), **kwargs)
    return fleet, fleet.run()


def assert_all_succeeded(summary: RunSummary) -> None:
    failed = [(o.robot, o.start, o.to, o.reason) for o in summary.orders if o.status != "succeeded"]
    assert not failed
    assert summary.collisions == 0, summary.events


@pytest.mark.timeout(1800)  # a simulated clock, but 20 orders of CPU: 300 s ran out with load 30
def test_issue_6_one_robot_drives_all_20_ordered_pairs() -> None:
    chain = euler_chain("Stock 1")
    assert len(set(zip(chain[:-1], chain[1:], strict=True))) == 20
    _, summary = run(
        {
            "world": "aal",
            "seed": 3,
            "time_limit_s": 2000,
            "robots": [{"name": "amiro1", "station": "Stock 1"}],
            "orders": [{"robot": "amiro1", "to": s} for s in chain[1:]],
        }
    )
    assert_all_succeeded(summary)
    assert [(o.start, o.to) for o in summary.orders] == list(
        zip(chain[:-1], chain[1:], strict=True)
    )
    assert all(o.mean_xte_mm <= 2.0 for o in summary.orders), [
        o.mean_xte_mm for o in summary.orders
    ]


@pytest.fixture(scope="module")
def fleet_run() -> tuple[FleetRun, RunSummary]:
    # five robots: two into the Stock 1 spur at once, three to Testing (two of them following
    # each other on the loop, the first dwelling on the station), merges beside transit traffic
    return run(
        {
            "world": "aal",
            "seed": 5,
            "time_limit_s": 400,
            "dwell_s": 5,
            "robots": [
                {"name": "amiro1", "station": "Stock 2"},
                {"name": "amiro2", "station": "Assembly 1"},
                {"name": "amiro3", "station": "Assembly 2"},
                {"name": "amiro4", "x_m": 2.30, "y_m": LOOP_Y_M, "heading_deg": 0},
                {"name": "amiro5", "x_m": 2.10, "y_m": LOOP_Y_M, "heading_deg": 0},
            ],
            "orders": [
                {"robot": "amiro1", "to": "Testing"},
                {"robot": "amiro2", "to": "Stock 1"},
                {"robot": "amiro3", "to": "Stock 1"},
                {"robot": "amiro4", "to": "Testing"},
                {"robot": "amiro4", "to": "Assembly 2"},
                {"robot": "amiro5", "to": "Testing"},
            ],
        }
    )


def test_issue_6_fleet_every_order_succeeds_without_collision(fleet_run) -> None:
    _, summary = fleet_run
    assert_all_succeeded(summary)
    assert summary.min_separation_m is not None and summary.min_separation_m > 0.099
    assert summary.sim_time_s < 200  # nobody waited out the time limit


def test_issue_6_a_queue_forms_before_the_busy_station(fleet_run) -> None:
    _, summary = fleet_run
    assert summary.queue_waits > 0


def test_issue_6_two_robots_into_one_spur_take_turns(fleet_run) -> None:
    fleet, summary = fleet_run
    holds = [d for d in fleet.traffic.decisions if d[2] == "enter_spur" and not d[4]]
    # amiro2 holds for amiro3 only: while amiro3 holds the spur's reservation ("held by") or
    # stands inside it after its reservation ended ("occupied by")
    assert holds and all(
        d[1] == "amiro2" and re.search(r"(held|occupied) by amiro3$", d[5]) for d in holds
    )
    by_robot = {o.robot: o for o in summary.orders if o.to == "Stock 1"}
    assert by_robot["amiro3"].end_s < by_robot["amiro2"].end_s
    # the robot left in the spur parked out of it, off the loop, so the other could get in
    assert (
        fleet.parked["amiro3"].startswith("parks on ")
        and "Stock 1 is a spur" in fleet.parked["amiro3"]
    )


def test_issue_6_merging_robots_yield_to_transit_traffic(fleet_run) -> None:
    fleet, _ = fleet_run
    assert any(
        d[2] == "merge" and not d[4] and "yielding to" in d[5] for d in fleet.traffic.decisions
    )


def test_issue_6_an_obstacle_beside_the_line_on_the_loop_is_overtaken() -> None:
    # a stalled robot-sized obstacle 3 cm right of the centre line, inside the transit band, on
    # a longer route (on, left and right of the line, a stopped robot and a blocked band:
    # tests/scenario/test_overtaking.py)
    x_m, y_m = 3.2, LOOP_Y_M - 0.03
    fleet, summary = run(
        {
            "world": "aal",
            "seed": 5,
            "time_limit_s": 200,
            "robots": [{"name": "amiro1", "station": "Stock 2"}],
            "obstacles": [
                {"type": "cylinder", "name": "stalled", "x_m": x_m, "y_m": y_m, "radius_m": 0.05}
            ],
            "orders": [{"robot": "amiro1", "to": "Assembly 1"}],
        }
    )
    assert_all_succeeded(summary)
    pose = fleet.rig.tracks()[0].pose
    passed = pose[:, 0] > x_m + 0.2
    assert passed.any()  # it drove past the obstacle along the loop
    assert np.hypot(pose[:, 0] - x_m, pose[:, 1] - y_m).min() > 0.05 + 0.0495


def test_issue_6_unknown_station_and_blocked_spur_fail_with_reasons_in_time() -> None:
    fleet, summary = run(
        {
            "world": "aal",
            "seed": 5,
            "time_limit_s": 90,
            "robots": [{"name": "amiro1", "station": "Assembly 2"}],
            "obstacles": [
                {
                    "type": "box",
                    "name": "crate",
                    "x_m": 1.2287,
                    "y_m": 1.55,
                    "length_m": 0.1,
                    "width_m": 0.1,
                }
            ],
            "orders": [
                {"robot": "amiro1", "to": "Assembly 3"},
                {"robot": "amiro1", "to": "Stock 1"},
            ],
        },
        planning=PlanningConfig(time_limit_s=60),
    )
    unknown, blocked = summary.orders
    assert unknown.status == "failed"
    assert unknown.reason.startswith("unknown station 'Assembly 3'; stations: Stock 1 (1000)")
    assert blocked.status == "failed"
    assert blocked.reason == "time limit of 60 s exceeded in navigate_to_goal, holding: queue"
    assert blocked.end_s - blocked.start_s == pytest.approx(60.0, abs=0.2)
    assert summary.collisions == 0 and summary.sim_time_s < 90


@pytest.mark.parametrize("name", ["route_lap", "route_stock"])
def test_issue_6_thesis_routes_succeed_with_the_default_preset(name: str) -> None:
    fleet = FleetRun(load_scenario(name))
    assert_all_succeeded(fleet.run())


@pytest.mark.slow
def test_thesis_preset_closed_loop_on_the_thesis_runs() -> None:
    # Stock 2 -> Assembly 2 with the original's gains: done, with the low precision the thesis
    # admits (measured 6.0 mm mean against about 1 mm for the default preset)
    stock = FleetRun(load_scenario("thesis_stock")).run()
    (order,) = stock.orders
    assert order.status == "succeeded", order.reason
    assert 2.0 < order.mean_xte_mm < 15.0
    # thesis_lap starts on Assembly 2 facing away from its route. The thesis's drive law keeps
    # the forward speed at half or more even facing backwards (v = s L (1.5 - |dphi| / (pi/2)),
    # |dphi| clamped to pi/2: the original method, reproduced), so the robot turns round on an
    # arc that leaves the side loop's +-0.06 m band at once (the thesis's band was +-0.25 m).
    lap = FleetRun(load_scenario("thesis_lap")).run()
    (order,) = lap.orders
    assert order.status == "failed"
    assert "left the tolerance band (+-0.060 m)" in order.reason
    assert order.end_s - order.start_s < 10.0
    # facing along its route, the same preset drives the whole lap (measured 6.8 mm mean)
    _, along = run(
        {
            "world": "aal",
            "seed": 1,
            "time_limit_s": 300,
            "preset": "thesis",
            "robots": [{"name": "amiro1", "station": "Assembly 2"}],
            "orders": [{"robot": "amiro1", "to": "Assembly 2"}],
        }
    )
    assert_all_succeeded(along)
    assert 2.0 < along.orders[0].mean_xte_mm < 15.0
