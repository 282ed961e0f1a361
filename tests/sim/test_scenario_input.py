from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from sim_floors import line_floor

from auranav.errors import InputError
from auranav.fields.grid_frame import GridFrame
from auranav.sim.obstacles import BoxObstacle, CylinderObstacle
from auranav.sim.scenario_input import parse_sim_scenario, read_sim_scenario


@dataclass(frozen=True)
class _Tag:
    id: int
    x_m: float
    y_m: float
    station: str | None = None


@dataclass(frozen=True)
class _World:
    image: np.ndarray
    frame: GridFrame
    tags: tuple[_Tag, ...]


def _loader(name: str) -> _World:
    if name != "tiny":
        raise InputError(f"unknown world {name!r}")
    floor = line_floor()
    return _World(floor.image, floor.frame, (_Tag(1000, 0.5, 1.0, "Stock 1"), _Tag(1001, 1.5, 1.0)))


BASE = {
    "world": "tiny",
    "seed": 4,
    "robots": [
        {"name": "amiro1", "station": "stock_1", "heading_deg": 90},
        {"name": "amiro2", "tag": 1001},
        {"name": "amiro3", "x_m": 1.0, "y_m": 0.5, "heading_deg": -90},
    ],
    "obstacles": [
        {
            "type": "box",
            "name": "crate",
            "x_m": 1.0,
            "y_m": 1.5,
            "length_m": 0.2,
            "width_m": 0.1,
            "yaw_deg": 30,
        },
        {"type": "cylinder", "name": "pole", "x_m": 0.3, "y_m": 0.3, "radius_m": 0.03},
    ],
    "noise": False,
    "rates": {"ring_hz": 50},
    "collisions": "continue",
}


def test_parses_robots_obstacles_and_config() -> None:
    scenario = parse_sim_scenario(BASE, loader=_loader)
    a, b, c = scenario.robots
    assert (a.x_m, a.y_m, a.heading_rad) == (0.5, 1.0, pytest.approx(np.pi / 2))
    assert (b.x_m, b.y_m) == (1.5, 1.0)
    assert c.heading_rad == pytest.approx(-np.pi / 2)
    box, pole = scenario.obstacles
    assert isinstance(box, BoxObstacle) and box.yaw_rad == pytest.approx(np.pi / 6)
    assert isinstance(pole, CylinderObstacle)
    assert not scenario.config.noise.enabled
    assert scenario.config.rates.ring_hz == 50 and scenario.config.on_collision == "continue"
    sim = scenario.build_sim()
    obs, _ = sim.reset(seed=scenario.seed)
    assert obs["rfid"][0] == (1000,)


def test_reads_a_yaml_file(tmp_path: Path) -> None:
    path = tmp_path / "s.yaml"
    path.write_text(
        "world: tiny\nrobots:\n  - {name: r, station: '1000'}\nnoise: {ring_sd_ticks: 2}\n"
    )
    scenario = read_sim_scenario(path, loader=_loader)
    assert scenario.robots[0].x_m == 0.5 and scenario.config.noise.ring_sd_ticks == 2


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"robots": []}, "'robots' must be a non-empty list"),
        (
            {"robots": [{"name": "r", "station": "Assembly 9"}]},
            "unknown station 'Assembly 9'; stations: Stock 1",
        ),
        ({"robots": [{"name": "r", "x_m": 1.0}]}, "exactly one of"),
        ({"robots": [{"name": "r", "tag": 5}]}, "unknown tag 5"),
        ({"obstacles": [{"type": "cone"}]}, "'type' must be 'box' or 'cylinder'"),
        (
            {"obstacles": [{"type": "cylinder", "x_m": 1, "y_m": 1, "radius_m": "big"}]},
            r"'obstacles\[0\].radius_m' must be a number, got 'big'",
        ),
        ({"rates": {"ring_hz": -1}}, "'rates.ring_hz' must be a positive number, got -1"),
        ({"rates": {"ring": 25}}, "unknown key 'ring' in 'rates'"),
        ({"collisions": "bounce"}, "'collisions' must be"),
        ({"colour": "red"}, "unknown key 'colour'"),
        ({"seed": -3}, "'seed' must be an integer >= 0, got -3"),
        # issue 12: booleans are not numbers, strings are not numbers, one line with the key path
        ({"seed": True}, "'seed' must be an integer, got True"),
        ({"drive": {"max_wheel_speed_mps": True}}, "'drive.max_wheel_speed_mps' must be a number"),
        ({"noise": {"ring_sd_ticks": "x"}}, "'noise.ring_sd_ticks' must be a number, got 'x'"),
        ({"robots": [{"name": "r", "station": 1.5}]}, r"'robots\[0\].station' must be"),
    ],
)
def test_bad_scenarios_name_the_problem(change: dict[str, object], message: str) -> None:
    with pytest.raises(InputError, match=message) as info:
        parse_sim_scenario({**BASE, **change}, where="s.yaml", loader=_loader)
    assert str(info.value).startswith("s.yaml: ") and "\n" not in str(info.value)


def test_bad_yaml_file(tmp_path: Path) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text("world: [unclosed\n")
    with pytest.raises(InputError, match="not valid YAML"):
        read_sim_scenario(path, loader=_loader)
    with pytest.raises(InputError, match="cannot read scenario"):
        read_sim_scenario(tmp_path / "missing.yaml", loader=_loader)


def test_default_loader_reads_the_built_in_world() -> None:
    scenario = parse_sim_scenario(
        {
            "world": "aal",
            "robots": [{"name": "amiro1", "station": "assembly-2", "heading_deg": -90}],
        }
    )
    robot = scenario.robots[0]
    assert (robot.x_m, robot.y_m) == pytest.approx((1.81, 3.6171), abs=1e-3)
    obs, _ = scenario.build_sim().reset(seed=0)
    assert obs["rfid"] == ((20,),)
