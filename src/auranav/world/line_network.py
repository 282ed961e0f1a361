"""Extract the line network (centre lines, forks, dead ends, crossbars) from a map image.

Works on the image alone, so a user-drawn PNG works as well as a rendered layout. Steps (the
prototype lessons of DESIGN.md section 7):

1. drop strokes that touch the image border (a frame) and pieces whose centre line is shorter
   than ``min_piece_m`` (text labels);
2. thin the strokes to one-pixel centre lines and trace them into a graph of junctions, ends and
   pixel chains; collapse junction-to-junction chains shorter than two line widths;
3. turn crossbars (two opposite short perpendicular spurs) into station markers, deleting the
   stub a "+" end leaves past its bar; prune other spurs shorter than two line widths; dissolve
   nodes with two branches;
4. move every Y fork's junction from where the strokes part back to the true tangent point
   (fitting a line or circle to each arm) and re-join the arms with tangent curves;
5. smooth the centre lines (the skeleton of an even-width stroke sits half a pixel off centre)
   and measure lengths on the smoothed curves.

All geometry is traced in pixel indices and converted to world metres with the map's
:class:`~auranav.fields.grid_frame.GridFrame` at the end.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import cv2
import numpy as np
from numpy.typing import NDArray
from scipy.ndimage import gaussian_filter1d

from auranav.errors import InputError
from auranav.fields import polyline
from auranav.fields.grid_frame import GridFrame
from auranav.types import BoolGrid, Points
from auranav.world.skeleton import neighbour_codes, skeletonize

NodeKind = Literal["junction", "end", "point"]

_POPCOUNT = np.array([bin(i).count("1") for i in range(256)], dtype=np.uint8)
_OFFSETS = ((-1, 0), (-1, 1), (0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1))


@dataclass(frozen=True)
class NetworkNode:
    """A junction (three or more branches), a dead end, or a point on a closed line.

    Parameters
    ----------
    id : int
        Index in :attr:`LineNetwork.nodes`.
    position_m : tuple of float
        World (x, y) in metres.
    kind : {"junction", "end", "point"}
        ``"point"`` marks the arbitrary node of a closed line without junctions.
    """

    id: int
    position_m: tuple[float, float]
    kind: NodeKind


@dataclass(frozen=True)
class NetworkEdge:
    """A centre line between two nodes.

    Parameters
    ----------
    id : int
        Index in :attr:`LineNetwork.edges`.
    a, b : int
        End node ids; ``points`` runs from ``a`` to ``b`` (equal for a closed line).
    points : (N, 2) float64 array
        Smoothed centre line, world (x, y) in metres, about one pixel apart.
    length_m : float
        Length of the smoothed curve in metres.
    """

    id: int
    a: int
    b: int
    points: Points
    length_m: float


@dataclass(frozen=True)
class LineNetwork:
    """The line network of a map.

    Parameters
    ----------
    nodes, edges : tuples
        The graph; every edge's ends are nodes.
    markers_m : (M, 2) float64 array
        Positions of the crossbars found (station markers), world metres.
    line_width_m : float
        Stroke width estimated from the image, metres.
    frame : GridFrame
        The map's placement.
    """

    nodes: tuple[NetworkNode, ...]
    edges: tuple[NetworkEdge, ...]
    markers_m: Points
    line_width_m: float
    frame: GridFrame

    def degree(self, node: int) -> int:
        """Return the number of edge ends at ``node`` (a closed edge counts twice)."""
        return sum((e.a == node) + (e.b == node) for e in self.edges)


@dataclass
class _Edge:
    a: int
    b: int
    pts: NDArray[np.float64]  # (N, 2) (row, col) pixel indices, from a to b


@dataclass
class _Graph:
    """Mutable working graph in pixel coordinates."""

    pos: dict[int, NDArray[np.float64]]
    edges: dict[int, _Edge]
    next_node: int = 0
    next_edge: int = 0

    def add_node(self, p: NDArray[np.float64]) -> int:
        n = self.next_node
        self.pos[n] = np.asarray(p, dtype=np.float64)
        self.next_node += 1
        return n

    def add_edge(self, a: int, b: int, pts: NDArray[np.float64]) -> int:
        e = self.next_edge
        self.edges[e] = _Edge(a, b, np.asarray(pts, dtype=np.float64))
        self.next_edge += 1
        return e

    def incident(self, n: int) -> list[tuple[int, bool]]:
        """(edge id, True if the edge starts at n) for every edge end at n."""
        out = []
        for e, edge in self.edges.items():
            if edge.a == n:
                out.append((e, True))
            if edge.b == n:
                out.append((e, False))
        return out

    def degree(self, n: int) -> int:
        return len(self.incident(n))

    def branch(self, e: int, from_start: bool) -> NDArray[np.float64]:
        """Return the edge's points as seen leaving the node at that end."""
        pts = self.edges[e].pts
        return pts if from_start else pts[::-1]

    def set_branch(self, e: int, from_start: bool, pts: NDArray[np.float64]) -> None:
        self.edges[e].pts = pts if from_start else pts[::-1]

    def other(self, e: int, n: int) -> int:
        edge = self.edges[e]
        return edge.b if edge.a == n else edge.a


_arclength = polyline.arclength
_length = polyline.length
_point_at = polyline.point_at
_cut = polyline.cut
_direction = polyline.direction


def _angle_deg(u: NDArray[np.float64], v: NDArray[np.float64]) -> float:
    return math.degrees(math.acos(float(np.clip(np.dot(u, v), -1.0, 1.0))))


def _keep_network_pieces(mask: BoolGrid) -> BoolGrid:
    """Drop the pieces of the drawing that touch the image border (a frame)."""
    count, labels, stats, _ = cv2.connectedComponentsWithStats(
        mask.astype(np.uint8), connectivity=8
    )
    h, w = mask.shape
    keep = np.zeros(count, dtype=np.bool_)
    for i in range(1, count):
        x, y, bw, bh = stats[i, :4]
        keep[i] = x > 0 and y > 0 and x + bw < w and y + bh < h
    out: BoolGrid = keep[labels]
    return out


def _trace(skel: BoolGrid) -> _Graph:
    """Trace a skeleton into junction / end nodes and pixel chains."""
    codes = neighbour_codes(skel)
    count = _POPCOUNT[codes]
    node_px = skel & (count != 2)
    n_clusters, cluster = cv2.connectedComponents(node_px.astype(np.uint8), connectivity=8)
    graph = _Graph({}, {})
    cluster_node: dict[int, int] = {}
    rr, cc = np.nonzero(node_px)
    labels = cluster[rr, cc]
    sizes = np.bincount(labels, minlength=n_clusters)
    mean_r = np.bincount(labels, weights=rr, minlength=n_clusters) / np.maximum(sizes, 1)
    mean_c = np.bincount(labels, weights=cc, minlength=n_clusters) / np.maximum(sizes, 1)
    for k in range(1, n_clusters):
        cluster_node[k] = graph.add_node(np.array([mean_r[k], mean_c[k]]))
    visited = np.zeros_like(skel)

    def neighbours(r: int, c: int) -> list[tuple[int, int]]:
        code = int(codes[r, c])
        return [(r + dr, c + dc) for k, (dr, dc) in enumerate(_OFFSETS) if (code >> k) & 1]

    def follow(start_node: int, r: int, c: int, pr: int, pc: int) -> None:
        # Every chain pixel has exactly two neighbours: the one we came from and the next.
        chain = [(r, c)]
        visited[r, c] = True
        while True:
            nxt = [(a, b) for a, b in neighbours(r, c) if (a, b) != (pr, pc)]
            if not nxt:
                return
            a, b = nxt[0]
            if node_px[a, b]:
                end_node = cluster_node[int(cluster[a, b])]
                pts = np.vstack(
                    [graph.pos[start_node], np.array(chain, dtype=np.float64), graph.pos[end_node]]
                )
                graph.add_edge(start_node, end_node, pts)
                return
            if visited[a, b]:
                return
            pr, pc, r, c = r, c, a, b
            visited[r, c] = True
            chain.append((r, c))

    rows, cols = np.nonzero(node_px)
    for r, c in zip(rows.tolist(), cols.tolist(), strict=True):
        start = cluster_node[int(cluster[r, c])]
        for a, b in neighbours(r, c):
            if node_px[a, b]:
                continue
            if not visited[a, b]:
                follow(start, a, b, r, c)
    # Direct links between two node clusters that touch only diagonally do not occur: touching
    # node pixels are one cluster. Closed lines without any node remain: give each one a node.
    rest = skel & ~visited & ~node_px
    while rest.any():
        r, c = (int(v) for v in np.argwhere(rest)[0])
        node = graph.add_node(np.array([r, c], dtype=np.float64))
        chain = [(r, c)]
        visited[r, c] = True
        pr, pc = r, c
        while True:
            free = [(a, b) for a, b in neighbours(r, c) if not visited[a, b]]
            if not free:
                break
            pr, pc = r, c
            r, c = free[0]
            visited[r, c] = True
            chain.append((r, c))
        del pr, pc
        pts = np.vstack([np.array(chain, dtype=np.float64), graph.pos[node][None]])
        graph.add_edge(node, node, pts)
        rest = skel & ~visited & ~node_px
    return graph


def _drop_small_pieces(graph: _Graph, min_length_px: float) -> None:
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
        total[find(edge.a)] = total.get(find(edge.a), 0.0) + _length(edge.pts)
    for e in [e for e, edge in graph.edges.items() if total[find(edge.a)] < min_length_px]:
        del graph.edges[e]
    for n in [n for n in graph.pos if graph.degree(n) == 0]:
        del graph.pos[n]


def _collapse_short_links(graph: _Graph, max_length_px: float) -> None:
    """Merge junctions joined by an edge shorter than ``max_length_px`` into one node."""
    while True:
        short = [
            (e, _length(edge.pts))
            for e, edge in graph.edges.items()
            if edge.a != edge.b
            and graph.degree(edge.a) >= 3
            and graph.degree(edge.b) >= 3
            and _length(edge.pts) < max_length_px
        ]
        if not short:
            return
        e, length = min(short, key=lambda item: item[1])
        edge = graph.edges.pop(e)
        mid = _point_at(edge.pts, length / 2)
        to_a = _cut(edge.pts, 0.0, length / 2)[::-1]  # mid -> a
        to_b = _cut(edge.pts, length / 2, length)  # mid -> b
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


def _spurs(graph: _Graph, n: int, max_length_px: float) -> list[tuple[int, bool]]:
    """Edges from n to a dead end, no longer than ``max_length_px``."""
    out = []
    for e, from_start in graph.incident(n):
        other = graph.other(e, n)
        if other != n and graph.degree(other) == 1 and _length(graph.edges[e].pts) <= max_length_px:
            out.append((e, from_start))
    return out


def _remove_edge(graph: _Graph, e: int) -> None:
    edge = graph.edges.pop(e)
    for n in {edge.a, edge.b}:
        if n in graph.pos and graph.degree(n) == 0:
            del graph.pos[n]


def _find_crossbars(graph: _Graph, bar_px: float, reach_px: float) -> list[NDArray[np.float64]]:
    """Replace crossbars by markers: two opposite short spurs at one node (+ a '+' stub)."""
    markers: list[NDArray[np.float64]] = []
    for n in list(graph.pos):
        if n not in graph.pos:
            continue
        spurs = _spurs(graph, n, bar_px)
        if len(spurs) < 2:
            continue
        dirs = {e: _direction(graph.branch(e, s), reach_px) for e, s in spurs}
        best = None
        for i, (e1, _) in enumerate(spurs):
            for e2, _ in spurs[i + 1 :]:
                angle = _angle_deg(dirs[e1], dirs[e2])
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
            abs(float(np.dot(bar, _direction(graph.branch(e, s), reach_px)))) > 0.5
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
                _angle_deg(
                    _direction(graph.branch(stub, stub_start), reach_px),
                    _direction(graph.branch(line, line_start), reach_px),
                )
                > 150
            ):
                _remove_edge(graph, stub)
    return markers


def _prune_spurs(graph: _Graph, max_length_px: float) -> None:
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


def _dissolve_pass_nodes(graph: _Graph, keep: set[int]) -> None:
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


def _circle_distance(
    q: NDArray[np.float64], normal: NDArray[np.float64], kappa: float
) -> NDArray[np.float64]:
    """Signed distance of points q (relative to T) from the circle of curvature kappa through T.

    The circle is tangent at T to the line with unit normal ``normal``; kappa may be 0 (the
    line itself). Rationalised form, exact and stable for kappa -> 0.
    """
    nq = q @ normal
    qq = np.einsum("ij,ij->i", q, q)
    root = np.sqrt(np.maximum(1.0 - 2.0 * kappa * nq + kappa**2 * qq, 0.0))
    return (kappa * qq - 2.0 * nq) / (1.0 + root)  # type: ignore[no-any-return]


def _circle_distance_jacobian(
    q: NDArray[np.float64], theta: float, kappa: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Return the derivatives of :func:`_circle_distance` by T (N, 2), tangent angle, kappa.

    The normal is ``(-sin theta, cos theta)``; q is relative to T.
    """
    normal = np.array([-math.sin(theta), math.cos(theta)])
    dnormal = np.array([-math.cos(theta), -math.sin(theta)])
    nq = q @ normal
    mq = q @ dnormal
    qq = np.einsum("ij,ij->i", q, q)
    root = np.sqrt(np.maximum(1.0 - 2.0 * kappa * nq + kappa**2 * qq, 0.0))
    safe = np.maximum(root, 1e-12)
    a = kappa * qq - 2.0 * nq
    b = 1.0 + root
    da_dt = -2.0 * kappa * q + 2.0 * normal
    db_dt = (kappa * normal - kappa**2 * q) / safe[:, None]
    d_t = (da_dt * b[:, None] - a[:, None] * db_dt) / (b**2)[:, None]
    d_theta = (-2.0 * mq * b - a * (-kappa * mq / safe)) / b**2
    d_kappa = (qq * b - a * ((-nq + kappa * qq) / safe)) / b**2
    return d_t, d_theta, d_kappa


def _fit_fork(
    stem: NDArray[np.float64],
    arms: tuple[NDArray[np.float64], NDArray[np.float64]],
    width_px: float,
) -> NDArray[np.float64] | None:
    """Return the tangent point of a Y fork, or None when the fit is not trustworthy.

    All three branches leave the true junction T along one tangent line; each is modelled near T
    as a circle (or line) of its own curvature through T. The arms are fitted on their clean
    parts (past where the strokes separate), the stem on its part beyond T; T, the tangent angle
    and the three curvatures are fitted together (Gauss-Newton), re-choosing the stem window
    from the current T a few times.
    """
    from scipy.optimize import least_squares

    w = width_px
    arm_pts = []
    for arm in arms:
        length = _length(arm)
        s1 = min(7 * w, length - 1.5 * w)
        if s1 - w < 1.5 * w:
            return None
        arm_pts.append(_cut(arm, w, s1))
    stem_len = _length(stem)
    stem_arc = _arclength(stem)
    stem_dir = _direction(stem, 3 * w)
    t = stem[0] + 3 * w * stem_dir  # first guess: a little behind the skeleton junction
    theta = math.atan2(-stem_dir[1], -stem_dir[0])
    params = np.array([t[0], t[1], theta, 0.0, 0.0, 0.0])
    for _ in range(3):
        s_t = float(stem_arc[int(np.argmin(np.linalg.norm(stem - params[:2], axis=1)))])
        lo, hi = s_t + 0.5 * w, min(s_t + 6 * w, stem_len - 2 * w)
        if hi - lo < 1.5 * w:
            return None
        stem_pts = _cut(stem, lo, hi)

        def residuals(
            x: NDArray[np.float64], stem_pts: NDArray[np.float64] = stem_pts
        ) -> NDArray[np.float64]:
            tp = x[:2]
            normal = np.array([-math.sin(x[2]), math.cos(x[2])])
            return np.concatenate(
                [
                    _circle_distance(stem_pts - tp, normal, x[3]),
                    _circle_distance(arm_pts[0] - tp, normal, x[4]),
                    _circle_distance(arm_pts[1] - tp, normal, x[5]),
                ]
            )

        def jacobian(
            x: NDArray[np.float64], stem_pts: NDArray[np.float64] = stem_pts
        ) -> NDArray[np.float64]:
            blocks = (stem_pts, arm_pts[0], arm_pts[1])
            rows = []
            for k, pts in enumerate(blocks):
                d_t, d_theta, d_kappa = _circle_distance_jacobian(pts - x[:2], x[2], x[3 + k])
                block = np.zeros((len(pts), 6))
                block[:, :2] = d_t
                block[:, 2] = d_theta
                block[:, 3 + k] = d_kappa
                rows.append(block)
            return np.vstack(rows)

        fit = least_squares(
            residuals,
            params,
            jac=jacobian,
            method="lm",
            x_scale=[w, w, 0.1, 0.01, 0.01, 0.01],
        )
        if not fit.success or not np.all(np.isfinite(fit.x)):
            return None
        params = fit.x
    rms = float(np.sqrt(np.mean(fit.fun**2)))
    if rms > 0.5 * w:
        return None
    return params[:2].copy()


def _fix_forks(graph: _Graph, width_px: float) -> None:
    """Move each Y fork's node back along its stem to the branches' common tangent point."""
    reach = 3 * width_px
    for n in list(graph.pos):
        inc = graph.incident(n)
        if len(inc) != 3 or len({e for e, _ in inc}) != 3:
            continue
        branches = [graph.branch(e, s) for e, s in inc]
        dirs = [_direction(b, reach) for b in branches]
        pairs = [(0, 1, 2), (0, 2, 1), (1, 2, 0)]
        i, j, k = min(pairs, key=lambda p: _angle_deg(dirs[p[0]], dirs[p[1]]))
        if (
            _angle_deg(dirs[i], dirs[j]) >= 90
            or min(_angle_deg(dirs[k], dirs[i]), _angle_deg(dirs[k], dirs[j])) <= 120
        ):
            continue  # not a Y fork (the route graph reports it)
        stem = branches[k]
        t = _fit_fork(stem, (branches[i], branches[j]), width_px)
        if t is None:
            continue
        # T must lie on the stem, behind the skeleton junction
        arc = _arclength(stem)
        dist = np.linalg.norm(stem - t, axis=1)
        m = int(np.argmin(dist))
        s_t = float(arc[m])
        if dist[m] > width_px or not (
            0.0 < s_t < min(8 * width_px, _length(stem) - 1.5 * width_px)
        ):
            continue
        t_on = _point_at(stem, s_t)
        graph.pos[n] = t_on.copy()
        e_s, s_s = inc[k]
        graph.set_branch(e_s, s_s, np.vstack([t_on, stem[m + 1 :]]))
        for (e_arm, s_arm), arm in zip((inc[i], inc[j]), (branches[i], branches[j]), strict=True):
            # re-join: a tangent blend from T to the arm's clean part, one line width past
            # where the strokes part
            s0 = 1.0 * width_px
            p0 = _point_at(arm, s0)
            rest = arm[_arclength(arm) > s0]
            lead = _blend(t_on, -_direction(stem, reach), p0, _direction(rest, reach))
            graph.set_branch(e_arm, s_arm, np.vstack([lead, p0, rest]))


def _blend(
    p0: NDArray[np.float64],
    d0: NDArray[np.float64],
    p1: NDArray[np.float64],
    d1: NDArray[np.float64],
) -> NDArray[np.float64]:
    """Points of a cubic Hermite curve from p0 (heading d0) to p1 (heading d1), p1 excluded."""
    chord = float(np.linalg.norm(p1 - p0))
    n = max(2, int(math.ceil(chord)) + 1)
    t = np.linspace(0.0, 1.0, n)[:-1, None]
    h00 = 2 * t**3 - 3 * t**2 + 1
    h10 = t**3 - 2 * t**2 + t
    h01 = -2 * t**3 + 3 * t**2
    h11 = t**3 - t**2
    out: NDArray[np.float64] = h00 * p0 + h10 * chord * d0 + h01 * p1 + h11 * chord * d1
    return out


def _smooth(pts: NDArray[np.float64], sigma_px: float, closed: bool) -> NDArray[np.float64]:
    """Resample to 1 px spacing and smooth with a Gaussian along the curve; ends stay put."""
    arc = _arclength(pts)
    total = float(arc[-1])
    if total == 0:
        return pts[:1].copy()
    n = max(2, int(math.ceil(total)) + 1)
    s = np.linspace(0.0, total, n)
    res = np.column_stack([np.interp(s, arc, pts[:, 0]), np.interp(s, arc, pts[:, 1])])
    if closed:
        body = res[:-1]
        out = np.column_stack(
            [gaussian_filter1d(body[:, d], sigma_px, mode="wrap") for d in (0, 1)]
        )
        return np.vstack([out, out[:1]])
    pad = min(int(4 * sigma_px) + 1, n - 1)
    head = 2 * res[0] - res[1 : pad + 1][::-1]  # point reflection keeps end point and tangent
    tail = 2 * res[-1] - res[-pad - 1 : -1][::-1]
    ext = np.vstack([head, res, tail])
    out = np.column_stack([gaussian_filter1d(ext[:, d], sigma_px, mode="nearest") for d in (0, 1)])
    out = out[pad : pad + n]
    out[0], out[-1] = res[0], res[-1]
    return out


def extract_network(
    mask: BoolGrid,
    frame: GridFrame,
    *,
    min_piece_m: float = 0.25,
    crossbar_max_m: float = 0.10,
) -> LineNetwork:
    """Extract the line network of a drawing.

    Parameters
    ----------
    mask : (H, W) bool array
        True on the drawn lines (row 0 at the top).
    frame : GridFrame
        Placement of the mask in the world.
    min_piece_m : float
        Pieces of the drawing whose centre lines are shorter than this are dropped (labels).
    crossbar_max_m : float
        Longest half-bar of a crossbar (from the line's centre to the bar's end), metres.

    Returns
    -------
    LineNetwork

    Raises
    ------
    InputError
        The drawing holds no line network.
    """
    mask = np.asarray(mask, dtype=np.bool_)
    if mask.shape != frame.shape:
        raise InputError(f"mask shape {mask.shape} does not match the map frame {frame.shape}")
    res = frame.resolution_m
    lines = _keep_network_pieces(mask)
    skel = skeletonize(lines)
    graph = _trace(skel)
    _drop_small_pieces(graph, min_piece_m / res)
    if not graph.edges:
        raise InputError(
            "the map holds no line network (no stroke away from the border with a centre line "
            f"of at least {min_piece_m} m)"
        )
    dist = cv2.distanceTransform(lines.astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    on = np.vstack([e.pts[1:-1] for e in graph.edges.values() if len(e.pts) > 2]).astype(np.intp)
    width_px = max(2.0 * float(np.median(dist[on[:, 0], on[:, 1]])) - 0.5, 1.0)
    reach = 2 * width_px
    _collapse_short_links(graph, 2 * width_px)
    markers = _find_crossbars(graph, crossbar_max_m / res, reach)
    _prune_spurs(graph, 2 * width_px)
    _collapse_short_links(graph, 2 * width_px)
    _dissolve_pass_nodes(graph, keep=set())
    _fix_forks(graph, width_px)

    node_ids = sorted(
        graph.pos, key=lambda n: (round(float(graph.pos[n][1])), round(float(-graph.pos[n][0])))
    )
    index = {n: i for i, n in enumerate(node_ids)}
    nodes = []
    for n in node_ids:
        deg = graph.degree(n)
        kind: NodeKind = "end" if deg == 1 else "junction" if deg >= 3 else "point"
        xy = frame.to_world(graph.pos[n][0], graph.pos[n][1])
        nodes.append(NetworkNode(index[n], (float(xy[0]), float(xy[1])), kind))
    edges: list[NetworkEdge] = []
    for edge in sorted(graph.edges.values(), key=lambda e: (index[e.a], index[e.b], len(e.pts))):
        pts = _smooth(edge.pts, max(width_px / 2, 1.0), closed=edge.a == edge.b)
        world = frame.to_world(pts[:, 0], pts[:, 1])
        edges.append(NetworkEdge(len(edges), index[edge.a], index[edge.b], world, _length(world)))
    marker_xy = (
        frame.to_world(np.array([m[0] for m in markers]), np.array([m[1] for m in markers]))
        if markers
        else np.zeros((0, 2))
    )
    return LineNetwork(tuple(nodes), tuple(edges), marker_xy.reshape(-1, 2), width_px * res, frame)
