"""The Optuna study of `auranav tune`: constraint, pruning, resuming, best trial, preset file.

The study logic runs here with a scripted scorer (each trial's score a known function of its
gains), so these tests are fast and exact; the real stack runs in test_tune_cli.py.
"""

from __future__ import annotations

import math

import pytest
import yaml
from optuna.trial import TrialState

from auranav.errors import InputError
from auranav.scenario.spec import parse_scenario
from auranav.schemas.config import SchemaConfig
from auranav.tune.preset_file import write_preset_file
from auranav.tune.run_score import RunScore, ScenarioScorer
from auranav.tune.search_space import TunedParameter, overrides_of, parse_parameter
from auranav.tune.study import (
    TuneTask,
    best_trial,
    feasible,
    finished_trials,
    open_study,
    run_study,
)

SCENARIO = {
    "name": "hop",
    "world": "aal",
    "robots": [{"name": "amiro1", "station": "Assembly 1"}],
    "orders": [{"robot": "amiro1", "to": "Assembly 2"}],
}
SPACE = (
    TunedParameter("move_robot", "heading_gain_per_s", 1.0, 16.0, log=True),
    TunedParameter("stay_on_path", "gain_mps", 0.01, 0.25, log=True),
)


@pytest.fixture(scope="module")
def scenario():
    return parse_scenario(SCENARIO, name="hop")


class ScriptedScorer(ScenarioScorer):
    """xte = distance of (heading gain, stay gain) from (8, 0.1) in log space; gains above
    12 /s fail the order (an infeasible region right next to good values)."""

    def __init__(self, scenario):
        super().__init__(scenario)
        self.calls: list[tuple[float, int]] = []

    def run(self, config, seed, scenario=None):
        k = config.move_robot.heading_gain_per_s
        g = config.stay_on_path.gain_mps
        self.calls.append((k, seed))
        xte = 0.5 + abs(math.log(k / 8.0)) + abs(math.log(g / 0.1)) + 0.01 * seed
        failed = 1 if k > 12.0 else 0
        return RunScore(worst_xte_mm=xte, time_s=60.0 + seed, failed_orders=failed, collisions=0)


def task(scenario, objective="xte", seeds=(1, 2)):
    fixed = {"move_robot": {"nominal_speed_mps": 0.15}, "move_to_target": {"speed_mps": 0.15}}
    return TuneTask(scenario, "default", fixed, SPACE, objective, seeds)


def test_first_trial_is_the_base_preset_and_tpe_improves_on_it(scenario, tmp_path):
    t = task(scenario)
    study = open_study(t, tmp_path / "s.db", seed=0)
    run_study(t, study, 20, scorer=ScriptedScorer(scenario))
    trials = study.get_trials()
    assert trials[0].params == {"move_robot.heading_gain_per_s": 4.0, "stay_on_path.gain_mps": 0.05}
    best = best_trial(study)
    assert best is not None and best.values[0] < trials[0].values[0] - 0.3


def test_an_order_that_fails_makes_the_trial_infeasible_not_just_worse(scenario, tmp_path):
    t = task(scenario)
    study = open_study(t, tmp_path / "s.db", seed=0)
    scorer = ScriptedScorer(scenario)
    run_study(t, study, 25, scorer=scorer)
    failing = [tr for tr in study.get_trials() if tr.params["move_robot.heading_gain_per_s"] > 12.0]
    assert failing, "the sampler never tried the infeasible region"
    for tr in failing:
        assert tr.constraints == {"violations": 1.0}
        assert not feasible(tr)
        assert len(tr.user_attrs["runs"]) == 1  # its second seed was not run
    best = best_trial(study)
    assert best.params["move_robot.heading_gain_per_s"] <= 12.0


def test_bad_trials_are_pruned_after_their_first_seed(scenario, tmp_path):
    t = task(scenario, seeds=(1, 2, 3))
    study = open_study(t, tmp_path / "s.db", seed=3)
    scorer = ScriptedScorer(scenario)
    run_study(t, study, 20, scorer=scorer)
    pruned = [tr for tr in study.get_trials() if tr.state is TrialState.PRUNED]
    assert pruned
    assert all(len(tr.user_attrs["runs"]) < 3 for tr in pruned)
    assert len(scorer.calls) < 3 * 20


def test_the_study_resumes_from_its_sqlite_file(scenario, tmp_path):
    t = task(scenario)
    path = tmp_path / "s.db"
    first = open_study(t, path, seed=0)
    assert run_study(t, first, 4, scorer=ScriptedScorer(scenario)) == 4
    again = open_study(t, path, seed=0)
    assert len(finished_trials(again)) == 4
    assert run_study(t, again, 4, scorer=ScriptedScorer(scenario)) == 0  # nothing missing
    assert run_study(t, again, 6, scorer=ScriptedScorer(scenario)) == 2
    assert len(finished_trials(open_study(t, path, seed=0))) == 6
    with pytest.raises(InputError, match=r"another task \(differs in train_seeds\)"):
        open_study(task(scenario, seeds=(5,)), path, seed=0)


def test_both_objectives_pick_a_pareto_trial(scenario, tmp_path):
    t = task(scenario, objective="both")
    study = open_study(t, tmp_path / "s.db", seed=0)
    run_study(t, study, 8, scorer=ScriptedScorer(scenario))
    best = best_trial(study)
    assert best is not None and len(best.values) == 2 and feasible(best)


def test_parameters_and_overrides():
    p = parse_parameter("move_robot.heading_gain_per_s=2:9:log")
    assert (p.part, p.field, p.low, p.high, p.log) == (
        "move_robot",
        "heading_gain_per_s",
        2,
        9,
        True,
    )
    with pytest.raises(InputError, match="expected part.field=LOW:HIGH"):
        parse_parameter("heading=2:9")
    with pytest.raises(InputError, match="low < high"):
        parse_parameter("a.b=3:1")
    with pytest.raises(InputError, match="unknown preset field 'move_robot.nope'"):
        TunedParameter("move_robot", "nope", 0.1, 1.0).check(SchemaConfig())
    assert overrides_of({"a.x": 1.0, "b.y": 2.0}, {"a": {"z": 3}}) == {
        "a": {"z": 3, "x": 1.0},
        "b": {"y": 2.0},
    }


def test_the_preset_file_is_a_scenario_preset(scenario, tmp_path):
    overrides = {"move_robot": {"heading_gain_per_s": 6.25, "nominal_speed_mps": 0.15}}
    path = write_preset_file(tmp_path / "p.yaml", "default", overrides, ["made by a test"])
    text = path.read_text()
    assert text.startswith("# made by a test\n")
    doc = yaml.safe_load(text)
    assert doc == {"name": "default", "overrides": overrides}
    loaded = parse_scenario({**SCENARIO, "preset": doc}, name="hop")
    assert loaded.schema_config.move_robot.heading_gain_per_s == 6.25
    with pytest.raises(InputError, match="must name a .yaml"):
        write_preset_file(tmp_path / "p.txt", "default", overrides)
