from __future__ import annotations

import math
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
import yaml

from auranav.fields.grid_frame import GridFrame
from auranav.fields.thinning import neighbour_codes, skeletonize
from auranav.world.line_network import LineNetwork, extract_network
from auranav.world.route_graph import RouteGraph
from auranav.world.world import World, read_map_image

POPCOUNT = np.array([bin(i).count("1") for i in range(256)])


def test_skeleton_is_one_pixel_wide_and_keeps_holes() -> None:
    image = np.zeros((60, 80), bool)
    image[20:28, 5:75] = True  # a bar 8 px thick
    ring = np.zeros((60, 60), bool)
    yy, xx = np.mgrid[:60, :60]
    ring[(np.hypot(yy - 30, xx - 30) < 20) & (np.hypot(yy - 30, xx - 30) > 13)] = True
    for mask in (image, ring):
        skel = skeletonize(mask)
        counts = POPCOUNT[neighbour_codes(skel)][skel]
        assert skel.sum() > 30 and np.all(counts <= 2)
    assert skeletonize(ring)[30, 30] == 0 and skeletonize(ring)[30, 30 - 16]  # the hole stays
    bar = skeletonize(image)
    assert set(np.nonzero(bar)[0]) <= {23, 24}  # the centre of an even-width bar


@pytest.fixture(scope="module")
def official(aal_data: Path) -> LineNetwork:
    image = read_map_image(aal_data / "aal" / "assembly_line.png")
    return extract_network(image < 128, GridFrame(2000, 2000, 0.0025))


def test_official_map_gives_the_prototype_topology(official: LineNetwork, aal_data: Path) -> None:
    kinds = Counter(n.kind for n in official.nodes)
    assert len(official.nodes) == 26 and kinds["junction"] == 24 and kinds["end"] == 2
    assert len(official.edges) == 37
    assert all(official.degree(n.id) == 3 for n in official.nodes if n.kind == "junction")
    assert len(official.markers_m) == 5  # the five crossbars, labels and frame dropped
    table = yaml.safe_load(
        (aal_data / "amiro_robot/yaml/rfid_assembly_line_project.yaml").read_text()
    )
    points = np.vstack([e.points for e in official.edges])
    for x, y, _, tag in table.values():
        assert np.min(np.hypot(points[:, 0] - x, points[:, 1] - y)) <= 0.0075, tag


def test_official_map_route_graph(official: LineNetwork, aal_data: Path, aal_world: World) -> None:
    from auranav.world.route_graph import build_route_graph
    from auranav.world.world import make_world

    image = read_map_image(aal_data / "aal" / "assembly_line.png")
    world = make_world("official", image, GridFrame(2000, 2000, 0.0025), "ccw", aal_world.tags)
    graph = build_route_graph(world, official)
    assert abs(graph.loop_length_m - 9.51) < 0.02


def _true_forks(world: World) -> np.ndarray:
    """Tangent points of the AAL layout's fork arcs (where an arc meets the loop or a stem)."""
    assert world.layout is not None
    from auranav.world.layout import Arc

    out = []
    for e in world.layout.elements:
        if isinstance(e, Arc) and e.radius_m == (0.19, 0.19):
            for a in (e.start_deg, e.end_deg):
                out.append(
                    (
                        e.centre_m[0] + 0.19 * math.cos(math.radians(a)),
                        e.centre_m[1] + 0.19 * math.sin(math.radians(a)),
                    )
                )
    return np.unique(np.round(out, 4), axis=0)


def test_forks_sit_at_the_true_tangent_points(aal_graph: RouteGraph, aal_world: World) -> None:
    truth = _true_forks(aal_world)
    assert len(truth) == 24
    found = np.array([n.position_m for n in aal_graph.network.nodes if n.kind == "junction"])
    error = np.linalg.norm(found[:, None] - truth[None], axis=2).min(axis=1)
    assert error.max() <= 0.008  # the raw skeleton junctions sit 72-85 mm away


def test_loop_length_measured_on_smoothed_curves(aal_graph: RouteGraph) -> None:
    # centre line: 2 (3.901 + 1.080) - 8 r + 2 pi r with r = 0.2607
    r = 0.2607
    exact = 2 * (3.901 + 1.080) - 8 * r + 2 * math.pi * r
    assert abs(aal_graph.loop_length_m - exact) < 0.01
