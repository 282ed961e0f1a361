"""The issue's hand-drawn, hand-tagged track end to end: three robots, three orders each.

The same run as ``auranav run`` on a scenario file naming the drawn world (seed 2): every
order succeeds, no collision.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from issue_track import write_world

from auranav.scenario.runner import FleetRun
from auranav.scenario.spec import load_scenario

SCENARIO = {
    "name": "issue11",
    "world": "issue11.yaml",
    "seed": 2,
    "time_limit_s": 900,
    "dwell_s": 5,
    "preset": "default",
    "robots": [
        {"name": "amiro1", "station": "Stock 1"},
        {"name": "amiro2", "station": "Assembly A"},
        {"name": "amiro3", "station": "Stock 2"},
    ],
    "generator": {"orders_per_robot": 3},
}


@pytest.mark.slow
@pytest.mark.timeout(1800)
def test_three_robots_run_the_hand_drawn_track(tmp_path: Path) -> None:
    write_world(tmp_path)
    path = tmp_path / "run.yaml"
    path.write_text(yaml.safe_dump(SCENARIO, sort_keys=False))
    summary = FleetRun(load_scenario(path)).run()
    assert len(summary.orders) == 9
    assert [o.status for o in summary.orders] == ["succeeded"] * 9
    assert summary.collisions == 0
