"""Routes between stations, split into the legs the plan sequencer drives.

A route is the shortest legal drive in a :class:`~auranav.world.route_graph.RouteGraph`. It is
split where the thesis's plan switches fields (DESIGN.md section 5):

- ``LEAVE``: from the start station to the gateway tag, where the route joins the transit loop;
- ``TRANSIT``: along the loop, one leg from each exit fork to the next ("navigate to descent" is
  re-entered at every exit), so the set of distinct legs of a layout stays small (20 for the
  AAL: each station's leave and descend leg, each gateway-to-next-exit and exit-to-next-exit
  leg) and all their fields fit in memory at once; a lap is never one self-overlapping leg;
- ``DESCEND``: from the descent tag (the fork where the route leaves the loop) to the goal.

Every leg is a simple path; its polyline runs ``overlap_m`` (default 0.2 m, at least 0.15 m)
beyond its start and end tags where the line goes on, so at a switch the robot is inside both
legs' bands whether the tag reads early or late. Legs on the loop extend along the loop and side
legs along their legal continuation, so a leg's geometry (and key) does not depend on the rest
of the route.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import networkx as nx
import numpy as np

from auranav.errors import InputError
from auranav.fields import polyline
from auranav.types import Points
from auranav.world.leg_key import LegFieldParams, LegKey
from auranav.world.leg_kind import LegKind
from auranav.world.route_graph import FORK_TAG_REACH_M, RouteGraph, State, concatenate
from auranav.world.world import Tag, resolve_station

POSE_SNAP_M = 0.05
"""A start pose farther than this from every usable line is an error."""
POSE_TIE_M = 0.005
"""Traversals this little farther from a start pose than the nearest one count as well: at a
fork the branches' centre lines meet within a few millimetres of each other and of the tag."""
POSE_HEADING_COS = 0.5
"""With a heading, traversals within 60 deg of it count (a Y fork's branches share a tangent)."""
SWITCH_REACH_M = 0.15
"""A leg switch uses the tag at the fork or the nearest one within this distance of it."""


@dataclass(frozen=True)
class RouteParams:
    """How routes are split and banded.

    Parameters
    ----------
    overlap_m : float
        How far each leg runs past its start and end tags (at least 0.15 m).
    transit_band_m : float
        Band half-width on the transit loop (room to overtake a 0.099 m robot).
    side_band_m : float
        Band half-width of leave and descend legs (side tracks).
    fields : LegFieldParams
        Parameters of every leg's fields.
    """

    overlap_m: float = 0.20
    transit_band_m: float = 0.15
    side_band_m: float = 0.06
    fields: LegFieldParams = field(default_factory=LegFieldParams)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.overlap_m) and self.overlap_m >= 0.15):
            raise InputError(f"overlap_m must be at least 0.15 m, got {self.overlap_m}")
        for name in ("transit_band_m", "side_band_m"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise InputError(f"{name} must be positive, got {value}")

    def band_m(self, kind: LegKind) -> float:
        """Return the band half-width of a leg kind."""
        return self.transit_band_m if kind is LegKind.TRANSIT else self.side_band_m


@dataclass(frozen=True, eq=False)
class Leg:
    """One leg of a route.

    Parameters
    ----------
    kind : LegKind
        Leave, transit or descend.
    start_tag : Tag or None
        The tag the leg starts at (None when the route starts at a pose).
    end_tag : Tag
        The tag whose first read ends the leg.
    tags_passed : tuple of Tag
        Tags between start and end, in travel order.
    node_path : tuple of str
        Route-graph nodes from the start to the end tag.
    polyline_m : (N, 2) float64 array
        The leg's centre line in metres, in travel direction, overlaps included.
    length_m : float
        Length from the start (tag or pose) to the end tag, overlaps excluded.
    overlap_before_m, overlap_after_m : float
        How far the polyline runs before the start and past the end tag.
    band_m : float
        Band half-width.
    key : LegKey
        The identity of the leg's fields.
    """

    kind: LegKind
    start_tag: Tag | None
    end_tag: Tag
    tags_passed: tuple[Tag, ...]
    node_path: tuple[str, ...]
    polyline_m: Points = field(repr=False)
    length_m: float
    overlap_before_m: float
    overlap_after_m: float
    band_m: float
    key: LegKey

    @property
    def start_m(self) -> tuple[float, float]:
        """Where the leg starts (its start tag or pose), world metres."""
        p = polyline.point_at(self.polyline_m, self.overlap_before_m)
        return (float(p[0]), float(p[1]))


@dataclass(frozen=True, eq=False)
class Route:
    """A route from a station (or pose) to a station.

    Parameters
    ----------
    start : Tag or None
        The start station (None for a pose).
    start_pose : tuple of float or None
        The start pose (x, y[, heading_rad]) when the route starts on the line.
    goal : Tag
        The goal station.
    legs : tuple of Leg
        In driving order.
    node_path : tuple of str
        Every route-graph node passed, start to goal.
    """

    start: Tag | None
    start_pose: tuple[float, ...] | None
    goal: Tag
    legs: tuple[Leg, ...]
    node_path: tuple[str, ...]

    @property
    def length_m(self) -> float:
        """Driving distance from start to goal, metres."""
        return float(sum(leg.length_m for leg in self.legs))


def leg_polyline(graph: RouteGraph, key: LegKey) -> Points:
    """Rebuild a leg's polyline from its key (what the field server does with a key).

    Parameters
    ----------
    graph : RouteGraph
        The route graph of the key's world.
    key : LegKey
        The leg.

    Returns
    -------
    (N, 2) float64 array
        The centre line in metres, overlaps included.
    """
    if key.world_hash != graph.world.content_hash:
        raise InputError(
            f"leg key is for world {key.world_hash[:12]}, not {graph.world.content_hash[:12]}"
        )
    for node in key.path:
        if node not in graph.graph:
            raise InputError(f"leg key names node {node!r}, which the route graph lacks")
    return polyline.cut(concatenate(graph.graph, key.path), key.start_m, key.end_m)


def _length(graph: RouteGraph, path: Sequence[str]) -> float:
    return float(
        sum(graph.graph.edges[u, v]["length_m"] for u, v in zip(path[:-1], path[1:], strict=True))
    )


def _pick(graph: RouteGraph, options: list[State]) -> State | None:
    """Choose the continuation for an overlap: the loop if it is one, else the first by name."""
    if not options:
        return None
    on_loop = [s for s in options if graph.graph.edges[s]["loop"]]
    return sorted(on_loop or options)[0]


def _extend(
    graph: RouteGraph, first: State, last: State, need_m: float
) -> tuple[list[str], list[str]]:
    """Nodes to add before and after a leg so it runs ``need_m`` past both ends."""
    before: list[str] = []
    state: State | None = first
    got = 0.0
    while got < need_m and state is not None:
        prev = _pick(graph, graph.predecessors(state))
        if prev is None:
            break
        before.insert(0, prev[0])
        got += graph.graph.edges[prev]["length_m"]
        state = prev
    after: list[str] = []
    state = last
    got = 0.0
    while got < need_m and state is not None:
        nxt = _pick(graph, graph.successors(state))
        if nxt is None:
            break
        after.append(nxt[1])
        got += graph.graph.edges[nxt]["length_m"]
        state = nxt
    return before, after


def _make_leg(
    graph: RouteGraph,
    kind: LegKind,
    nodes: list[str],
    head_m: float,
    tail_m: float,
    start_tag: Tag | None,
    end_tag: Tag,
    params: RouteParams,
) -> Leg:
    """Build a leg over ``nodes``.

    It starts ``head_m`` into the first edge (a pose or a tag beside the line) and ends
    ``tail_m`` before the end of the last.
    """
    before, after = _extend(graph, (nodes[0], nodes[1]), (nodes[-2], nodes[-1]), params.overlap_m)
    path = before + nodes + after
    full = concatenate(graph.graph, path)
    back = _length(graph, before + nodes[:1])
    core = _length(graph, nodes) - head_m - tail_m
    s_start = back + head_m
    s_end = s_start + core
    total = polyline.length(full)
    start_m = max(0.0, s_start - params.overlap_m)
    end_m = min(total, s_end + params.overlap_m)
    key = LegKey(
        graph.world.content_hash, tuple(path), start_m, end_m, params.band_m(kind), params.fields
    )
    passed = tuple(graph.world.tag(t) for n in nodes[1:-1] for t in graph.graph.nodes[n]["tags"])
    return Leg(
        kind,
        start_tag,
        end_tag,
        passed,
        tuple(nodes),
        polyline.cut(full, start_m, end_m),
        core,
        max(s_start - start_m, 0.0),
        max(end_m - s_end, 0.0),
        params.band_m(kind),
        key,
    )


def is_simple(graph: RouteGraph, leg: Leg) -> bool:
    """Return whether the leg's centre line runs over no node or edge twice.

    Parameters
    ----------
    graph : RouteGraph
        The graph the leg was built on.
    leg : Leg
        The leg.

    Returns
    -------
    bool

    Notes
    -----
    Only the part the leg covers counts (its key's ``start_m`` to ``end_m``): the overlap runs a
    little into the edges before and after, whose far ends are no part of the leg. On a loop
    with few nodes the edge run into past the end and the one before the start can share
    their far node (generated layout 139: a transit leg's path names the node ``t9`` at both
    ends, 4.4 m and 1.5 m away from the leg) without the leg touching itself.
    """
    path = leg.key.path
    lengths = [
        float(graph.graph.edges[u, v]["length_m"]) for u, v in zip(path[:-1], path[1:], strict=True)
    ]
    at = np.concatenate([[0.0], np.cumsum(lengths)])
    lo, hi = leg.key.start_m - 1e-6, leg.key.end_m + 1e-6
    nodes = [n for n, s in zip(path, at, strict=True) if lo <= s <= hi]
    edges = [
        (u, v)
        for (u, v), a, b in zip(zip(path[:-1], path[1:], strict=True), at[:-1], at[1:], strict=True)
        if b > lo and a < hi
    ]
    undirected = {frozenset(e) for e in edges}
    return len(set(nodes)) == len(nodes) and len(undirected) == len(edges)


def _tag_of(graph: RouteGraph, node: str) -> Tag | None:
    tags = graph.graph.nodes[node]["tags"]
    return graph.world.tag(tags[0]) if tags else None


def _switch_at(graph: RouteGraph, nodes: Sequence[str], arc: np.ndarray, i: int) -> float:
    """Arclength along the route where the legs switch at the fork ``nodes[i]``.

    The switch is at the fork's tag (:attr:`RouteGraph.fork_tags`): at its node when the route
    passes that node near the fork, else at the tag's projection on the route near the fork
    (the tag sits on the other branch, before or after the tangent point).
    """
    tag_id = graph.fork_tags.get(nodes[i])
    if tag_id is None:
        x, y = graph.node_position(nodes[i])
        raise InputError(f"{graph.world.name}: the fork at ({x:.3f}, {y:.3f}) m has no switch tag")
    node = graph.tag_nodes[tag_id]
    window = FORK_TAG_REACH_M + 0.05
    on_route = [j for j, n in enumerate(nodes) if n == node and abs(arc[j] - arc[i]) <= window]
    if on_route:
        return float(arc[min(on_route, key=lambda j: abs(arc[j] - arc[i]))])
    full = concatenate(graph.graph, nodes)
    lo = max(0.0, float(arc[i]) - window)
    hi = min(float(arc[-1]), float(arc[i]) + window)
    _, s_local, _ = polyline.project(polyline.cut(full, lo, hi), graph.world.tag(tag_id).position_m)
    return lo + s_local


def _snap_pose(graph: RouteGraph, pose: Sequence[float]) -> list[tuple[State, float]]:
    """Usable traversals through a pose on the line, with the pose's arclength on each."""
    if len(pose) not in (2, 3) or not all(math.isfinite(float(v)) for v in pose):
        raise InputError(f"a start pose is (x, y) or (x, y, heading_rad), got {tuple(pose)!r}")
    p = np.array([float(pose[0]), float(pose[1])])
    found: list[tuple[float, State, float, np.ndarray]] = []
    for u, v, data in graph.graph.edges(data=True):
        if not data["usable"]:
            continue
        pts = data["points"]
        a, b = pts[:-1], pts[1:]
        ab = b - a
        den = np.einsum("ij,ij->i", ab, ab)
        t = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.where(den > 0, den, 1.0), 0.0, 1.0)
        foot = a + t[:, None] * ab
        d = np.linalg.norm(foot - p, axis=1)
        i = int(np.argmin(d))
        seg = np.linalg.norm(ab, axis=1)
        found.append(
            (
                float(d[i]),
                (u, v),
                float(seg[:i].sum() + t[i] * seg[i]),
                ab[i] / max(float(seg[i]), 1e-12),
            )
        )
    if not found:
        raise InputError("the route graph has no usable line")
    best = min(f[0] for f in found)
    if best > POSE_SNAP_M:
        raise InputError(
            f"pose ({p[0]:g}, {p[1]:g}) m is {best:.3f} m from the nearest usable "
            f"line (at most {POSE_SNAP_M} m)"
        )
    near = [f for f in found if f[0] <= best + POSE_TIE_M]
    if len(pose) == 3:
        heading = np.array([math.cos(float(pose[2])), math.sin(float(pose[2]))])
        aligned = [f for f in near if float(np.dot(f[3], heading)) >= POSE_HEADING_COS]
        near = aligned or [max(near, key=lambda f: float(np.dot(f[3], heading)))]
    return [(s, arc) for _, s, arc, _ in near]


def route(
    graph: RouteGraph,
    start: Tag | str | int | Sequence[float],
    goal: Tag | str | int,
    params: RouteParams | None = None,
) -> Route:
    """Return the shortest legal route from a station or pose to a station, split into legs.

    Parameters
    ----------
    graph : RouteGraph
        The world's route graph.
    start : Tag, str, int or sequence of float
        A station (tag, name or id) or a pose ``(x, y)`` / ``(x, y, heading_rad)`` on the line.
    goal : Tag, str or int
        The goal station. ``route(A, A)`` drives one full lap back to A.
    params : RouteParams, optional
        Overlap, band widths and field parameters.

    Returns
    -------
    Route

    Raises
    ------
    UsageError
        An unknown station name.
    InputError
        A pose off the line, no legal route, or a fork without a tag to switch legs at.
    """
    params = params or RouteParams()
    world = graph.world
    goal_tag = goal if isinstance(goal, Tag) else resolve_station(world, goal)
    if goal_tag.station is None:
        raise InputError(f"tag {goal_tag.id} is not a station")
    goal_node = graph.tag_nodes[goal_tag.id]
    start_tag: Tag | None = None
    start_pose: tuple[float, ...] | None = None
    if isinstance(start, bool):
        raise InputError(f"a route starts at a station or a pose, got {start!r}")
    if isinstance(start, Tag | str | int):
        start_tag = start if isinstance(start, Tag) else resolve_station(world, start)
        node = graph.tag_nodes[start_tag.id]
        sources = [
            ((node, w), 0.0) for w in graph.graph.successors(node) if graph.usable((node, w))
        ]
    else:
        start_pose = tuple(float(v) for v in start)
        sources = _snap_pose(graph, start_pose)
    # Dijkstra over traversals: a virtual source and sink around the usable state graph.
    states = nx.DiGraph()
    for u, v, data in graph.graph.edges(data=True):
        if data["usable"]:
            for nxt in graph.successors((u, v)):
                states.add_edge((u, v), nxt, weight=graph.graph.edges[nxt]["length_m"])
    for s, head in sources:
        states.add_edge("source", s, weight=graph.graph.edges[s]["length_m"] - head)
        if s[1] == goal_node:
            states.add_edge(s, "sink", weight=0.0)
    for u in graph.graph.predecessors(goal_node):
        if graph.usable((u, goal_node)):
            states.add_edge((u, goal_node), "sink", weight=0.0)
    try:
        path = nx.shortest_path(states, "source", "sink", weight="weight")[1:-1]
    except (nx.NetworkXNoPath, nx.NodeNotFound):
        what = start_tag.label if start_tag else f"pose {start_pose}"
        raise InputError(
            f"no legal route from {what} to {goal_tag.label} when the loop runs {world.direction}"
        ) from None
    head = dict(sources)[path[0]]
    nodes = [path[0][0]] + [s[1] for s in path]
    legs = _split_route(graph, nodes, head, start_tag, goal_tag, params)
    return Route(start_tag, start_pose, goal_tag, tuple(legs), tuple(nodes))


def _split_route(
    graph: RouteGraph,
    nodes: list[str],
    head_m: float,
    start_tag: Tag | None,
    goal_tag: Tag,
    params: RouteParams,
) -> list[Leg]:
    edges = list(zip(nodes[:-1], nodes[1:], strict=True))
    on_loop = [bool(graph.graph.edges[e]["loop"]) for e in edges]
    arc = np.concatenate(
        [[0.0], np.cumsum([float(graph.graph.edges[e]["length_m"]) for e in edges])]
    )
    if not any(on_loop):
        return _simple_legs(graph, LegKind.DESCEND, nodes, head_m, 0.0, start_tag, goal_tag, params)
    a = on_loop.index(True)  # first loop edge: nodes[a] is the gateway
    b = len(on_loop) - 1 - on_loop[::-1].index(True)  # last loop edge: nodes[b + 1] the descent
    cuts: list[tuple[float, Tag, LegKind]] = []  # (arclength, tag, kind of the leg ending there)
    begin_s = head_m
    if a > 0:
        s_g = _switch_at(graph, nodes, arc, a)
        cuts.append((s_g, graph.world.tag(graph.fork_tags[nodes[a]]), LegKind.LEAVE))
    d = b + 1
    s_d = float(arc[-1])
    if d < len(nodes) - 1:
        s_d = _switch_at(graph, nodes, arc, d)
        if cuts and s_d <= cuts[-1][0]:
            x, y = graph.node_position(nodes[d])
            raise InputError(
                f"{graph.world.name}: the switch tag of the fork ({x:.3f}, {y:.3f}) m where the "
                "route leaves the loop lies before the one where it joined it"
            )
    exits = {
        u
        for u, v, data in graph.graph.edges(data=True)
        if data["usable"] and not data["loop"] and u in set(graph.loop)
    }
    for i in range(max(a, 1), d):
        if nodes[i] in exits:
            s_x = _switch_at(graph, nodes, arc, i)
            last = cuts[-1][0] if cuts else begin_s
            if last + 1e-6 < s_x < s_d - 1e-6:
                cuts.append((s_x, graph.world.tag(graph.fork_tags[nodes[i]]), LegKind.TRANSIT))
    if d < len(nodes) - 1:
        cuts.append((s_d, graph.world.tag(graph.fork_tags[nodes[d]]), LegKind.TRANSIT))
        cuts.append((float(arc[-1]), goal_tag, LegKind.DESCEND))
    else:
        cuts.append((float(arc[-1]), goal_tag, LegKind.TRANSIT))
    legs: list[Leg] = []
    begin_tag = start_tag
    for end_s, end_tag, kind in cuts:
        i0 = max(int(np.searchsorted(arc, begin_s + 1e-9, side="right")) - 1, 0)
        i0 = min(i0, len(nodes) - 2)
        i1 = max(int(np.searchsorted(arc, end_s - 1e-9, side="left")), i0 + 1)
        legs.extend(
            _simple_legs(
                graph,
                kind,
                nodes[i0 : i1 + 1],
                max(begin_s - float(arc[i0]), 0.0),
                max(float(arc[i1]) - end_s, 0.0),
                begin_tag,
                end_tag,
                params,
            )
        )
        begin_s, begin_tag = end_s, end_tag
    return legs


def _simple_legs(
    graph: RouteGraph,
    kind: LegKind,
    nodes: list[str],
    head_m: float,
    tail_m: float,
    start_tag: Tag | None,
    end_tag: Tag,
    params: RouteParams,
) -> list[Leg]:
    """One leg over ``nodes``, split at the tag nearest its middle while it is not simple."""
    leg = _make_leg(graph, kind, nodes, head_m, tail_m, start_tag, end_tag, params)
    if is_simple(graph, leg):
        return [leg]
    inner = [i for i in range(1, len(nodes) - 1) if _tag_of(graph, nodes[i]) is not None]
    if not inner:
        x, y = graph.node_position(nodes[len(nodes) // 2])
        raise InputError(
            f"{graph.world.name}: the {kind.value} leg from "
            f"{start_tag.label if start_tag else 'the start pose'} to "
            f"{end_tag.label} overlaps itself and has no tag to split it at; add a "
            f"tag near ({x:.3f}, {y:.3f}) m"
        )
    mid = _length(graph, nodes) / 2
    i = min(inner, key=lambda i: abs(_length(graph, nodes[: i + 1]) - mid))
    tag = _tag_of(graph, nodes[i])
    assert tag is not None
    return _simple_legs(
        graph, kind, nodes[: i + 1], head_m, 0.0, start_tag, tag, params
    ) + _simple_legs(graph, kind, nodes[i:], 0.0, tail_m, tag, end_tag, params)
