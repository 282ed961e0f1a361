"""Held-out runs of `auranav tune`: seeds of the tuned scenario and generated worlds."""

from __future__ import annotations

import pytest

from auranav.scenario.spec import parse_scenario
from auranav.schemas.config import SchemaConfig
from auranav.tune.holdout import (
    WORLD_TIME_LIMIT_S,
    HoldoutRun,
    holdout_table,
    score_holdout,
    seed_runs,
    world_runs,
)
from auranav.tune.run_score import RunScore, ScenarioScorer
from auranav.world.generate import generate_layout


class RecordingScorer(ScenarioScorer):
    """Scores a run by its seed and world (no simulation); seed 13 fails its order."""

    def __init__(self, scenario):
        super().__init__(scenario)
        self.calls: list[tuple[float, int, str]] = []

    def run(self, config, seed, scenario=None):
        where = (scenario or self.scenario).name
        self.calls.append((config.move_robot.heading_gain_per_s, seed, where))
        xte = config.move_robot.heading_gain_per_s / 10 + seed / 1000
        return RunScore(xte, 50.0 + seed % 7, failed_orders=int(seed == 13), collisions=0)


@pytest.fixture(scope="module")
def hop():
    return parse_scenario(
        {
            "name": "hop",
            "world": "aal",
            "robots": [{"name": "amiro1", "station": "Assembly 1"}],
            "orders": [{"robot": "amiro1", "to": "Assembly 2"}],
        },
        name="hop",
    )


def test_generated_worlds_are_the_generators_layouts_with_a_round_for_one_robot(tmp_path):
    runs, rejected = world_runs(2, 1000, tmp_path)
    assert len(runs) == 2
    seeds = [r.seed for r in runs]
    assert seeds == sorted(seeds) and seeds[0] >= 1000
    assert seeds[-1] - 1000 + 1 == len(runs) + rejected  # every draw either kept or skipped
    for run in runs:
        layout = generate_layout(run.seed)
        scenario = run.scenario
        assert scenario is not None
        assert run.label == layout.name == scenario.name.split(" ")[0]
        assert len(scenario.robots) == 1 and scenario.time_limit_s == WORLD_TIME_LIMIT_S
        stations = {t.station for t in layout.tags if t.station}
        assert scenario.orders and all(o.to in stations for o in scenario.orders)
        assert {t.station for t in scenario.world.stations} == stations
    assert world_runs(0, 1000, tmp_path) == ([], 0)


def test_every_preset_makes_every_run_and_the_table_marks_failures(hop):
    scorer = RecordingScorer(hop)
    other = parse_scenario({**_hop_data(), "name": "elsewhere"}, name="elsewhere")
    runs = [*seed_runs([11, 13]), HoldoutRun("elsewhere", 40, other)]
    base = SchemaConfig.preset("default")
    fast = base.with_overrides({"move_robot": {"heading_gain_per_s": 8.0}})
    rows = score_holdout(scorer, [("default", base), ("fast", fast)], runs)
    assert scorer.calls == [
        (4.0, 11, "hop"),
        (4.0, 13, "hop"),
        (4.0, 40, "elsewhere"),
        (8.0, 11, "hop"),
        (8.0, 13, "hop"),
        (8.0, 40, "elsewhere"),
    ]
    assert [r.label for r in rows] == ["default", "fast"]
    assert not rows[0].feasible
    assert rows[1].mean_xte_mm == pytest.approx(0.8 + (11 + 13 + 40) / 3000)
    table = holdout_table(rows).splitlines()
    assert table[0].startswith("| preset | seed 11 | seed 13 | elsewhere | mean xte mm |")
    assert table[3].startswith("| fast | 0.81 | FAIL (0.81) | 0.84 | 0.82 |")
    assert table[3].endswith("| no |")


def _hop_data():
    return {
        "world": "aal",
        "robots": [{"name": "amiro1", "station": "Assembly 1"}],
        "orders": [{"robot": "amiro1", "to": "Assembly 2"}],
    }
