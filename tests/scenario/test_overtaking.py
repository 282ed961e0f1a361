"""Overtaking on the transit loop (issue 6, "Traffic"): obstacles, stopped and slow robots.

avoid-obstacle with the 0.15 m transit band passes an obstacle on, left or right of the line and
returns to it, also at the balance of eq. 6.1's two sides (1-2 cm left of the line), where the
default preset's committed side keeps the vector from cancelling (it stopped there, 'blocked',
before); an obstacle across the whole band stops the robot (the
last-resort guard and the blocked test of avoid-obstacle) and the order fails with "blocked"
well inside its time limit. A stopped robot, and a slow one (0.04 m/s), are overtaken.
Every run is the whole stack on a SimClock, about 1-2 s of wall time each on the shared machine.
"""

from __future__ import annotations

import numpy as np
import pytest

from auranav.planning.config import PlanningConfig
from auranav.scenario.runner import FleetRun
from auranav.scenario.spec import parse_scenario
from auranav.scenario.summary import RunSummary

pytestmark = pytest.mark.slow  # whole fleet runs: deselect with -m 'not slow'

LOOP_Y_M = 1.9647  # bottom edge of the transit loop, travel +x (left of travel is +y)
OBSTACLE_X_M = 3.2
ROBOT_RADIUS_M = 0.0495
START = {"name": "amiro1", "x_m": 2.7, "y_m": LOOP_Y_M, "heading_deg": 0}


def run(data: dict, **kwargs) -> tuple[FleetRun, RunSummary]:
    fleet = FleetRun(parse_scenario({"world": "aal", "seed": 5, **data}, name="test"), **kwargs)
    return fleet, fleet.run()


@pytest.mark.parametrize(
    ("offset_m", "radius_m"),
    [
        (0.0, 0.03),  # on the centre line
        (0.0, 0.05),
        (0.03, 0.05),  # left of the line
        (-0.03, 0.05),  # right of it
        (0.05, 0.05),
    ],
)
def test_issue_6_an_obstacle_anywhere_across_the_loop_is_overtaken(offset_m, radius_m) -> None:
    y_m = LOOP_Y_M + offset_m
    fleet, summary = run(
        {
            "time_limit_s": 70,
            "robots": [START],
            "obstacles": [
                {
                    "type": "cylinder",
                    "name": "o",
                    "x_m": OBSTACLE_X_M,
                    "y_m": y_m,
                    "radius_m": radius_m,
                }
            ],
            "orders": [{"robot": "amiro1", "to": "Assembly 1"}],
        }
    )
    (order,) = summary.orders
    assert order.status == "succeeded", order.reason
    assert summary.collisions == 0, summary.events
    pose = fleet.rig.tracks()[0].pose
    gap = np.hypot(pose[:, 0] - OBSTACLE_X_M, pose[:, 1] - y_m) - radius_m - ROBOT_RADIUS_M
    assert gap.min() > 0.005  # never closer than 5 mm
    bottom = (pose[:, 1] < LOOP_Y_M + 0.3) & (pose[:, 0] < 4.15)  # straight bottom edge
    assert (pose[bottom, 0] > OBSTACLE_X_M + 0.2).any()  # drove past it along the loop
    assert np.abs(pose[bottom, 1] - LOOP_Y_M).max() < 0.15  # inside the transit band
    back = bottom & (pose[:, 0] > 3.7) & (pose[:, 0] < 4.1)  # before the corner
    assert back.any() and np.abs(pose[back, 1] - LOOP_Y_M).max() < 0.01  # back on the line


@pytest.mark.parametrize(("seed", "offset_m", "radius_m"), [(3, 0.01, 0.04), (1, 0.02, 0.03)])
def test_issue_6_at_the_balance_of_the_two_sides_the_robot_passes_without_touching(
    seed, offset_m, radius_m
) -> None:
    # 1-2 cm left of the line alpha_4 = 1.5 alpha_3 is cancelled by the obstacle's offset: eq.
    # 6.1 alone hesitates, and on these seeds the robot met the obstacle head-on (it touched it
    # before the guard, then the guard stopped it 'blocked'). The committed side passes it.
    y_m = LOOP_Y_M + offset_m
    fleet, summary = run(
        {
            "seed": seed,
            "time_limit_s": 70,
            "robots": [START],
            "obstacles": [
                {
                    "type": "cylinder",
                    "name": "o",
                    "x_m": OBSTACLE_X_M,
                    "y_m": y_m,
                    "radius_m": radius_m,
                }
            ],
            "orders": [{"robot": "amiro1", "to": "Assembly 1"}],
        }
    )
    (order,) = summary.orders
    assert summary.collisions == 0, summary.events
    assert order.status == "succeeded", order.reason
    assert order.end_s - order.start_s < 60
    pose = fleet.rig.tracks()[0].pose
    gap = np.hypot(pose[:, 0] - OBSTACLE_X_M, pose[:, 1] - y_m) - radius_m - ROBOT_RADIUS_M
    assert gap.min() > 0.003


def test_issue_6_a_stopped_robot_on_the_loop_is_overtaken() -> None:
    # amiro2 stands on the line with no orders (robots on the loop stay: transit overtakes)
    _, summary = run(
        {
            "time_limit_s": 70,
            "robots": [
                START,
                {"name": "amiro2", "x_m": OBSTACLE_X_M, "y_m": LOOP_Y_M, "heading_deg": 0},
            ],
            "orders": [{"robot": "amiro1", "to": "Assembly 1"}],
        }
    )
    (order,) = summary.orders
    assert order.status == "succeeded", order.reason
    assert summary.collisions == 0, summary.events
    assert summary.overtakes > 0
    assert summary.min_separation_m is not None and summary.min_separation_m > 2 * ROBOT_RADIUS_M


def test_issue_6_a_slow_robot_ahead_on_the_loop_is_overtaken() -> None:
    # amiro2 drives at 0.04 m/s (speed_mps), 0.4 m ahead of amiro1 (0.1 m/s), same station
    _, summary = run(
        {
            "time_limit_s": 150,
            "robots": [
                START,
                {
                    "name": "amiro2",
                    "x_m": START["x_m"] + 0.4,
                    "y_m": LOOP_Y_M,
                    "heading_deg": 0,
                    "speed_mps": 0.04,
                },
            ],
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
    assert summary.collisions == 0, summary.events
    assert summary.overtakes > 0
    assert summary.min_separation_m is not None and summary.min_separation_m > 2 * ROBOT_RADIUS_M


def test_issue_6_a_loop_blocked_across_the_band_fails_blocked_without_collision() -> None:
    fleet, summary = run(
        {
            "time_limit_s": 90,
            "robots": [START],
            "obstacles": [
                {
                    "type": "box",
                    "name": "wall",
                    "x_m": OBSTACLE_X_M,
                    "y_m": LOOP_Y_M,
                    "length_m": 0.05,
                    "width_m": 0.4,
                }
            ],
            "orders": [{"robot": "amiro1", "to": "Assembly 1"}],
        },
        planning=PlanningConfig(time_limit_s=60),
    )
    (order,) = summary.orders
    assert order.status == "failed"
    assert order.reason.startswith("avoid_obstacle ")
    assert ": blocked: obstacle about 0.0" in order.reason
    assert order.reason.endswith("no way round inside the band (after 1 re-plan)")
    assert order.end_s - order.start_s < 30  # two blocked tries of 4 s, far below 60 s
    assert summary.collisions == 0, summary.events
    assert summary.sim_time_s < 60
    pose = fleet.rig.tracks()[0].pose
    assert pose[:, 0].max() < OBSTACLE_X_M - 0.025 - ROBOT_RADIUS_M  # stopped before the wall
