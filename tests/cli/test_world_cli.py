from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from auranav.cli import main


def test_world_check_aal_prints_the_summary_and_draws_the_graph(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    png = tmp_path / "out" / "aal-graph.png"
    assert main(["world", "check", "aal", "--png", str(png)]) == 0
    out = capsys.readouterr().out
    assert "transit loop: 9.51" in out and "ccw" in out
    assert "26 nodes (24 forks, 2 dead ends), 37 edges" in out
    assert "6 unusable, 2 two-way" in out
    assert "1001 1002 2001 2002 101 102 103 104 11 12 13 14 21 22 23 24" in out
    assert "Stock 1 (1000): dead-end spur, reached from 1001, left via 1002" in out
    assert png.is_file() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(png.parent.glob("*.tmp"))


def test_world_route_prints_legs(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["world", "route", "oval", "dock", "Depot"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("route Dock (40) -> Depot (30):")
    legs = [line.split()[1] for line in out[1:] if line.strip()[0].isdigit()]
    assert legs[0] == "leave" and legs[-1] == "descend" and "transit" in legs


def test_unknown_station_exits_2_listing_the_stations(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main(["world", "route", "oval", "dock", "moon"])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert "unknown station 'moon'" in err and "Depot (30), Dock (40), Charger (50)" in err
    assert len(err.strip().splitlines()) == 1


def test_unknown_world_exits_2(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main(["world", "check", "nowhere"])
    assert exit_info.value.code == 2
    assert "unknown world 'nowhere'" in capsys.readouterr().err


def test_tag_off_the_line_is_one_line_exit_1(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from importlib import resources

    spec = yaml.safe_load(
        resources.files("auranav.world").joinpath("layouts", "oval.yaml").read_text()
    )
    spec["tags"][0]["y"] += 0.05  # Depot 5 cm off its line
    path = tmp_path / "oval-bad.yaml"
    path.write_text(yaml.safe_dump(spec))
    png = tmp_path / "g.png"
    assert main(["world", "check", str(path), "--png", str(png)]) == 1
    captured = capsys.readouterr()
    err = captured.err.strip()
    assert len(err.splitlines()) == 1
    assert "tag Depot (30) at (2, 2.6) m is 0.0" in err and "m from the nearest line" in err
    # the map with the tag marked where it is (tests/world/test_world_check_png.py)
    assert png.is_file() and f"wrote {png} (tag 30: 0.0" in captured.out
