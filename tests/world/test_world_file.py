from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from drawn import TAGS, write_world

from auranav.errors import InputError, UsageError
from auranav.world.world import (
    BUILTIN_WORLDS,
    World,
    load_world,
    normalise_station_name,
    resolve_station,
)


def test_builtins_load_with_their_tags() -> None:
    for name in BUILTIN_WORLDS:
        world = load_world(name)
        assert world.image.dtype == np.uint8 and world.image.shape == world.frame.shape
        assert world.stations and world.source is None and world.layout is not None
    aal = load_world("AAL")
    assert aal.frame.shape == (2000, 2000) and aal.frame.resolution_m == 0.0025
    assert len(aal.tags) == 21 and len(aal.stations) == 5
    assert aal.tag(1002).station is None  # the Stock 1 gateway is 1002, not the original's 1003
    with pytest.raises(InputError, match="no tag 1003"):
        aal.tag(1003)


def test_unknown_world_lists_the_builtins() -> None:
    with pytest.raises(UsageError, match=r"unknown world 'mars'.*aal, oval"):
        load_world("mars")
    with pytest.raises(InputError, match="does not exist"):
        load_world("missing/world.yaml")


def test_station_names_match_case_space_underscore_dash_and_id(aal_world: World) -> None:
    for spelling in ("Stock 1", "stock_1", "STOCK-1", "  stock   1 ", 1000, "1000"):
        assert resolve_station(aal_world, spelling).id == 1000
    assert normalise_station_name("Assembly__2") == "assembly 2"
    with pytest.raises(UsageError, match=r"unknown station 'stock 3'.*Stock 1 \(1000\)"):
        resolve_station(aal_world, "stock 3")
    with pytest.raises(UsageError, match="unknown station '1001'"):
        resolve_station(aal_world, 1001)  # a fork tag, not a station


def test_image_world_file_relative_path_and_hash(tmp_path: Path) -> None:
    path = write_world(tmp_path / "a")
    world = load_world(path)
    assert world.source == path and world.direction == "cw" and world.layout is None
    assert world.line_mask.sum() > 1000
    again = load_world(write_world(tmp_path / "b"))
    assert again.content_hash == world.content_hash  # same content, other folder
    moved = [dict(t, x=t["x"] + 0.001) if t["id"] == 30 else t for t in TAGS]
    assert load_world(write_world(tmp_path / "c", tags=moved)).content_hash != world.content_hash
    assert (
        load_world(write_world(tmp_path / "d", direction="ccw")).content_hash != world.content_hash
    )


def _edit(path: Path, **changes: object) -> Path:
    spec = yaml.safe_load(path.read_text())
    for key, value in changes.items():
        if key.startswith("map_"):
            spec["map"][key[4:]] = value
        else:
            spec[key] = value
    path.write_text(yaml.safe_dump(spec))
    return path


def test_world_file_errors_name_the_problem(tmp_path: Path) -> None:
    path = write_world(tmp_path)
    with pytest.raises(InputError, match="direction must be 'ccw' or 'cw', got 'up'"):
        load_world(_edit(write_world(tmp_path / "1"), direction="up"))
    with pytest.raises(InputError, match=r"map image .*nothere.png does not exist"):
        load_world(_edit(write_world(tmp_path / "2"), map_image="nothere.png"))
    (tmp_path / "junk.png").write_bytes(b"not a png at all")
    with pytest.raises(InputError, match="cannot be read as an image"):
        load_world(_edit(write_world(tmp_path / "3"), map_image=str(tmp_path / "junk.png")))
    with pytest.raises(InputError, match=r"tag 1 at .* is off the map.*resolution and origin"):
        load_world(_edit(write_world(tmp_path / "4"), map_resolution=0.001))
    with pytest.raises(InputError, match="off the map"):
        load_world(_edit(write_world(tmp_path / "5"), map_origin=[2.0, 0.0]))
    with pytest.raises(InputError, match="'map.resolution' must be a positive number, got -1"):
        load_world(_edit(write_world(tmp_path / "6"), map_resolution=-1))
    with pytest.raises(InputError, match=r"duplicate tag id\(s\) \[1\]"):
        load_world(_edit(write_world(tmp_path / "7"), tags=[*TAGS, {"id": 1, "x": 1.0, "y": 1.0}]))
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: [unclosed")
    with pytest.raises(InputError, match="not valid YAML"):
        load_world(bad)
    assert load_world(path).name == "drawn"


def test_layout_errors_name_the_element(tmp_path: Path) -> None:
    spec = {
        "name": "x",
        "map": {"resolution": 0.01},
        "direction": "ccw",
        "tags": [],
        "layout": {
            "size": [1, 1],
            "line_width": 0.02,
            "elements": [{"line": {"from": [0, 0], "to": [1, 1]}}, {"spline": {}}],
        },
    }
    path = tmp_path / "w.yaml"
    path.write_text(yaml.safe_dump(spec))
    with pytest.raises(InputError, match=r"layout element 1 \(spline\): unknown element 'spline'"):
        load_world(path)
    spec["layout"]["elements"][1] = {
        "arc": {"centre": [0, 0], "radius": 1, "start_deg": 90, "end_deg": 10}
    }
    path.write_text(yaml.safe_dump(spec))
    with pytest.raises(InputError, match=r"element 1 \(arc\) needs start_deg < end_deg"):
        load_world(path)
