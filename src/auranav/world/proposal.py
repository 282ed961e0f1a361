"""Propose the tags of a new world from its drawing alone (``auranav world init``).

A person draws a track and wants a world file to edit rather than to write. From the map
:func:`propose_world` finds

- a **station** at every crossbar and every dead end (one station where a crossbar ends a
  spur), named ``Station 1``, ``Station 2``, ... in reading order (top to bottom, left to right)
  with ids 1, 2, ...;
- a **switch tag** at every fork where the leg logic needs one (a route leaves or joins the
  transit loop there), at the fork's tangent point, ids 101, 102, ... along the loop.

Tags a layout may carry but the leg logic does not need (line tags, the unused inner forks of
a side loop) are not proposed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from auranav.world.line_network import LineNetwork, extract_network
from auranav.world.route_graph import RouteGraph, build_route_graph, switch_forks
from auranav.world.world import Tag, World, make_world

STATION_MERGE_M = 0.05
"""A crossbar and a dead end this close are one station."""
FIRST_FORK_ID = 101


@dataclass(frozen=True)
class Proposal:
    """A proposed world and its route graph.

    Parameters
    ----------
    world : World
        The map with the proposed tags.
    graph : RouteGraph
        Its route graph (switch tags assigned).
    """

    world: World
    graph: RouteGraph


def _station_points(net: LineNetwork) -> list[tuple[float, float]]:
    points = [(float(m[0]), float(m[1])) for m in net.markers_m]
    for node in net.nodes:
        if node.kind == "end" and all(
            math.dist(node.position_m, p) > STATION_MERGE_M for p in points
        ):
            points.append(node.position_m)
    # a crossbar ending a spur: the station sits on the dead end (where the robot stops)
    ends = [n.position_m for n in net.nodes if n.kind == "end"]
    snapped = []
    for p in points:
        near = [e for e in ends if math.dist(e, p) <= STATION_MERGE_M]
        snapped.append(min(near, key=lambda e: math.dist(e, p)) if near else p)
    return sorted(snapped, key=lambda p: (-round(p[1], 2), p[0]))


def propose_world(world: World) -> Proposal:
    """Propose the station and switch tags of a world's map (its own tags are ignored).

    Parameters
    ----------
    world : World
        The map (image, frame, direction).

    Returns
    -------
    Proposal

    Raises
    ------
    InputError
        The map holds no supported track (no loop, a crossing, ...), as ``world check``.
    """
    net = extract_network(world.line_mask, world.frame)
    stations = [
        Tag(i + 1, round(x, 4), round(y, 4), f"Station {i + 1}")
        for i, (x, y) in enumerate(_station_points(net))
    ]
    bare = make_world(world.name, world.image, world.frame, world.direction, stations)
    graph = build_route_graph(bare, net, fork_tags=False)
    forks = switch_forks(graph.graph, graph.loop)
    tags = list(stations)
    next_id = FIRST_FORK_ID
    for node in graph.loop:  # in travel order
        if node in forks:
            x, y = graph.node_position(node)
            tags.append(Tag(next_id, round(x, 4), round(y, 4)))
            next_id += 1
    proposed = make_world(
        world.name, world.image, world.frame, world.direction, tags, source=world.source
    )
    return Proposal(proposed, build_route_graph(proposed, net))


def proposal_spec(proposal: Proposal, image: str) -> dict[str, Any]:
    """Return the world-file mapping of a proposal (YAML-ready).

    Parameters
    ----------
    proposal : Proposal
        What :func:`propose_world` returned.
    image : str
        The map image as the world file refers to it (relative to the file's folder).
    """
    world = proposal.world
    tags: list[dict[str, Any]] = []
    for t in world.tags:
        item: dict[str, Any] = {"id": t.id, "x": t.x_m, "y": t.y_m}
        if t.station:
            item["station"] = t.station
        tags.append(item)
    return {
        "name": world.name,
        "direction": world.direction,
        "map": {
            "image": image,
            "resolution": world.frame.resolution_m,
            "origin": list(world.frame.origin_m),
        },
        "tags": tags,
    }
