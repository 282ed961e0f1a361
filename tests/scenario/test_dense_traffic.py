"""Dense fleets (issue 10): robots follow robots, pass only what stands, park when they fail.

Whole-stack runs on a SimClock (deterministic for a seed), marked slow like the other whole-fleet
runs (CI runs them; the fast set does not).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from auranav.planning.config import PlanningConfig
from auranav.planning.messages import OrderStatus
from auranav.scenario.runner import FleetRun
from auranav.scenario.spec import load_scenario, parse_scenario, with_robot_count
from auranav.scenario.summary import RunSummary

LOOP_Y_M = 1.9647  # bottom edge of the AAL's transit loop, travel +x
ROBOT_DIAMETER_M = 0.099


def run(data: dict, **kwargs) -> tuple[FleetRun, RunSummary]:
    fleet = FleetRun(parse_scenario({"world": "aal", "seed": 5, **data}, name="test"), **kwargs)
    return fleet, fleet.run()


def on_loop(name: str, x_m: float, **extra: object) -> dict:
    return {"name": name, "x_m": x_m, "y_m": LOOP_Y_M, "heading_deg": 0, **extra}


@pytest.mark.slow
@pytest.mark.timeout(1800)  # a minute or two of wall time on an idle machine, more when loaded
def test_a_moving_robot_is_followed_while_a_stopped_one_is_overtaken() -> None:
    # amiro1 starts 0.3 m behind amiro2, both at the nominal speed to Assembly 1; amiro3 stands
    # on the loop ahead of them without orders (a broken-down robot)
    fleet, summary = run(
        {
            "time_limit_s": 120,
            "robots": [on_loop("amiro1", 2.55), on_loop("amiro2", 2.85), on_loop("amiro3", 3.35)],
            "orders": [
                {"robot": "amiro1", "to": "Assembly 1"},
                {"robot": "amiro2", "to": "Assembly 1"},
            ],
        }
    )
    assert all(o.status == "succeeded" for o in summary.orders), [o.reason for o in summary.orders]
    assert summary.collisions == 0, summary.events
    pairs = {(p.passer, p.passed) for p in summary.passes}
    assert ("amiro2", "amiro3") in pairs and ("amiro1", "amiro3") in pairs
    assert ("amiro1", "amiro2") not in pairs  # followed, never passed
    assert summary.activity["amiro1"]["following"] > 1.0
    assert 0.1 < summary.largest_pass_offset_m <= 0.15
    assert summary.min_separation_m > ROBOT_DIAMETER_M


@pytest.mark.slow
@pytest.mark.timeout(1800)
def test_a_robot_at_0_06_mps_is_overtaken_inside_the_band() -> None:
    # slower than slow_fraction (0.7) of the nominal 0.1 m/s on its own: passed, not followed
    _, summary = run(
        {
            "time_limit_s": 150,
            "robots": [on_loop("amiro1", 2.7), on_loop("amiro2", 3.1, speed_mps=0.06)],
            "orders": [
                {"robot": "amiro1", "to": "Assembly 1"},
                {"robot": "amiro2", "to": "Assembly 1"},
            ],
        }
    )
    first, second = summary.orders
    assert first.status == "succeeded", first.reason
    assert second.status == "succeeded", second.reason
    assert first.end_s < second.end_s  # amiro1 got there first: it passed the slow one
    assert [(p.passer, p.passed) for p in summary.passes] == [("amiro1", "amiro2")]
    assert summary.collisions == 0, summary.events
    assert summary.min_separation_m > ROBOT_DIAMETER_M


@pytest.mark.slow
@pytest.mark.timeout(1800)
def test_a_robot_whose_order_failed_parks_off_the_loop() -> None:
    # the order's time limit (8 s) ends it on the loop; the robot is re-localised from its
    # pose and parks on a one-way side loop's station nobody needs
    fleet, summary = run(
        {
            "time_limit_s": 200,
            "robots": [on_loop("amiro1", 2.2)],
            "orders": [{"robot": "amiro1", "to": "Assembly 1"}],
        },
        planning=PlanningConfig(time_limit_s=8),
    )
    (order,) = summary.orders
    assert order.status == "failed" and "time limit of 8 s" in order.reason
    fleet.rig.run(
        lambda: fleet.mission.idle("amiro1") and fleet.rig.clock.now_s() > 10, time_limit_s=150
    )
    where = fleet.parked["amiro1"]
    assert where.startswith("parks on ") and "where its order failed" in where, where
    parking = fleet.mission.orders[-1]
    assert parking.status is OrderStatus.SUCCEEDED, parking.reason
    station = fleet.path_sequencer.resolve(where.split(" (")[0].removeprefix("parks on "))
    x, y = fleet.traffic.position("amiro1") or (math.nan, math.nan)
    tag = fleet.scenario.world.tag(station)
    assert math.hypot(x - tag.x_m, y - tag.y_m) < 0.05


@pytest.mark.slow
@pytest.mark.timeout(7200)
def test_ten_robots_on_the_assembly_line_every_order_succeeds_without_collision() -> None:
    scenario = with_robot_count(load_scenario("default"), 10)
    orders = [o for o in scenario.orders if o.robot in {r.name for r in scenario.robots}]
    # one order per robot keeps the run short enough for CI; the benchmark drives full rounds
    first = {}
    for order in orders:
        first.setdefault(order.robot, order)
    from dataclasses import replace

    scenario = replace(scenario, orders=tuple(first.values()))
    fleet = FleetRun(scenario)
    summary = fleet.run()
    assert len(summary.orders) == 10
    assert all(o.status == "succeeded" for o in summary.orders), [
        (o.robot, o.reason) for o in summary.orders if o.status != "succeeded"
    ]
    assert summary.collisions == 0, summary.events
    assert summary.deadlocks.get("unresolved", 0) == 0
    assert np.isfinite(summary.throughput_per_h) and summary.throughput_per_h > 0
