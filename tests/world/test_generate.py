"""The layout generator: seeded, inside its family, and every layout it draws works.

Property tests: every generated layout passes ``world check`` (route graph, switch tags) and
routes every ordered pair of its stations; the fleet round on generated layouts is in
tests/scenario/test_generated_fleet.py (slow).
"""

from __future__ import annotations

import math

import pytest

from auranav.world.generate import (
    FORK_RADIUS_M,
    LOOP_SHAPES,
    GeneratedLayout,
    LayoutRejected,
    generate_layout,
    generate_layouts,
)
from auranav.world.layout import Arc
from auranav.world.leg_kind import LegKind
from auranav.world.route_graph import FORK_TAG_REACH_M, build_route_graph
from auranav.world.routes import route
from auranav.world.world import world_from_mapping

COARSE_M = 0.004
"""Resolution of the property tests (the world logic does not depend on it; speed does)."""


def _check_and_route(layout: GeneratedLayout) -> None:
    world = layout.world()
    graph = build_route_graph(world)
    assert len(graph.fork_tags) == 2 * (layout.side_loops + layout.spurs)
    for fork, tag in graph.fork_tags.items():
        assert math.dist(world.tag(tag).position_m, graph.node_position(fork)) <= FORK_TAG_REACH_M
    for a in world.stations:
        for b in world.stations:
            r = route(graph, a, b)
            assert r.legs[0].kind is LegKind.LEAVE and r.legs[-1].kind is LegKind.DESCEND
            assert r.legs[-1].end_tag == b
            for leg in r.legs:
                assert leg.overlap_after_m >= 0.15 or leg.end_tag == b


def test_same_seed_same_layout_and_the_spec_round_trips() -> None:
    a = generate_layouts(1, seed=7)[0][0]
    b = generate_layout(a.seed)
    assert a.spec() == b.spec()
    world = world_from_mapping(a.spec())
    assert world.image.shape == a.world().image.shape
    assert (world.image == a.world().image).all()


def test_the_family_is_kept() -> None:
    layouts, rejected = generate_layouts(60, seed=1000)
    assert rejected > 0  # draws outside the family happen and are counted
    assert {lay.shape for lay in layouts} == set(LOOP_SHAPES)
    for lay in layouts:
        w, res = lay.layout.line_width_m, lay.resolution_m
        assert 0.012 <= w <= 0.030 and 0.002 <= res <= 0.005 and w / res >= 5
        assert 1 <= lay.side_loops <= 4 and 0 <= lay.spurs <= 3
        radii = {e.radius_m[0] for e in lay.layout.elements if isinstance(e, Arc)}
        assert min(radii) >= 0.1 - 1e-9 and FORK_RADIUS_M[0] <= min(radii)
        stations = [t for t in lay.tags if t.station]
        assert len(stations) == lay.side_loops + lay.spurs


def test_a_draw_outside_the_family_is_rejected() -> None:
    with pytest.raises(LayoutRejected, match="under 5 px"):
        generate_layout(0, resolution_m=0.005, line_width_m=0.02)


def test_generated_layouts_check_and_route_every_pair() -> None:
    layouts, _ = generate_layouts(8, seed=5000, resolution_m=COARSE_M)
    for lay in layouts:
        _check_and_route(lay)


KNOWN_DEFECTS: dict[str, str] = {}
"""Generated layouts the world logic still refuses, with the refusal (open defects). Each is
checked to fail exactly so; once fixed, its entry must go. Empty: gen-426 (at 4 mm/px) and
gen-139 (a transit leg's overlaps ran into two edges sharing their far node: a false
self-overlap) and gen-592 (thin lines: the transit loop found through a side loop's inner arcs)
are fixed; see the regression test below."""


@pytest.mark.parametrize(
    ("seed", "resolution_m"),
    [(426, COARSE_M), (139, None), (592, None)],
)
def test_issue_11_layouts_once_refused_check_and_route(
    seed: int, resolution_m: float | None
) -> None:
    # 426 and 139: "the transit leg ... overlaps itself and has no tag to split it at" although
    # the leg's covered part runs over no node twice; 592: "a side track branches again", the
    # transit loop having been found round a side loop and its two inner arcs
    layout = generate_layout(seed, resolution_m=resolution_m)
    graph = build_route_graph(layout.world())
    on_loop = {n for n in graph.loop}
    assert all(fork in on_loop for fork in graph.fork_tags)
    _check_and_route(layout)


@pytest.mark.slow
@pytest.mark.timeout(1800)
@pytest.mark.parametrize("chunk", range(10))
def test_two_hundred_generated_layouts_check_and_route_every_pair(chunk: int) -> None:
    # 200 layouts in ten chunks of 20 (seeds 0.. in order; chunk k takes the k-th twenty)
    layouts, _ = generate_layouts(20 * (chunk + 1), seed=0, resolution_m=COARSE_M)
    failures = []
    for lay in layouts[20 * chunk :]:
        known = KNOWN_DEFECTS.get(lay.name)
        try:
            _check_and_route(lay)
        except Exception as error:  # noqa: BLE001 - collect them all, report every one
            if known is None or known not in str(error):
                failures.append(f"{lay.name}: {error}")
        else:
            if known is not None:
                failures.append(f"{lay.name} works now: remove it from KNOWN_DEFECTS")
    assert not failures, "\n".join(failures)
