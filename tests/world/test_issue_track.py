"""The issue's own track, drawn and tagged by hand: it checks, routes, and fits its bands.

Also the track class: an X or T crossing, a side track that branches again, a fork without a
tag in reach and a tag two forks could claim are one-line errors naming the positions.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from issue_track import TAGS, arc, line, spur, write_world

from auranav.errors import InputError
from auranav.world.leg_fields import compute_leg_fields
from auranav.world.leg_kind import LegKind
from auranav.world.route_graph import RouteGraph, build_route_graph
from auranav.world.routes import route
from auranav.world.track_parameters import derive_track_parameters
from auranav.world.world import load_world


@pytest.fixture(scope="module")
def issue_graph(tmp_path_factory: pytest.TempPathFactory) -> RouteGraph:
    return build_route_graph(load_world(write_world(tmp_path_factory.mktemp("issue"))))


def test_tags_placed_by_eye_serve_their_forks(issue_graph: RouteGraph) -> None:
    served = {issue_graph.fork_tags[f] for f in issue_graph.fork_tags}
    assert served == {11, 12, 21, 22, 31, 32, 41, 42}
    world = issue_graph.world
    for a in world.stations:
        for b in world.stations:
            r = route(issue_graph, a, b)
            kinds = [leg.kind for leg in r.legs]
            assert kinds[0] is LegKind.LEAVE and kinds[-1] is LegKind.DESCEND
            # every switch is at the fork's tag; the legs overlap past it (covering the fork)
            for leg, nxt in zip(r.legs[:-1], r.legs[1:], strict=True):
                assert leg.end_tag == nxt.start_tag
                assert leg.overlap_after_m >= 0.15 and nxt.overlap_before_m >= 0.15
                tag = np.array(leg.end_tag.position_m)
                switch = leg.polyline_m[
                    np.argmin(
                        np.abs(
                            np.cumsum(
                                np.r_[0.0, np.linalg.norm(np.diff(leg.polyline_m, axis=0), axis=1)]
                            )
                            - (leg.overlap_before_m + leg.length_m)
                        )
                    )
                ]
                assert np.linalg.norm(switch - tag) < 0.03  # cut beside the tag


def test_stock_1_leaves_at_the_tag_on_its_own_branch(issue_graph: RouteGraph) -> None:
    r = route(issue_graph, "Stock 1", "Stock 2")
    leave = r.legs[0]
    assert leave.kind is LegKind.LEAVE and leave.end_tag.id == 32  # on the arc, 6 cm up
    descend = r.legs[-1]
    assert descend.start_tag is not None and descend.start_tag.id == 41  # on the loop, past it


def test_bands_fit_the_narrow_loop(issue_graph: RouteGraph) -> None:
    params = derive_track_parameters(issue_graph)
    assert params.loop_clearance_m == pytest.approx(0.30, abs=0.01)
    assert params.transit_band_m < 0.15 and params.side_band_m == 0.06
    assert any(
        "transit band" in line and "0.45 x loop clearance" in line for line in params.reasons
    )
    lap = route(issue_graph, "Assembly A", "Assembly A", params.route_params())
    longest = max(
        (leg for leg in lap.legs if leg.kind is LegKind.TRANSIT), key=lambda g: g.length_m
    )
    compute_leg_fields(issue_graph, longest.key)  # the derived corridor leaves both contours


def test_a_fork_without_a_tag_in_reach(tmp_path: Path) -> None:
    tags = [dict(t, x=t["x"] - 0.09) if t["id"] == 32 else t for t in TAGS]  # 15 cm off now
    with pytest.raises(
        InputError,
        match=r"no switch tag within 0.1 m of the fork at \(1\.35\d, 0\.8\d\d\) m where a side "
        r"track joins the loop; the nearest tag, 32 at \(1\.202, 0\.788\) m",
    ):
        build_route_graph(load_world(write_world(tmp_path, tags=tags)))


def test_a_tag_two_forks_could_claim(tmp_path: Path) -> None:
    # a third, small spur (forks 0.19 m apart) with one tag half-way between its forks
    tags = [*TAGS, {"id": 5, "x": 2.9, "y": 0.452, "station": "Stock 3"}]
    tags += [{"id": 51, "x": 2.9, "y": 0.8}]
    world = load_world(write_world(tmp_path, tags=tags, extra=spur(2.9, r=0.095, bottom=0.45)))
    with pytest.raises(
        InputError,
        match=r"tag 51 at \(2\.900, 0\.800\) m could serve two forks, at \(2\.\d+, 0\.\d+\) m "
        r"and at \(2\.\d+, 0\.\d+\) m",
    ):
        build_route_graph(world)


def test_an_x_crossing_is_refused(tmp_path: Path) -> None:
    extra = [line(3.0, 0.5, 3.0, 1.4)]  # straight across both edges of the loop
    with pytest.raises(
        InputError, match=r"X crossing at \((2\.99|3\.00)\d, (0\.8|1\.1)\d\d\) m \(4 lines meet\)"
    ):
        build_route_graph(load_world(write_world(tmp_path, extra=extra)))


def test_a_side_track_branching_again_is_refused(tmp_path: Path) -> None:
    # a second Y on Stock 2's stem: two arcs leaving it, joining into a second stem
    extra = [arc(2.05, 0.45, 0.15, 0, 90)[::-1], arc(2.35, 0.45, 0.15, 90, 180)]
    extra = [arc(2.2 - 0.15, 0.6 - 0.15, 0.15, 0, 90)]  # an arc off the stem at y 0.6
    extra = [arc(2.35, 0.45, 0.15, 90, 180), line(2.35, 0.3, 2.6, 0.3)]
    with pytest.raises(InputError, match=r"side track branches again at \(2\.\d+, 0\.\d+\) m"):
        build_route_graph(load_world(write_world(tmp_path, extra=extra)))
