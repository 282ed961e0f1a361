"""Issue 12: mutated world, scenario, launch and preset files raise only InputError.

Each test starts from a valid document, changes one thing (a value replaced by a random one of
any YAML type, a key dropped, an unknown key added), writes it as YAML and reads it back through
the public loader. Either the file still loads or the loader raises one InputError line that
names the file; any other exception (a TypeError deep in numpy, a KeyError, a UsageError for a
file) fails. Runs are derandomized and bounded.
"""

from __future__ import annotations

import copy
from importlib import resources
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from auranav.errors import InputError
from auranav.runtime.launch_file import load_launch_file
from auranav.scenario import spec as scenario_spec
from auranav.schemas.preset import load_preset_file
from auranav.world.world import World, load_world

FUZZ = settings(
    derandomize=True,
    database=None,
    deadline=None,
    max_examples=25,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)

_LEAF = (
    st.none()
    | st.booleans()
    | st.integers(-(10**12), 10**12)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=10)
    | st.sampled_from(["", "aal", "Stock 1", "thesis", "-1", "1e400", "tcp/127.0.0.1:1"])
)
VALUES = st.recursive(
    _LEAF,
    lambda inner: (
        st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=5), inner, max_size=3)
    ),
    max_leaves=6,
)


def _paths(value: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    out = [prefix]
    if isinstance(value, dict):
        for key, item in value.items():
            out += _paths(item, (*prefix, key))
    elif isinstance(value, list):
        for i, item in enumerate(value):
            out += _paths(item, (*prefix, i))
    return out


@st.composite
def mutated(draw: st.DrawFn, document: Any) -> Any:
    """``document`` with one value replaced, one key dropped or one unknown key added."""
    doc = copy.deepcopy(document)
    path = draw(st.sampled_from(_paths(doc)))
    if not path:
        return draw(VALUES)
    *head, last = path
    parent = doc
    for key in head:
        parent = parent[key]
    action = draw(st.sampled_from(["replace", "replace", "drop", "add"]))
    if action == "drop":
        del parent[last]
    elif action == "add" and isinstance(parent, dict):
        parent[draw(st.text(min_size=1, max_size=6))] = draw(VALUES)
    else:
        parent[last] = draw(VALUES)
    return doc


def _check_one_line(error: InputError, path: Path) -> None:
    text = str(error)
    assert "\n" not in text, text
    assert path.name in text or "built-in" in text or "preset" in text or "scenario" in text, text


def _load_or_input_error(load: Any, path: Path, document: Any) -> None:
    path.write_text(yaml.safe_dump(document, sort_keys=False))
    try:
        load(path)
    except InputError as error:
        _check_one_line(error, path)


def _oval(resolution_m: float = 0.01) -> dict[str, Any]:
    text = resources.files("auranav.world").joinpath("layouts", "oval.yaml").read_text("utf-8")
    doc = yaml.safe_load(text)
    doc["map"]["resolution"] = resolution_m
    return doc


@FUZZ
@given(data=st.data())
def test_mutated_world_files_raise_only_input_error(tmp_path_factory, data):
    folder = tmp_path_factory.mktemp("world")
    _load_or_input_error(load_world, folder / "w.yaml", data.draw(mutated(_oval())))


SCENARIO = {
    "name": "fuzz",
    "world": "small.yaml",
    "seed": 1,
    "time_limit_s": 60,
    "dwell_s": 1,
    "preset": {"name": "default", "overrides": {"move_robot": {"law": "heading"}}},
    "robots": [
        {"name": "a", "station": "Dock", "heading_deg": 90, "speed_mps": 0.05},
        {"name": "b", "x_m": 2.0, "y_m": 0.9, "heading_deg": 180, "facing": "route"},
    ],
    "obstacles": [{"type": "cylinder", "x_m": 1.0, "y_m": 1.0, "radius_m": 0.03}],
    "noise": {"ring_sd_ticks": 2},
    "rates": {"ring_hz": 25},
    "drive": {"max_wheel_speed_mps": 0.5},
    "orders": [{"robot": "a", "to": "Charger"}],
    "generator": {"orders_per_robot": 2},
}


@pytest.fixture(scope="module")
def small_world(tmp_path_factory) -> tuple[Path, World]:
    folder = tmp_path_factory.mktemp("small")
    path = folder / "small.yaml"
    path.write_text(yaml.safe_dump(_oval(0.005)))
    return path, load_world(path)


@FUZZ
@given(data=st.data())
def test_mutated_scenario_files_raise_only_input_error(
    small_world, tmp_path_factory, monkeypatch, data
):
    world_path, world = small_world

    def cached(spec: Any) -> World:  # the small world once, anything else as the loader does
        return world if Path(spec) == world_path else load_world(spec)

    monkeypatch.setattr(scenario_spec, "load_world", cached)
    folder = world_path.parent
    doc = data.draw(mutated(SCENARIO))
    _load_or_input_error(scenario_spec.load_scenario, folder / "s.yaml", doc)


LAUNCH = {
    "scenario": "default",
    "robots": 2,
    "seed": 3,
    "speed": 1.0,
    "data_dir": "data",
    "grace_s": 3,
    "nice": 0,
    "machines": {"local": {"hub": "tcp/127.0.0.1:7477", "connect": []}},
    "nodes": [
        {"kind": "sim"},
        {"kind": "planner", "machine": "local"},
        {"kind": "controller", "robot": "amiro1", "schemas": ["stay_on_path"], "nice": 1},
    ],
}


@FUZZ
@given(data=st.data())
def test_mutated_launch_files_raise_only_input_error(tmp_path_factory, data):
    folder = tmp_path_factory.mktemp("launch")
    _load_or_input_error(load_launch_file, folder / "fleet.yaml", data.draw(mutated(LAUNCH)))


PRESET = {
    "name": "thesis",
    "overrides": {
        "move_robot": {"law": "thesis", "speed_scale": 2.0},
        "wait_for_obstacle": {"sensors": [3, 4], "stop_ticks": 100, "release_ticks": 50},
        "perception": {"odometry_between_fixes": True},
    },
}


@settings(FUZZ, max_examples=60)
@given(data=st.data())
def test_mutated_preset_files_raise_only_input_error(tmp_path_factory, data):
    folder = tmp_path_factory.mktemp("preset")
    _load_or_input_error(load_preset_file, folder / "p.yaml", data.draw(mutated(PRESET)))
