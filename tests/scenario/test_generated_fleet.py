"""A 3-robot round on generated layouts: every order succeeds, no collision, no deadlock."""

from __future__ import annotations

from pathlib import Path

import pytest

from auranav.scenario.generated import generated_scenario
from auranav.scenario.runner import FleetRun
from auranav.world.generate import generate_layouts

LAYOUTS, _ = generate_layouts(10, seed=40, resolution_m=0.004)


@pytest.mark.slow
@pytest.mark.timeout(1800)
@pytest.mark.parametrize("layout", LAYOUTS, ids=[lay.name for lay in LAYOUTS])
def test_three_robots_do_a_round_each(layout, tmp_path: Path) -> None:
    summary = FleetRun(generated_scenario(layout, tmp_path, robots=3, seed=1)).run()
    assert summary.orders, "no orders"
    failed = [(o.robot, o.to, o.status) for o in summary.orders if o.status != "succeeded"]
    assert not failed  # a deadlock shows as orders still open at the time limit
    assert summary.collisions == 0
