"""The planning layer's settings are validated models like every other configuration."""

from __future__ import annotations

from dataclasses import replace

import pytest

from auranav.errors import InputError
from auranav.planning.config import PlanningConfig, TrafficConfig
from auranav.validation import validate


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"time_limit_s": True}, r"PlanningConfig.time_limit_s must be a number, got True"),
        ({"tick_rate_hz": "10"}, r"PlanningConfig.tick_rate_hz must be a number, got '10'"),
        ({"stall_window_s": 0.0}, r"PlanningConfig.stall_window_s must be a positive number"),
        ({"pose_max_age_s": float("nan")}, r"pose_max_age_s must be a finite number"),
        ({"replan_budget": -1}, r"PlanningConfig.replan_budget must be an integer >= 0, got -1"),
        ({"escapes_per_leg": 1.5}, r"PlanningConfig.escapes_per_leg must be an integer"),
    ],
)
def test_planning_config_refuses_bad_values_with_the_field_named(change, message) -> None:
    with pytest.raises(InputError, match=message):
        PlanningConfig(**change)
    with pytest.raises(InputError, match=message):  # replace validates the same way
        replace(PlanningConfig(), **change)


def test_traffic_config_checks_its_fields_and_the_slow_share() -> None:
    with pytest.raises(InputError, match=r"TrafficConfig.headway_m must be a number, got False"):
        TrafficConfig(headway_m=False)
    with pytest.raises(InputError, match=r"slow_fraction must be in \(0, 1\), got 1.0"):
        TrafficConfig(slow_fraction=1.0)
    assert TrafficConfig(headway_m=1).headway_m == 1.0  # an integer is a number


def test_planning_config_reads_from_a_file_with_the_key_path_named() -> None:
    config = validate(PlanningConfig, {"time_limit_s": 60, "replan_budget": 0}, where="f.yaml")
    assert (config.time_limit_s, config.replan_budget) == (60.0, 0)
    with pytest.raises(InputError, match=r"f.yaml: unknown key 'time_limit' in 'planning'"):
        validate(PlanningConfig, {"time_limit": 60}, where="f.yaml", at="planning")
