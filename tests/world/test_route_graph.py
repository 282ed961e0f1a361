from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest
from drawn import TAGS, arc, line, moved, write_world

from auranav.errors import InputError
from auranav.world.leg_kind import LegKind
from auranav.world.route_graph import RouteGraph, build_route_graph
from auranav.world.routes import Route, is_simple, route
from auranav.world.world import World, load_world, make_world

CCW_LOOP_TAGS = [1001, 1002, 2001, 2002, 101, 102, 103, 104, 11, 12, 13, 14, 21, 22, 23, 24]
# DESIGN.md section 4: 1001 -> [1000] -> 1002 -> 2001 -> [2000] -> 2002 -> 101 -> [100] -> 104 ...
STATION_FORKS = {
    1000: (1001, 1002),
    2000: (2001, 2002),
    100: (101, 104),
    10: (11, 14),
    20: (21, 24),
}


def loop_tags(graph: RouteGraph) -> list[int]:
    return [t for n in graph.loop for t in graph.graph.nodes[n]["tags"]]


def rotated_to(seq: list[int], first: int) -> list[int]:
    i = seq.index(first)
    return seq[i:] + seq[:i]


def test_aal_loop_has_the_ccw_tag_order(aal_graph: RouteGraph) -> None:
    assert rotated_to(loop_tags(aal_graph), 1001) == CCW_LOOP_TAGS
    assert abs(aal_graph.loop_length_m - 9.51) < 0.01


def test_aal_stations_hang_between_their_forks_in_travel_order(aal_graph: RouteGraph) -> None:
    for station, (entry, exit_) in STATION_FORKS.items():
        lap = route(aal_graph, station, station)
        descend = [leg for leg in lap.legs if leg.kind is LegKind.DESCEND]
        leave = [leg for leg in lap.legs if leg.kind is LegKind.LEAVE]
        assert descend[0].start_tag is not None and descend[0].start_tag.id == entry
        assert leave[0].end_tag.id == exit_


def test_stock_spurs_are_the_only_two_way_edges(aal_graph: RouteGraph) -> None:
    g = aal_graph.graph
    two_way = {frozenset(e) for e in g.edges if g.edges[e]["two_way"]}
    stock = {
        frozenset((aal_graph.tag_nodes[t], n))
        for t in (1000, 2000)
        for n in g.successors(aal_graph.tag_nodes[t])
    }
    assert two_way == stock and len(two_way) == 2


def test_inner_arcs_stay_in_the_graph_marked_unusable(aal_graph: RouteGraph) -> None:
    g = aal_graph.graph
    unusable = [(u, v) for u, v in g.edges if not g.edges[u, v]["usable"]]
    assert len(unusable) == 6
    inner_tags = {22, 23, 12, 13, 102, 103}
    for u, v in unusable:
        ends = set(g.nodes[u]["tags"]) | set(g.nodes[v]["tags"])
        assert len(ends & inner_tags) == 1  # one end at an inner fork, the other at a stem
        assert 0.28 < g.edges[u, v]["length_m"] < 0.32  # a quarter arc of radius 0.19 m


def check_route(graph: RouteGraph, r: Route) -> None:
    assert r.legs
    assert r.legs[-1].end_tag == r.goal
    for leg in r.legs:
        assert is_simple(graph, leg)  # the part the leg covers passes no node twice
        assert len(set(leg.node_path)) == len(leg.node_path)
        assert leg.length_m > 0
        expected_band = 0.15 if leg.kind is LegKind.TRANSIT else 0.06
        assert leg.band_m == expected_band == leg.key.band_m
        tagged = [graph.graph.nodes[n]["tags"] for n in leg.node_path]
        assert leg.end_tag.id in tagged[-1]
        if leg.start_tag is not None:
            assert leg.start_tag.id in tagged[0]
        # the polyline is continuous and about as long as the leg plus its overlaps
        steps = np.linalg.norm(np.diff(leg.polyline_m, axis=0), axis=1)
        assert steps.max() < 0.01
        total = leg.length_m + leg.overlap_before_m + leg.overlap_after_m
        assert abs(steps.sum() - total) < 1e-6
    for a, b in itertools.pairwise(r.legs):
        assert a.end_tag == b.start_tag
        assert a.overlap_after_m >= 0.15 and b.overlap_before_m >= 0.15
        # the switch point lies on both legs' polylines
        p = np.array(a.end_tag.position_m)
        for leg in (a, b):
            assert np.min(np.linalg.norm(leg.polyline_m - p, axis=1)) < 0.01
    kinds = [leg.kind for leg in r.legs]
    assert kinds == sorted(kinds, key=[LegKind.LEAVE, LegKind.TRANSIT, LegKind.DESCEND].index)


def test_all_20_ordered_station_pairs_have_routes(aal_graph: RouteGraph, aal_world: World) -> None:
    keys = set()
    pairs = list(itertools.permutations(aal_world.stations, 2))
    assert len(pairs) == 20
    for a, b in pairs:
        r = route(aal_graph, a, b)
        check_route(aal_graph, r)
        assert r.start == a and r.goal == b
        assert r.length_m < aal_graph.loop_length_m + 2.5
        keys |= {str(leg.key) for leg in r.legs}
    for a in aal_world.stations:
        keys |= {str(leg.key) for leg in route(aal_graph, a, a).legs}
    assert len(keys) == 20  # leave + descend per station, 10 transit legs


def test_a_lap_back_to_the_same_station(aal_graph: RouteGraph) -> None:
    r = route(aal_graph, "Assembly 2", "assembly_2")
    check_route(aal_graph, r)
    passed = [t.id for leg in r.legs for t in (*leg.tags_passed, leg.end_tag)]
    assert set(CCW_LOOP_TAGS) - {22, 23} <= set(passed)  # 22/23 lie beside the side loop
    assert r.length_m > aal_graph.loop_length_m
    assert [leg.end_tag.id for leg in r.legs] == [24, 1001, 2001, 101, 11, 21, 20]


def test_route_from_a_pose_on_the_line(aal_graph: RouteGraph) -> None:
    r = route(aal_graph, (2.0, 1.966, 0.0), "Stock 1")
    check_route(aal_graph, r)
    assert r.start is None and r.legs[0].start_tag is None
    assert r.legs[0].kind is LegKind.TRANSIT and r.legs[0].end_tag.id == 101
    assert abs(r.legs[0].length_m - (2.4625 - 2.0)) < 0.01
    with pytest.raises(InputError, match="from the nearest usable line"):
        route(aal_graph, (2.5, 2.5), "Stock 1")


def test_route_from_every_fork_tag_pose_reaches_every_station(aal_graph: RouteGraph) -> None:
    # a fork's branches meet within millimetres of its tag: the nearest one alone (the Stock 2
    # spur at 2001) must not decide, or a robot standing on the fork could go nowhere else
    world = aal_graph.world
    for tag in CCW_LOOP_TAGS:
        x, y = world.tag(tag).position_m
        for station in world.stations:
            check_route(aal_graph, route(aal_graph, (x, y), station))
    lap = route(aal_graph, (*world.tag(2001).position_m, 0.0), "Stock 1")
    assert [leg.end_tag.id for leg in lap.legs][:2] == [101, 11]


def test_clockwise_aal_reverses_every_fork(aal_world: World) -> None:
    world = make_world("aal-cw", aal_world.image, aal_world.frame, "cw", aal_world.tags)
    graph = build_route_graph(world)
    assert rotated_to(loop_tags(graph), 1002) == rotated_to(CCW_LOOP_TAGS[::-1], 1002)
    for station, (entry, exit_) in STATION_FORKS.items():
        lap = route(graph, station, station)
        check_route(graph, lap)
        descend = next(leg for leg in lap.legs if leg.kind is LegKind.DESCEND)
        leave = next(leg for leg in lap.legs if leg.kind is LegKind.LEAVE)
        assert descend.start_tag is not None and descend.start_tag.id == exit_
        assert leave.end_tag.id == entry


def test_a_drawn_world_works_the_same_way(tmp_path: Path) -> None:
    world = load_world(write_world(tmp_path))
    graph = build_route_graph(world)
    assert rotated_to(loop_tags(graph), 11) == [11, 12, 13, 14, 30, 22, 21]  # clockwise
    g = graph.graph
    two_way = {frozenset(e) for e in g.edges if g.edges[e]["two_way"]}
    assert two_way == {frozenset(("e4", graph.tag_nodes[2]))} or len(two_way) == 1
    assert sum(not d["usable"] for *_, d in g.edges(data=True)) == 2
    for a, b in itertools.product(["North Bay", "dock"], repeat=2):
        check_route(graph, route(graph, a, b))
    r = route(graph, "north_bay", "DOCK")
    assert [(leg.kind, leg.end_tag.id) for leg in r.legs] == [
        (LegKind.LEAVE, 14),
        (LegKind.TRANSIT, 22),
        (LegKind.DESCEND, 2),
    ]


def test_drawn_world_with_a_tag_off_the_line(tmp_path: Path) -> None:
    world = load_world(write_world(tmp_path, tags=moved(30, 0.05, 0.0)))
    with pytest.raises(InputError, match=r"tag 30 at \(2.85, 1.2\) m is 0.05\d m from the nearest"):
        build_route_graph(world)


def test_drawn_world_with_an_unreachable_station(tmp_path: Path) -> None:
    tags = [*TAGS, {"id": 99, "x": 2.0, "y": 1.2, "station": "Island"}]
    world = load_world(write_world(tmp_path, tags=tags, extra=[line(1.6, 1.2, 2.4, 1.2)]))
    with pytest.raises(InputError, match=r"station Island \(99\) cannot be reached"):
        build_route_graph(world)


def test_drawn_world_with_a_junction_the_rules_cannot_orient(tmp_path: Path) -> None:
    # a straight branch leaving the loop at a right angle: a T, not a Y fork
    world = load_world(write_world(tmp_path, extra=[line(2.2, 0.6, 2.2, 0.25)]))
    with pytest.raises(
        InputError, match=r"T crossing at \(2\.\d+, 0\.\d+\) m \(branches heading .*outside the"
    ):
        build_route_graph(world)


def test_drawn_world_without_a_loop(tmp_path: Path) -> None:
    path = write_world(tmp_path, tags=[{"id": 1, "x": 1.0, "y": 1.0, "station": "A"}])
    image_only = load_world(path)
    blank = np.full_like(image_only.image, 255)
    from drawn import draw

    blank = draw([arc(1.5, 1.2, 0.5, 0, 180)])
    world = make_world("open", blank, image_only.frame, "ccw", [])
    with pytest.raises(InputError, match="no closed loop"):
        build_route_graph(world)
