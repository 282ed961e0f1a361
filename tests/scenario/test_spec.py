import math

import pytest

from auranav.errors import InputError, UsageError
from auranav.scenario.spec import BUILTIN_SCENARIOS, load_scenario, parse_scenario, with_robot_count


def test_builtins_load_with_headings_along_their_routes():
    for name in BUILTIN_SCENARIOS:
        assert load_scenario(name).orders
    lap = load_scenario("thesis_lap")
    (robot,) = lap.robots
    # Assembly 2's side loop runs right to left at the station; the thesis run starts backwards
    assert math.cos(robot.heading_rad) == pytest.approx(1.0, abs=1e-3)
    stock = load_scenario("thesis-stock")
    assert math.sin(stock.robots[0].heading_rad) == pytest.approx(1.0, abs=1e-3)  # up the spur


def test_generator_is_seeded_and_gives_each_robot_a_round():
    a, b = load_scenario("default"), load_scenario("default")
    assert a.orders == b.orders
    targets = [o.to for o in a.orders_of("amiro1")]
    assert len(targets) == 4 and len(set(targets)) == 4 and "Stock 1" not in targets


def test_robot_count_places_stations_first_then_the_loop():
    s = with_robot_count(load_scenario("default"), 8)
    names = [r.name for r in s.robots]
    assert names == [f"amiro{k}" for k in range(1, 9)]
    loop = s.robots[5:]
    for i, p in enumerate(loop):
        for q in loop[i + 1 :]:
            assert math.hypot(p.x_m - q.x_m, p.y_m - q.y_m) >= 0.3
    assert {o.robot for o in s.orders} == set(names)


@pytest.mark.parametrize(
    ("data", "match"),
    [
        ({"world": "aal", "robots": [{"name": "a", "station": "Mars"}]}, "unknown station 'Mars'"),
        (
            {"world": "aal", "robots": [{"name": "a", "station": "Stock 1"}], "preset": "fast"},
            "unknown schema preset 'fast'",
        ),
        (
            {"world": "aal", "robots": [{"name": "a", "station": "Stock 1"}], "time_limit_s": -1},
            "'time_limit_s' must be a positive number, got -1",
        ),
        (
            {"world": "aal", "robots": [{"name": "a", "station": "Stock 1", "facing": "up"}]},
            "'facing' must be 'route' or 'away', got 'up'",
        ),
        (
            {
                "world": "aal",
                "robots": [{"name": "a", "station": "Stock 1"}],
                "orders": [{"robot": "b", "to": "Testing"}],
            },
            "robot 'b' is not in robots",
        ),
        (
            {
                "world": "aal",
                "robots": [{"name": "a", "station": "Stock 1"}],
                "generator": {"orders_per_robot": 0},
            },
            "orders_per_robot must be an integer >= 1",
        ),
        (
            {"world": "aal", "robots": [{"name": "a", "station": "Stock 1"}], "speed": 3},
            "unknown keys \\['speed'\\]",
        ),
        (
            {"world": "aal", "robots": [{"name": "a", "station": "Stock 1", "speed_mps": 0}]},
            r"robots\[0\]: 'speed_mps' must be a speed in m/s > 0 and at most the preset's "
            r"nominal 0.1 m/s, got 0",
        ),
        (
            {"world": "aal", "robots": [{"name": "a", "station": "Stock 1", "speed_mps": 0.3}]},
            r"robots\[0\]: 'speed_mps' .* at most the preset's nominal 0.1 m/s, got 0.3",
        ),
        (
            {"world": "aal", "robots": [{"name": "a", "station": "Stock 1", "speed_mps": "slow"}]},
            r"robots\[0\]: 'speed_mps' must be a speed in m/s > 0 .* got 'slow'",
        ),
        (
            {"world": "aal", "robots": [{"name": "a", "station": "Stock 1", "speed_mps": True}]},
            r"robots\[0\]: 'speed_mps' must be a speed in m/s > 0 .* got True",
        ),
    ],
)
def test_bad_scenarios_fail_with_one_clear_line(data, match, tmp_path):
    with pytest.raises(InputError, match=match) as info:
        parse_scenario(data, source=tmp_path / "s.yaml")
    assert "\n" not in str(info.value) and "s.yaml" in str(info.value)


def test_unknown_scenario_lists_the_builtins():
    with pytest.raises(
        UsageError, match="default, thesis_lap, thesis_stock, route_lap, route_stock"
    ):
        load_scenario("nope")


def test_a_robot_speed_lowers_only_that_robots_move_robot_speed():
    from auranav.scenario.spec import nominal_speed_mps

    robots = [
        {"name": "a", "station": "Stock 1", "speed_mps": 0.04},
        {"name": "b", "station": "Testing"},
    ]
    s = parse_scenario({"world": "aal", "robots": robots})
    assert s.robot_speeds_mps == {"a": 0.04}
    assert s.schema_config_of("a").move_robot.nominal_speed_mps == 0.04
    assert s.schema_config_of("a").move_to_target == s.schema_config.move_to_target
    assert s.schema_config_of("b") is s.schema_config
    assert nominal_speed_mps(s.schema_config) == 0.1
    thesis = parse_scenario({"world": "aal", "robots": robots, "preset": "thesis"})
    slow = thesis.schema_config_of("a")
    assert nominal_speed_mps(slow) == pytest.approx(0.04)
    assert slow.move_robot.speed_scale == pytest.approx(0.04 / 0.1125)
    assert with_robot_count(s, 2).robot_speeds_mps == {}  # --robots: every robot at the preset's
