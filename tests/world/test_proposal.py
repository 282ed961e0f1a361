"""``auranav world init``: stations and switch tags proposed from the drawing alone.

On the built-in worlds the proposal matches their own tag tables by position within 1 cm
(ids differ): every station, every fork tag the leg logic needs, and nothing else.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest
import yaml
from issue_track import write_world

from auranav.cli import main
from auranav.world.proposal import propose_world
from auranav.world.route_graph import build_route_graph
from auranav.world.world import load_world


@pytest.mark.parametrize("name", ["aal", "oval"])
def test_proposal_matches_the_builtin_tag_tables(name: str) -> None:
    world = load_world(name)
    graph = build_route_graph(world)
    needed = [world.tag(t) for t in graph.fork_tags.values()] + list(world.stations)
    proposal = propose_world(world)
    proposed = list(proposal.world.tags)
    assert len(proposed) == len(needed)
    for tag in needed:
        near = [p for p in proposed if math.dist(p.position_m, tag.position_m) <= 0.01]
        nearest = min(math.dist(p.position_m, tag.position_m) for p in proposed)
        assert len(near) == 1, f"{tag.label}: nearest proposal {nearest:.4f} m away"
        assert (near[0].station is None) == (tag.station is None)
    assert len({t.id for t in proposed}) == len(proposed)
    assert [t.station for t in proposal.world.stations] == [
        f"Station {i + 1}" for i in range(len(world.stations))
    ]


def test_world_init_writes_a_world_that_checks(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    write_world(tmp_path)
    out = tmp_path / "mine.yaml"
    args = ["world", "init", str(tmp_path / "issue11.png"), "--resolution", "0.0025"]
    assert main([*args, "--out", str(out)]) == 0
    assert "4 stations, 8 switch tags" in capsys.readouterr().out
    spec = yaml.safe_load(out.read_text())
    assert spec["map"]["image"] == "issue11.png" and len(spec["tags"]) == 12
    assert (tmp_path / "mine.labels.png").stat().st_size > 1000
    graph = build_route_graph(load_world(out))
    assert len(graph.fork_tags) == 8
    assert main(["world", "check", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "parameters from the geometry" in printed
    assert "transit band 0.135 m: 0.45 x loop clearance 0.300 m" in printed  # the narrow loop
    assert main([*args, "--out", str(out)]) != 0
    assert "exists; pass --force" in capsys.readouterr().err
    assert len(yaml.safe_load(out.read_text())["tags"]) == 12  # nothing lost
