"""Where robots start on a world: the heading out of a station, free spots on the transit loop.

Pure geometry over the route graph (no scenario, no command line): the scenario code places its
robots with these functions.
"""

from __future__ import annotations

import math

import numpy as np

from auranav.errors import InputError
from auranav.fields import polyline
from auranav.world.route_graph import RouteGraph, concatenate
from auranav.world.world import Tag, World

LOOP_SPACING_M = 0.3
"""Default smallest arc distance between robots placed on the transit loop."""
FORK_CLEARANCE_M = 0.15
"""Least distance of a robot placed on the loop from every fork node."""

Placement = tuple[float, float, float]
"""A start pose: x and y in metres, heading in radians (world frame)."""


def station_heading_rad(graph: RouteGraph, tag: Tag) -> float:
    """Return the heading of the route out of a station (along its first usable track).

    Parameters
    ----------
    graph : RouteGraph
        The world's route graph.
    tag : Tag
        A station tag.

    Returns
    -------
    float
        Radians, world frame.

    Raises
    ------
    InputError
        No usable track leaves the station.
    """
    node = graph.tag_nodes[tag.id]
    for w in graph.graph.successors(node):
        if not graph.usable((node, w)):
            continue
        points = np.asarray(graph.graph.edges[node, w]["points"])
        here = np.array(tag.position_m)
        # direction from the point nearest the tag to a point 5 cm further on
        i = polyline.nearest_vertex(points, here)
        j = i + int(np.searchsorted(polyline.arclength(points[i:])[1:], 0.05)) + 1
        j = min(j, len(points) - 1)
        if j == i:
            continue
        d = points[j] - points[i]
        return float(math.atan2(d[1], d[0]))
    raise InputError(f"world {graph.world.name!r}: no usable track leaves station {tag.label}")


def station_at(world: World, x_m: float, y_m: float) -> str | None:
    """Return the name of the station whose tag is at ``(x_m, y_m)`` (within 1 um), or None.

    Parameters
    ----------
    world : World
        The world.
    x_m, y_m : float
        A position, metres.

    Returns
    -------
    str or None
    """
    for tag in world.stations:
        if math.hypot(tag.x_m - x_m, tag.y_m - y_m) < 1e-6:
            return tag.station
    return None


def loop_placements(
    graph: RouteGraph, count: int, *, spacing_m: float = LOOP_SPACING_M
) -> list[Placement]:
    """Return ``count`` start poses on the transit loop, facing the travel direction.

    Robots are spread evenly along the loop where that keeps them at least ``spacing_m`` apart
    (arc distance) and :data:`FORK_CLEARANCE_M` from every fork; where it does not, the rest
    are packed into the free spots in loop order.

    Parameters
    ----------
    graph : RouteGraph
        The world's route graph.
    count : int
        Number of poses, >= 0.
    spacing_m : float
        Least arc distance between two poses, metres.

    Returns
    -------
    list of (x_m, y_m, heading_rad)
        In loop order.

    Raises
    ------
    InputError
        Fewer than ``count`` poses fit (the message says how many do).
    """
    loop = concatenate(graph.graph, list(graph.loop) + [graph.loop[0]])
    s = polyline.arclength(loop)
    length = float(s[-1])
    forks = np.array([graph.node_position(n) for n in graph.forks])
    free = np.ones(len(loop), dtype=bool)
    if forks.size:
        d = np.linalg.norm(loop[:, None, :] - forks[None, :, :], axis=2).min(axis=1)
        free = d >= FORK_CLEARANCE_M

    def spaced(i: int, chosen: list[int]) -> bool:
        gaps = [abs(s[i] - s[j]) for j in chosen]
        return all(min(g, length - g) >= spacing_m for g in gaps)

    # evenly spread first; where that fails, pack the remaining robots into the free spots
    chosen: list[int] = []
    for k in range(count):
        target = (k + 0.5) * length / count
        order = np.argsort(np.abs((s - target + length / 2) % length - length / 2))
        for i in order.tolist():
            if free[i] and i < len(loop) - 1 and spaced(i, chosen):
                chosen.append(i)
                break
    for i in range(len(loop) - 1):
        if len(chosen) == count:
            break
        if free[i] and spaced(i, chosen):
            chosen.append(i)
    if len(chosen) < count:
        raise InputError(
            f"world {graph.world.name!r}: only {len(chosen)} robots fit on the transit loop "
            f"at >= {spacing_m:g} m apart, {count} asked for"
        )
    chosen.sort(key=lambda i: s[i])
    out = []
    for i in chosen:
        d = loop[i + 1] - loop[i]
        out.append((float(loop[i, 0]), float(loop[i, 1]), float(math.atan2(d[1], d[0]))))
    return out
