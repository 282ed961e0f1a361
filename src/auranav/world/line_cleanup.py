"""Clean-up of a traced line network (line-network step 3).

Junction-to-junction links shorter than two line widths collapse into one node; crossbars (two
opposite short perpendicular spurs) become station markers, and the stub a "+" end leaves past
its bar is deleted; other spurs shorter than two line widths are pruned; nodes with two branches
dissolve into one edge. All in pixel coordinates, on a :class:`PixelGraph`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from auranav.fields import polyline
from auranav.world.line_trace import PixelGraph


def drop_small_pieces(graph: PixelGraph, min_length_px: float) -> None:
    """Delete the connected pieces whose edges add up to less than ``min_length_px`` (labels)."""
    parent = {n: n for n in graph.pos}

    def find(n: int) -> int:
        while parent[n] != n:
            parent[n] = parent[parent[n]]
            n = parent[n]
        return n

    for edge in graph.edges.values():
        parent[find(edge.a)] = find(edge.b)
    total: dict[int, float] = {}
    for edge in graph.edges.values():
        total[find(edge.a)] = total.get(find(edge.a), 0.0) + polyline.length(edge.pts)
    for e in [e for e, edge in graph.edges.items() if total[find(edge.a)] < min_length_px]:
        del graph.edges[e]
    for n in [n for n in graph.pos if graph.degree(n) == 0]:
        del graph.pos[n]


def collapse_short_links(graph: PixelGraph, max_length_px: float) -> None:
    """Merge junctions joined by an edge shorter than ``max_length_px`` into one node."""
    while True:
        short = [
            (e, polyline.length(edge.pts))
            for e, edge in graph.edges.items()
            if edge.a != edge.b
            and graph.degree(edge.a) >= 3
            and graph.degree(edge.b) >= 3
            and polyline.length(edge.pts) < max_length_px
        ]
        if not short:
            return
        e, length = min(short, key=lambda item: item[1])
        edge = graph.edges.pop(e)
        mid = polyline.point_at(edge.pts, length / 2)
        to_a = polyline.cut(edge.pts, 0.0, length / 2)[::-1]  # mid -> a
        to_b = polyline.cut(edge.pts, length / 2, length)  # mid -> b
        node = graph.add_node(mid)
        for old, lead in ((edge.a, to_a), (edge.b, to_b)):
            for f, from_start in graph.incident(old):
                if f not in graph.edges:
                    continue
                branch = graph.branch(f, from_start)
                graph.set_branch(f, from_start, np.vstack([lead, branch[1:]]))
                fe = graph.edges[f]
                if fe.a == old and from_start:
                    fe.a = node
                if fe.b == old and not from_start:
                    fe.b = node
            # a closed edge at old is handled end by end above
            del graph.pos[old]


def _spurs(graph: PixelGraph, n: int, max_length_px: float) -> list[tuple[int, bool]]:
    """Edges from n to a dead end, no longer than ``max_length_px``."""
    out = []
    for e, from_start in graph.incident(n):
        other = graph.other(e, n)
        if (
            other != n
            and graph.degree(other) == 1
            and polyline.length(graph.edges[e].pts) <= max_length_px
        ):
            out.append((e, from_start))
    return out


def _remove_edge(graph: PixelGraph, e: int) -> None:
    edge = graph.edges.pop(e)
    for n in {edge.a, edge.b}:
        if n in graph.pos and graph.degree(n) == 0:
            del graph.pos[n]


def find_crossbars(graph: PixelGraph, bar_px: float, reach_px: float) -> list[NDArray[np.float64]]:
    """Replace crossbars by markers: two opposite short spurs at one node (+ a '+' stub)."""
    markers: list[NDArray[np.float64]] = []
    for n in list(graph.pos):
        if n not in graph.pos:
            continue
        spurs = _spurs(graph, n, bar_px)
        if len(spurs) < 2:
            continue
        dirs = {e: polyline.direction(graph.branch(e, s), reach_px) for e, s in spurs}
        best = None
        for i, (e1, _) in enumerate(spurs):
            for e2, _ in spurs[i + 1 :]:
                angle = polyline.angle_deg(dirs[e1], dirs[e2])
                if angle > 150 and (best is None or angle > best[2]):
                    best = (e1, e2, angle)
        if best is None:
            continue
        e1, e2, _ = best
        bar = dirs[e1] - dirs[e2]
        bar /= np.linalg.norm(bar)
        others = [(e, s) for e, s in graph.incident(n) if e not in (e1, e2)]
        # The bar must cross the line: roughly perpendicular to every other branch.
        if any(
            abs(float(np.dot(bar, polyline.direction(graph.branch(e, s), reach_px)))) > 0.5
            for e, s in others
        ):
            continue
        markers.append(graph.pos[n].copy())
        graph.edges.pop(e1)
        graph.edges.pop(e2)
        for end in [v for v in list(graph.pos) if v != n and graph.degree(v) == 0]:
            del graph.pos[end]
        # A '+' end: the line continues a little past the bar; delete that stub.
        others = graph.incident(n)
        stubs = _spurs(graph, n, bar_px)
        if len(others) == 2 and len(stubs) == 1:
            ((stub, stub_start),) = stubs
            ((line, line_start),) = [(e, s) for e, s in others if e != stub]
            if (
                polyline.angle_deg(
                    polyline.direction(graph.branch(stub, stub_start), reach_px),
                    polyline.direction(graph.branch(line, line_start), reach_px),
                )
                > 150
            ):
                _remove_edge(graph, stub)
    return markers


def prune_spurs(graph: PixelGraph, max_length_px: float) -> None:
    """Delete dead-end spurs no longer than ``max_length_px`` at junctions, until none is left."""
    changed = True
    while changed:
        changed = False
        for n in list(graph.pos):
            if n not in graph.pos or graph.degree(n) < 3:
                continue
            for e, _ in _spurs(graph, n, max_length_px):
                if graph.degree(n) >= 3:
                    _remove_edge(graph, e)
                    changed = True


def dissolve_pass_nodes(graph: PixelGraph, keep: set[int]) -> None:
    """Join the two edges at every node with two branches into one (except nodes in ``keep``)."""
    for n in list(graph.pos):
        if n in keep or n not in graph.pos:
            continue
        inc = graph.incident(n)
        if len(inc) != 2 or inc[0][0] == inc[1][0]:
            continue  # not a pass node, or the only node of a closed line
        (e1, s1), (e2, s2) = inc
        first = graph.branch(e1, s1)[::-1]  # other end of e1 -> n
        second = graph.branch(e2, s2)  # n -> other end of e2
        a = graph.other(e1, n)
        b = graph.other(e2, n)
        graph.edges.pop(e1)
        graph.edges.pop(e2)
        del graph.pos[n]
        graph.add_edge(a, b, np.vstack([first, second[1:]]))
