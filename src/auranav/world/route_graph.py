"""The directed route graph of a world: the line network with tags and travel rules.

Built from the map image and the tag table alone (no per-layout tables):

- every junction must be a Y fork (one *stem*, two *arms* leaving along one tangent); a robot
  passes a fork from the stem to an arm or from an arm to the stem, never arm to arm;
- the *transit loop* is the shortest closed drive in the network (under that rule); it runs in
  the world's ``direction`` (counter-clockwise or clockwise, by its signed area);
- every other track is usable in a direction only if a robot can get there from the loop and
  back to it driving that way; a robot turns round only at a station at a dead end, so side
  loops come out one-way (in the loop's sense) and dead-end spurs two-way;
- tracks no legal drive can use (the inner arcs of a side loop's forks) stay in the graph with
  ``usable=False``.

Graph nodes are strings: ``j<k>`` junctions, ``e<k>`` dead ends, ``t<id>`` tags on a line,
``p<k>``/``v<k>`` helper points. A tag within 2.5 cm of a junction or dead end sits on that node
(node attribute ``tags``). Edge attributes: ``points`` ((N, 2) metres, in travel direction),
``length_m``, ``usable``, ``loop`` (on the transit loop), ``two_way``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Literal

import networkx as nx
import numpy as np

from auranav.errors import InputError, PlacedInputError
from auranav.fields import polyline
from auranav.types import Points
from auranav.world.line_network import LineNetwork, extract_network
from auranav.world.world import Tag, World

Port = Literal["stem", "arm", "pass", "end"]
State = tuple[str, str]
"""A directed traversal (from node, to node) of one edge."""

TRACK_CLASS = (
    "one transit loop; side tracks leave it at Y forks (one stem, two arms along one tangent) "
    "as one-way side loops or two-way dead-end spurs and never branch again"
)
"""The class of tracks the route graph supports, as error messages state it."""
TAG_SNAP_M = 0.02
"""A tag farther than this from every centre line is an error."""
_TURN_COST = 1.0e4
"""Metres charged for taking a diverging arm when looking for the transit loop."""
NODE_SNAP_M = 0.025
"""A tag this close to a junction or dead end sits on that node."""
FORK_TAG_REACH_M = 0.10
"""A switch tag serves a fork it is at most this far from (on either branch, either side of
the tangent point): people put tags where the strokes visibly meet, several centimetres from
the centre lines' tangent point."""


@dataclass(frozen=True, eq=False)
class RouteGraph:
    """A world's route graph.

    Parameters
    ----------
    world : World
        The world it was built from.
    network : LineNetwork
        The extracted line network.
    graph : networkx.DiGraph
        Nodes with ``position_m``, ``kind`` and ``tags``; edges as described in the module doc.
    loop : tuple of str
        The transit loop's nodes in travel order (the first is not repeated at the end).
    tag_nodes : mapping of int to str
        The node of every tag.
    fork_tags : mapping of str to int
        The switch tag of every fork where a route leaves or joins the loop (the fork node to
        the tag id); the tag lies within :data:`FORK_TAG_REACH_M` of the fork, on any branch.
    """

    world: World
    network: LineNetwork
    graph: nx.DiGraph
    loop: tuple[str, ...]
    tag_nodes: Mapping[int, str]
    fork_tags: Mapping[str, int]
    _ports: Mapping[State, Port] = field(repr=False)
    _usable: frozenset[State] = field(repr=False)

    @property
    def loop_length_m(self) -> float:
        """Length of the transit loop in metres."""
        n = len(self.loop)
        return float(
            sum(
                self.graph.edges[self.loop[i], self.loop[(i + 1) % n]]["length_m"] for i in range(n)
            )
        )

    @property
    def loop_edges(self) -> tuple[State, ...]:
        """The transit loop's edges in travel order."""
        n = len(self.loop)
        return tuple((self.loop[i], self.loop[(i + 1) % n]) for i in range(n))

    @property
    def forks(self) -> tuple[str, ...]:
        """The junction nodes."""
        return tuple(n for n, d in self.graph.nodes(data=True) if d["kind"] == "junction")

    def node_position(self, node: str) -> tuple[float, float]:
        """Return the world (x, y) in metres of a node."""
        pos: tuple[float, float] = self.graph.nodes[node]["position_m"]
        return pos

    def tags_at(self, node: str) -> tuple[Tag, ...]:
        """Return the tags on a node."""
        return tuple(self.world.tag(t) for t in self.graph.nodes[node]["tags"])

    def successors(self, state: State) -> list[State]:
        """Return the usable traversals that may follow ``state`` (no turning round)."""
        u, v = state
        return [
            (v, w)
            for w in self.graph.successors(v)
            if (v, w) in self._usable and _legal(self._ports, state, (v, w))
        ]

    def predecessors(self, state: State) -> list[State]:
        """Return the usable traversals that may precede ``state``."""
        u, v = state
        return [
            (w, u)
            for w in self.graph.predecessors(u)
            if (w, u) in self._usable and _legal(self._ports, (w, u), state)
        ]

    def usable(self, state: State) -> bool:
        """Return whether a robot may drive the edge ``state`` in that direction."""
        return state in self._usable


def _legal(ports: Mapping[State, Port], arrive: State, leave: State) -> bool:
    """Whether a robot arriving by ``arrive`` may go on by ``leave`` at their common node."""
    u, v = arrive
    _, w = leave
    if w == u:
        return False
    p_in = ports[(v, u)]
    p_out = ports[(v, w)]
    if p_in == "pass" and p_out == "pass":
        return True
    return {p_in, p_out} == {"stem", "arm"}


def _signed_area(points: Points) -> float:
    x, y = points[:, 0], points[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def _fork_ports(directions: list[np.ndarray], where: tuple[float, float]) -> list[Port]:
    """Classify the three branches of a junction as stem / arms; raise if it is no Y fork."""

    def angle(a: np.ndarray, b: np.ndarray) -> float:
        return math.degrees(math.acos(float(np.clip(np.dot(a, b), -1.0, 1.0))))

    if len(directions) != 3:
        raise PlacedInputError(
            f"X crossing at ({where[0]:.3f}, {where[1]:.3f}) m ({len(directions)} lines meet): "
            f"outside the supported tracks ({TRACK_CLASS})",
            where,
            "X crossing",
        )
    pairs = [(0, 1, 2), (0, 2, 1), (1, 2, 0)]
    i, j, k = min(pairs, key=lambda p: angle(directions[p[0]], directions[p[1]]))
    arms = angle(directions[i], directions[j])
    stem_a, stem_b = angle(directions[k], directions[i]), angle(directions[k], directions[j])
    if arms >= 90 or min(stem_a, stem_b) <= 120:
        headings = sorted(round(math.degrees(math.atan2(d[1], d[0])) % 360) for d in directions)
        straight = max(angle(directions[a], directions[b]) for a, b, _ in pairs) > 150
        what = "T crossing" if straight else "junction that is no Y fork"
        raise PlacedInputError(
            f"{what} at ({where[0]:.3f}, {where[1]:.3f}) m (branches heading "
            f"{', '.join(map(str, headings))} deg): outside the supported tracks ({TRACK_CLASS})",
            where,
            what,
        )
    ports: list[Port] = ["arm", "arm", "arm"]
    ports[k] = "stem"
    return ports


def _diverging_arms(directions: list[np.ndarray], ports: list[Port]) -> list[bool]:
    """Flag the arms a through route does not take: the more sharply turning one of a fork.

    When both arms turn away from the stem's line by similar angles (within 10 deg, and the
    straighter one by at least half as much as the other), both are diverging (a symmetric fork
    has no through route). The second condition keeps thin lines right: the deviations are
    measured a few line widths from the fork, where an arc of a thin line's fork has turned
    less than 10 deg from the straight branch (generated layout 592, 13 mm lines, 0.23 m
    radii: 9.7 deg), and a straight branch that continues the stem is a through route however
    little the arc beside it has turned.
    """
    k = ports.index("stem")
    back = -directions[k]
    dev = [math.degrees(math.acos(float(np.clip(np.dot(d, back), -1.0, 1.0)))) for d in directions]
    arms = [i for i in range(3) if i != k]
    a, b = sorted(arms, key=lambda i: dev[i])
    out = [False, False, False]
    out[b] = True
    out[a] = dev[b] - dev[a] < 10.0 and dev[a] >= 0.5 * dev[b]
    return out


def build_route_graph(
    world: World, network: LineNetwork | None = None, *, fork_tags: bool = True
) -> RouteGraph:
    """Build the route graph of a world.

    Parameters
    ----------
    world : World
        Map and tags.
    network : LineNetwork, optional
        The world's line network, if already extracted (else extracted from ``world.image``).
    fork_tags : bool
        Give every switch fork its tag (and raise when one has none); False leaves
        :attr:`RouteGraph.fork_tags` empty (``world init`` proposes the tags).

    Returns
    -------
    RouteGraph

    Raises
    ------
    InputError
        A tag farther than 2 cm from every line, a junction that is no Y fork, no transit loop,
        or a station that cannot be reached or left.
    """
    where = str(world.source) if world.source else world.name
    net = network if network is not None else extract_network(world.line_mask, world.frame)
    reach = 3 * net.line_width_m
    names = {
        n.id: ("j" if n.kind == "junction" else "e" if n.kind == "end" else "p") + str(n.id)
        for n in net.nodes
    }
    # ---- ports (stem / arm / pass / end) at every edge end of the network
    end_ports: dict[tuple[int, int], Port] = {}  # (edge id, 0 at a / 1 at b)
    diverging_ends: set[tuple[int, int]] = set()
    for node in net.nodes:
        ends = [(e.id, 0) for e in net.edges if e.a == node.id] + [
            (e.id, 1) for e in net.edges if e.b == node.id
        ]
        if node.kind == "end":
            end_ports[ends[0]] = "end"
            continue
        if node.kind == "point" or len(ends) == 2:
            for end in ends:
                end_ports[end] = "pass"
            continue
        dirs = [
            polyline.direction(
                net.edges[e].points if side == 0 else net.edges[e].points[::-1], reach
            )
            for e, side in ends
        ]
        try:
            fork_ports = _fork_ports(dirs, node.position_m)
        except PlacedInputError as error:
            raise error.prefixed(where) from None
        far = [
            polyline.direction(
                net.edges[e].points if side == 0 else net.edges[e].points[::-1], 2 * reach
            )
            for e, side in ends
        ]
        for end, port, div in zip(ends, fork_ports, _diverging_arms(far, fork_ports), strict=True):
            end_ports[end] = port
            if div:
                diverging_ends.add(end)
    # ---- tags: on a node, or on an edge (split there)
    node_tags: dict[int, list[int]] = {n.id: [] for n in net.nodes}
    edge_tags: dict[int, list[tuple[float, Tag]]] = {e.id: [] for e in net.edges}
    for tag in world.tags:
        p = np.array(tag.position_m)
        near_node = min(net.nodes, key=lambda n: math.dist(n.position_m, tag.position_m))
        if (
            near_node.kind != "point"
            and math.dist(near_node.position_m, tag.position_m) <= NODE_SNAP_M
        ):
            node_tags[near_node.id].append(tag.id)
            continue
        nearest = min(
            ((polyline.project(e.points, p), e.id) for e in net.edges), key=lambda item: item[0][0]
        )
        (dist, s_tag, _), edge_id = nearest
        if dist > TAG_SNAP_M:
            raise PlacedInputError(
                f"{where}: tag {tag.label} at ({tag.x_m:g}, {tag.y_m:g}) m is {dist:.3f} m "
                f"from the nearest line (at most {TAG_SNAP_M} m)",
                tag.position_m,
                f"tag {tag.id}: {dist:.3f} m off the line",
            )
        edge_tags[edge_id].append((s_tag, tag))
    # ---- the undirected graph, edges split at tags; ports keyed by (node, neighbour)
    und = nx.Graph()
    ports: dict[State, Port] = {}
    diverging: set[State] = set()  # (node, neighbour): a diverging arm at that node
    for node in net.nodes:
        und.add_node(
            names[node.id],
            position_m=node.position_m,
            kind=node.kind,
            tags=tuple(node_tags[node.id]),
        )
    helper = 0

    def add_piece(u: str, v: str, pts: Points, pu: Port, pv: Port, du: bool, dv: bool) -> None:
        nonlocal helper
        if u == v or und.has_edge(u, v):  # keep the graph simple: insert a helper point
            first, second = polyline.split(pts, polyline.length(pts) / 2)
            mid = f"v{helper}"
            helper += 1
            und.add_node(
                mid, position_m=(float(first[-1, 0]), float(first[-1, 1])), kind="point", tags=()
            )
            add_piece(u, mid, first, pu, "pass", du, False)
            add_piece(mid, v, second, "pass", pv, False, dv)
            return
        und.add_edge(
            u, v, points={(u, v): pts, (v, u): pts[::-1].copy()}, length_m=polyline.length(pts)
        )
        ports[(u, v)] = pu
        ports[(v, u)] = pv
        if du:
            diverging.add((u, v))
        if dv:
            diverging.add((v, u))

    for e in net.edges:
        u, pu, du = names[e.a], end_ports[(e.id, 0)], (e.id, 0) in diverging_ends
        v_final, pv_final = names[e.b], end_ports[(e.id, 1)]
        dv_final = (e.id, 1) in diverging_ends
        rest = e.points
        offset = 0.0
        for s_tag, tag in sorted(edge_tags[e.id], key=lambda item: item[0]):
            first, rest = polyline.split(rest, s_tag - offset)
            offset = s_tag
            t = f"t{tag.id}"
            und.add_node(t, position_m=tag.position_m, kind="tag", tags=(tag.id,))
            add_piece(u, t, first, pu, "pass", du, False)
            u, pu, du = t, "pass", False
        add_piece(u, v_final, rest, pu, pv_final, du, dv_final)
    tag_nodes = {t: n for n, d in und.nodes(data=True) for t in d["tags"]}
    # ---- states and legal transitions
    states = [(u, v) for u, v in und.edges] + [(v, u) for u, v in und.edges]
    length = {s: float(und.edges[s]["length_m"]) for s in states}
    trans = nx.DiGraph()
    trans.add_nodes_from(states)
    for a in states:
        for w in und.neighbors(a[1]):
            b = (a[1], w)
            if _legal(ports, a, b):
                turn = (a[1], a[0]) in diverging or b in diverging
                trans.add_edge(a, b, weight=length[b], loop_weight=length[b] + turn * _TURN_COST)
    # ---- the transit loop: the closed legal drive with the fewest turns onto diverging arms,
    # shortest among those
    best: tuple[float, list[State]] | None = None
    for s in states:
        dist, paths = nx.single_source_dijkstra(trans, s, weight="loop_weight")
        for p in trans.predecessors(s):
            if p in dist:
                total = dist[p] + trans.edges[p, s]["loop_weight"]
                if best is None or total < best[0] - 1e-9:
                    best = (total, paths[p])
    if best is None:
        raise InputError(
            f"{where}: the line network has no closed loop a robot can drive round "
            "(the transit loop)"
        )
    cycle = best[1]
    outline = np.vstack([und.edges[s]["points"][s][:-1] for s in cycle])
    ccw = _signed_area(outline) > 0
    if ccw != (world.direction == "ccw"):
        cycle = [(v, u) for u, v in reversed(cycle)]
    loop_states = set(cycle)
    _check_side_tracks(und, ports, {st[0] for st in cycle}, where)
    banned = {(v, u) for u, v in cycle}
    # ---- usable states. Off the loop a robot drives excursions: it leaves the loop at X, may
    # turn round at a station at a dead end, and comes back onto the loop at Y moving on in
    # the loop's direction; an excursion must take it forward (Y at most half a lap after X),
    # so a side loop runs in the loop's sense and its inner arcs stay unused.
    loop_nodes = [st[0] for st in cycle]
    at = {}
    run = 0.0
    for st in cycle:
        at[st[0]] = run
        run += length[st]
    lap = run
    off = trans.subgraph([st for st in states if st not in loop_states and st not in banned]).copy()
    for st in off.nodes:
        v = st[1]
        if und.nodes[v]["kind"] == "end" and any(
            world.tag(t).station for t in und.nodes[v]["tags"]
        ):
            off.add_edge(st, (v, st[0]), weight=length[(v, st[0])])
    exits = [b for a in cycle for b in trans.successors(a) if b in off]
    entries = [a for b in cycle for a in trans.predecessors(b) if a in off]
    reach_from = {x: nx.descendants(off, x) | {x} for x in exits}
    reach_to = {y: nx.ancestors(off, y) | {y} for y in entries}
    usable_set = set(loop_states)
    for x in exits:
        for y in entries:
            if y in reach_from[x] and (at[y[1]] - at[x[0]]) % lap <= lap / 2:
                usable_set |= reach_from[x] & reach_to[y]
    usable = frozenset(usable_set)
    del loop_nodes
    # ---- the directed graph
    graph = nx.DiGraph()
    for n, d in und.nodes(data=True):
        graph.add_node(n, **d)
    for u, v in und.edges:
        data = und.edges[u, v]
        used = [s for s in ((u, v), (v, u)) if s in usable]
        for s in used:
            graph.add_edge(
                *s,
                points=data["points"][s],
                length_m=data["length_m"],
                usable=True,
                loop=s in loop_states,
                two_way=len(used) == 2,
            )
        if not used:
            graph.add_edge(
                u,
                v,
                points=data["points"][(u, v)],
                length_m=data["length_m"],
                usable=False,
                loop=False,
                two_way=False,
            )
    for tag in world.stations:
        node = tag_nodes[tag.id]
        if not any(graph.edges[s]["usable"] for s in graph.in_edges(node)):
            raise PlacedInputError(
                f"{where}: station {tag.label} cannot be reached (no legal drive "
                f"leads to it when the loop runs {world.direction})",
                tag.position_m,
                f"{tag.station}: cannot be reached",
            )
        if not any(graph.edges[s]["usable"] for s in graph.out_edges(node)):
            raise PlacedInputError(
                f"{where}: station {tag.label} cannot be left (no legal drive "
                f"leads from it back to the loop when it runs {world.direction})",
                tag.position_m,
                f"{tag.station}: cannot be left",
            )
    loop_order = tuple(s[0] for s in cycle)
    chosen = _assign_fork_tags(world, graph, set(loop_order), where) if fork_tags else {}
    return RouteGraph(world, net, graph, loop_order, tag_nodes, chosen, ports, usable)


def _walk(und: nx.Graph, node: str, step: str) -> tuple[str, str]:
    """Follow the line from ``node`` through ``step`` past helper and tag points.

    Returns the first junction or dead end reached and the node just before it.
    """
    prev, here = node, step
    while und.nodes[here]["kind"] in ("tag", "point") and und.degree(here) == 2:
        nxt = next(n for n in und.neighbors(here) if n != prev)
        prev, here = here, nxt
        if here == node:
            break
    return here, prev


def _check_side_tracks(
    und: nx.Graph, ports: Mapping[State, Port], loop: set[str], where: str
) -> None:
    """Refuse a side track that branches again.

    Off the loop every junction must be the Y end of a side track: both arms run straight to
    forks on the loop, the stem to a dead end or to the stem of the track's other Y end.
    """
    for node, data in und.nodes(data=True):
        if data["kind"] != "junction" or node in loop:
            continue
        for neighbour in und.neighbors(node):
            end, before = _walk(und, node, neighbour)
            port = ports[(node, neighbour)]
            kind = und.nodes[end]["kind"]
            if port == "arm":
                ok = end in loop and kind == "junction"
            else:
                ok = kind == "end" or (
                    kind == "junction" and end not in loop and ports[(end, before)] == "stem"
                )
            if not ok:
                x, y = data["position_m"]
                raise PlacedInputError(
                    f"{where}: a side track branches again at ({x:.3f}, {y:.3f}) m: outside "
                    f"the supported tracks ({TRACK_CLASS})",
                    (x, y),
                    "side track branches again",
                )


def _fmt(p: tuple[float, float]) -> str:
    return f"({p[0]:.3f}, {p[1]:.3f}) m"


def switch_forks(graph: nx.DiGraph, loop: Iterable[str]) -> dict[str, str]:
    """Return the forks where a route leaves or joins the loop (the leg logic switches there).

    Parameters
    ----------
    graph : networkx.DiGraph
        A route graph's ``graph``.
    loop : iterable of str
        The transit loop's nodes.

    Returns
    -------
    dict of str to str
        Fork node -> ``"leaves"`` (a usable side track starts there) or ``"joins"``.
    """
    out: dict[str, str] = {}
    for node in loop:
        if graph.nodes[node]["kind"] != "junction":
            continue
        off_out = any(d["usable"] and not d["loop"] for _, _, d in graph.out_edges(node, data=True))
        off_in = any(d["usable"] and not d["loop"] for _, _, d in graph.in_edges(node, data=True))
        if off_out or off_in:
            out[node] = "leaves" if off_out else "joins"
    return out


def _assign_fork_tags(
    world: World, graph: nx.DiGraph, loop: set[str], where: str
) -> dict[str, int]:
    """Give every switch fork (a loop fork a usable side track leaves or joins) its tag.

    Candidates of a fork are the non-station tags within :data:`FORK_TAG_REACH_M` of it. Forks
    with the fewest candidates choose first, each its nearest candidate not yet taken.

    Raises
    ------
    InputError
        A switch fork without a tag in reach (naming the nearest tag), or one whose only
        candidates serve another fork (naming both forks and the tag).
    """
    switch: dict[str, str] = {}  # fork node -> "leaves" / "joins"
    for node in loop:
        if graph.nodes[node]["kind"] != "junction":
            continue
        off_out = any(d["usable"] and not d["loop"] for _, _, d in graph.out_edges(node, data=True))
        off_in = any(d["usable"] and not d["loop"] for _, _, d in graph.in_edges(node, data=True))
        if off_out or off_in:
            switch[node] = "leaves" if off_out else "joins"
    line_tags = [t for t in world.tags if t.station is None]
    candidates: dict[str, list[Tag]] = {}
    for fork in switch:
        p = graph.nodes[fork]["position_m"]
        near = sorted(
            (t for t in line_tags if math.dist(t.position_m, p) <= FORK_TAG_REACH_M),
            key=lambda t: math.dist(t.position_m, p),
        )
        candidates[fork] = near
    taken: dict[int, str] = {}
    out: dict[str, int] = {}
    for fork in sorted(switch, key=lambda f: (len(candidates[f]), f)):
        p = graph.nodes[fork]["position_m"]
        free = [t for t in candidates[fork] if t.id not in taken]
        if free:
            out[fork] = free[0].id
            taken[free[0].id] = fork
            continue
        if candidates[fork]:
            tag = candidates[fork][0]
            other = graph.nodes[taken[tag.id]]["position_m"]
            raise PlacedInputError(
                f"{where}: tag {tag.id} at {_fmt(tag.position_m)} could serve two forks, at "
                f"{_fmt(p)} and at {_fmt(other)} (both within {FORK_TAG_REACH_M} m): give "
                "each fork a tag of its own, nearer to it than to the other",
                p,
                f"fork: tag {tag.id} serves another fork",
            )
        nearest = min(line_tags, key=lambda t: math.dist(t.position_m, p), default=None)
        hint = (
            f"; the nearest tag, {nearest.id} at {_fmt(nearest.position_m)}, is "
            f"{math.dist(nearest.position_m, p):.3f} m away"
            if nearest is not None
            else ""
        )
        raise PlacedInputError(
            f"{where}: no switch tag within {FORK_TAG_REACH_M} m of the fork at {_fmt(p)} where "
            f"a side track {switch[fork]} the loop{hint}",
            p,
            "fork without a switch tag",
        )
    return out


def concatenate(graph: nx.DiGraph, path: Iterable[str]) -> Points:
    """Return the polyline (N, 2) metres of a node path, in travel direction.

    Parameters
    ----------
    graph : networkx.DiGraph
        A route graph's ``graph``; consecutive nodes must be joined by an edge.
    path : iterable of str
        The nodes.

    Returns
    -------
    (N, 2) float64 array
    """
    nodes = list(path)
    pieces: list[Points] = []
    for u, v in zip(nodes[:-1], nodes[1:], strict=True):
        if graph.has_edge(u, v):
            pts = graph.edges[u, v]["points"]
        elif graph.has_edge(v, u):
            pts = graph.edges[v, u]["points"][::-1]
        else:
            raise InputError(f"no edge between nodes {u} and {v}")
        pieces.append(pts if not pieces else pts[1:])
    if not pieces:
        raise InputError("a path needs at least two nodes")
    return np.vstack(pieces)
