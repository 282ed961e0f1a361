"""Random track layouts for tests and benchmarks, tagged the way a person tags a drawing.

:func:`generate_layout` draws one layout of the family below from a seed, or raises
:class:`LayoutRejected` when a draw falls outside it; :func:`generate_layouts` draws until it has
``count`` layouts and says how many draws it rejected.

The family (every layout drawn here satisfies all of it; a draw that does not is rejected)
------------------------------------------------------------------------------------------------
- **Transit loop**: one closed line, a rounded polygon of one of four shapes: ``stadium``
  (two straights, two semicircles), ``rounded_rectangle``, ``L`` and ``U`` (rectilinear outlines
  with convex and concave rounded corners); width 1.4-3.0 m plus 0.35 m per side track,
  height 0.9-2.0 m, corner radii at least 0.15 m; travel ``ccw`` or ``cw`` at random.
- **Side tracks** leave straight edges of the loop on its outside, at least 0.25 m from an
  edge's corners: 1-4 one-way **side loops** (two Y ends joined by a line with a station
  crossbar half-way) and 0-3 two-way dead-end **spurs** (one Y end, a straight stem ending in a
  T crossbar with the station). Every Y end is two quarter arcs of one radius ``r`` tangent to
  the loop (the AAL's fork), ``r`` 0.10-0.25 m and at least 4.5 line widths. A side track
  never branches again.
- **Clearances**: different tracks at least 0.2 m apart everywhere (their forks on the loop
  excepted); forks of different side tracks at least 0.3 m apart; the drawing at least
  0.15 m inside the map border.
- **Lines**: width 12-30 mm, resolution 2-5 mm/px, at least 5 px per line width.
- **Tags** as a person places them: a station tag within 1 cm of each crossbar centre; a switch
  tag at every fork the leg logic needs (where a route leaves or joins the loop), put at the
  *visible* junction - where the branch's centre line is half a line width off the loop's,
  ``sqrt(r * w)`` along the line from the tangent point - moved +-3 cm along the line, on the
  loop or on the branch (at random); the visible junction at most 5.5 cm from the tangent
  point (so ``r * w <= 0.055**2``: with the 4.5 line widths above, lines wider than 27 mm are
  always rejected), so every switch tag lies within 10 cm of its fork; one line tag on the
  loop far from every fork.

Everything is in metres in the world frame (origin at the map's lower-left corner).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from auranav.errors import InputError
from auranav.types import Points
from auranav.world.layout import Arc, Crossbar, Element, Layout, Line
from auranav.world.world import Direction, Tag, World, make_world

LoopShape = Literal["stadium", "rounded_rectangle", "L", "U"]
LOOP_SHAPES: tuple[LoopShape, ...] = ("stadium", "rounded_rectangle", "L", "U")

LINE_WIDTH_M = (0.012, 0.030)
RESOLUTION_M = (0.002, 0.005)
MIN_PX_PER_LINE = 5.0
FORK_RADIUS_M = (0.10, 0.25)
FORK_RADIUS_PER_LINE = 4.5
MIN_TRACK_GAP_M = 0.20
MIN_FORK_GAP_M = 0.30
CORNER_MARGIN_M = 0.25
BORDER_M = 0.15
MAX_VISIBLE_JUNCTION_M = 0.055
TAG_JITTER_M = 0.03


class LayoutRejected(Exception):
    """A draw fell outside the generator's family (the message says which rule)."""


@dataclass(frozen=True)
class GeneratedLayout:
    """One generated layout with its tags.

    Parameters
    ----------
    seed : int
        The seed it was drawn from.
    shape : str
        Loop shape (one of :data:`LOOP_SHAPES`).
    layout : Layout
        The drawing.
    resolution_m : float
        Metres per pixel of its map.
    direction : {"ccw", "cw"}
        Travel sense of the loop.
    tags : tuple of Tag
        Station, switch and line tags.
    side_loops, spurs : int
        How many of each side track it has.
    """

    seed: int
    shape: str
    layout: Layout
    resolution_m: float
    direction: Direction
    tags: tuple[Tag, ...]
    side_loops: int
    spurs: int

    @property
    def name(self) -> str:
        """``gen-<seed>``."""
        return f"gen-{self.seed}"

    def world(self) -> World:
        """Render the layout at its resolution and return the world."""
        from auranav.world.render import layout_frame, render_layout

        frame = layout_frame(self.layout, self.resolution_m)
        return make_world(
            self.name,
            render_layout(self.layout, frame),
            frame,
            self.direction,
            self.tags,
            layout=self.layout,
        )

    def spec(self) -> dict[str, Any]:
        """Return the world-file mapping (YAML-ready) of this layout."""
        elements: list[dict[str, Any]] = []
        for e in self.layout.elements:
            if isinstance(e, Line):
                elements.append({"line": {"from": list(e.start_m), "to": list(e.end_m)}})
            elif isinstance(e, Arc):
                elements.append(
                    {
                        "arc": {
                            "centre": list(e.centre_m),
                            "radius": e.radius_m[0],
                            "start_deg": e.start_deg,
                            "end_deg": e.end_deg,
                        }
                    }
                )
            elif isinstance(e, Crossbar):
                elements.append(
                    {
                        "crossbar": {
                            "centre": list(e.centre_m),
                            "length": e.length_m,
                            "angle_deg": e.angle_deg,
                        }
                    }
                )
        tags: list[dict[str, Any]] = []
        for t in self.tags:
            item: dict[str, Any] = {"id": t.id, "x": round(t.x_m, 4), "y": round(t.y_m, 4)}
            if t.station:
                item["station"] = t.station
            tags.append(item)
        return {
            "name": self.name,
            "direction": self.direction,
            "map": {"resolution": self.resolution_m, "origin": [0.0, 0.0]},
            "layout": {
                "size": list(self.layout.size_m),
                "line_width": self.layout.line_width_m,
                "elements": elements,
            },
            "tags": tags,
        }


@dataclass(frozen=True)
class _Edge:
    """A straight edge of the loop, in ccw order: start point, unit direction, length."""

    start: np.ndarray
    u: np.ndarray
    length: float

    @property
    def n(self) -> np.ndarray:
        """Outward normal (right of the ccw direction)."""
        return np.array([self.u[1], -self.u[0]])

    def at(self, t: float, d: float) -> np.ndarray:
        """World point at ``t`` along the edge and depth ``d`` outside it."""
        return self.start + t * self.u + d * self.n

    def angle_deg(self, local_deg: float) -> float:
        """World angle of a local direction (the local frame (u, n) is left-handed)."""
        return math.degrees(math.atan2(self.u[1], self.u[0])) - local_deg

    def arc(self, t: float, d: float, r: float, a0: float, a1: float) -> Arc:
        """Local counter-clockwise arc [a0, a1] deg around (t, d) as a world element."""
        c = self.at(t, d)
        w0, w1 = self.angle_deg(a1), self.angle_deg(a0)
        shift = 360.0 * math.floor(w0 / 360.0)
        return Arc((float(c[0]), float(c[1])), (r, r), w0 - shift, w1 - shift)

    def line(self, t0: float, d0: float, t1: float, d1: float) -> Line:
        a, b = self.at(t0, d0), self.at(t1, d1)
        return Line((float(a[0]), float(a[1])), (float(b[0]), float(b[1])))


def _outline(
    shape: LoopShape, tracks: int, rng: np.random.Generator
) -> tuple[list[np.ndarray], float]:
    """Vertices (ccw) of the loop's outline (longer with more side tracks), corner radius."""
    w = float(rng.uniform(1.4, 3.0)) + 0.35 * tracks
    h = float(rng.uniform(0.9, 2.0))
    if shape == "stadium":
        h = min(h, 1.4)
        verts = [(0, 0), (w, 0), (w, h), (0, h)]
        return [np.array(v, dtype=float) for v in verts], h / 2
    if shape == "rounded_rectangle":
        verts = [(0, 0), (w, 0), (w, h), (0, h)]
        return [np.array(v, dtype=float) for v in verts], float(rng.uniform(0.15, min(0.5, h / 3)))
    r = float(rng.uniform(0.15, 0.3))
    if shape == "L":
        w, h = max(w, 2.0), max(h, 1.5)
        a = float(rng.uniform(0.7, w - 0.9))
        b = float(rng.uniform(0.7, h - 0.7))
        verts = [(0, 0), (w, 0), (w, b), (a, b), (a, h), (0, h)]
        return [np.array(v, dtype=float) for v in verts], r
    w, h = max(w, 2.2), max(h, 1.5)
    a = float(rng.uniform(0.7, (w - 0.8) / 2))  # arm width; notch at least 0.8 m wide
    b = float(rng.uniform(0.6, h - 0.8))  # notch bottom
    verts = [(0, 0), (w, 0), (w, h), (w - a, h), (w - a, b), (a, b), (a, h), (0, h)]
    return [np.array(v, dtype=float) for v in verts], r


def _rounded_loop(verts: list[np.ndarray], r: float) -> tuple[list[Element], list[_Edge]]:
    """Lines and corner arcs of a rounded polygon, and its straight edges (ccw)."""
    k = len(verts)
    elements: list[Element] = []
    edges: list[_Edge] = []
    ins: list[np.ndarray] = []
    outs: list[np.ndarray] = []
    for i in range(k):
        v, p, q = verts[i], verts[i - 1], verts[(i + 1) % k]
        d_in = (v - p) / np.linalg.norm(v - p)
        d_out = (q - v) / np.linalg.norm(q - v)
        start, end = v - r * d_in, v + r * d_out
        left = np.array([-d_in[1], d_in[0]])
        turn_left = float(d_in[0] * d_out[1] - d_in[1] * d_out[0]) > 0
        centre = start + r * left if turn_left else start - r * left
        a_start = math.degrees(math.atan2(*(start - centre)[::-1]))
        a_end = math.degrees(math.atan2(*(end - centre)[::-1]))
        lo, hi = (a_start, a_end) if turn_left else (a_end, a_start)
        hi = lo + ((hi - lo) % 360.0)
        lo, hi = lo % 360.0, lo % 360.0 + (hi - lo)
        elements.append(Arc((float(centre[0]), float(centre[1])), (r, r), lo, hi))
        ins.append(start)
        outs.append(end)
    for i in range(k):
        a, b = outs[i], ins[(i + 1) % k]
        length = float(np.linalg.norm(b - a))
        if length > 1e-9:
            elements.append(Line((float(a[0]), float(a[1])), (float(b[0]), float(b[1]))))
            edges.append(_Edge(a, (b - a) / length, length))
    return elements, edges


@dataclass
class _Track:
    kind: Literal["side_loop", "spur"]
    edge: _Edge
    ends: tuple[float, ...]  # stem positions along the edge
    r: float
    elements: list[Element]
    station: np.ndarray
    fork_t: tuple[float, float]  # (first, last) fork positions along the edge


def _y_end(edge: _Edge, c: float, r: float) -> list[Element]:
    return [edge.arc(c - r, r, r, 270.0, 360.0), edge.arc(c + r, r, r, 180.0, 270.0)]


def _side_loop(edge: _Edge, c1: float, width: float, depth: float, r: float, rc: float) -> _Track:
    c2 = c1 + width
    elements = _y_end(edge, c1, r) + _y_end(edge, c2, r)
    elements += [
        edge.line(c1, r, c1, depth - rc),
        edge.arc(c1 + rc, depth - rc, rc, 90.0, 180.0),
        edge.line(c1 + rc, depth, c2 - rc, depth),
        edge.arc(c2 - rc, depth - rc, rc, 0.0, 90.0),
        edge.line(c2, depth - rc, c2, r),
    ]
    mid = edge.at((c1 + c2) / 2, depth)
    bar = math.degrees(math.atan2(edge.n[1], edge.n[0]))
    elements.append(Crossbar((float(mid[0]), float(mid[1])), 0.15, bar))
    return _Track("side_loop", edge, (c1, c2), r, elements, mid, (c1 - r, c2 + r))


def _spur(edge: _Edge, c: float, length: float, r: float) -> _Track:
    end = edge.at(c, length)
    bar = math.degrees(math.atan2(edge.u[1], edge.u[0]))
    elements = _y_end(edge, c, r) + [
        edge.line(c, r, c, length),
        Crossbar((float(end[0]), float(end[1])), 0.15, bar),
    ]
    return _Track("spur", edge, (c,), r, elements, end, (c - r, c + r))


def _sample(elements: list[Element], step: float, width: float) -> Points:
    layout = Layout((1.0, 1.0), width, tuple(elements))
    return np.concatenate(layout.polylines(step))


def _min_gap(a: Points, b: Points) -> float:
    from scipy.spatial import cKDTree

    d, _ = cKDTree(a).query(b)
    return float(np.min(d))


def _switch_tag(
    track: _Track, fork_t: float, arm_sign: int, w: float, rng: np.random.Generator
) -> np.ndarray:
    """Return where a person puts the tag of a fork.

    The fork is at ``fork_t`` along the edge; its arm leaves toward ``arm_sign`` (+1 along the
    edge, -1 against it).
    """
    edge, r = track.edge, track.r
    s = math.sqrt(r * w) + float(rng.uniform(-TAG_JITTER_M, TAG_JITTER_M))
    if s <= 0 or rng.random() < 0.5:  # on the loop (either side of the tangent point)
        return edge.at(fork_t + arm_sign * s, 0.0)
    # on the branch's arc, arclength s from the tangent point
    centre_t = fork_t
    phi = s / r
    t = centre_t + arm_sign * r * math.sin(phi)
    d = r * (1 - math.cos(phi))
    return edge.at(t, d)


def generate_layout(
    seed: int,
    *,
    resolution_m: float | None = None,
    line_width_m: float | None = None,
) -> GeneratedLayout:
    """Draw one layout of the family (module docstring) from ``seed``.

    Parameters
    ----------
    seed : int
        Seed of the draw (same seed, same layout).
    resolution_m : float, optional
        Fix the map resolution (metres per pixel) instead of drawing it (2-5 mm/px); the line
        width is then drawn so that it spans at least 5 px.
    line_width_m : float, optional
        Fix the line width instead of drawing it (12-30 mm).

    Returns
    -------
    GeneratedLayout

    Raises
    ------
    LayoutRejected
        The draw falls outside the family (the message says which rule).
    """
    rng = np.random.default_rng(seed)
    res = float(rng.uniform(*RESOLUTION_M)) if resolution_m is None else float(resolution_m)
    lo_w = LINE_WIDTH_M[0] if resolution_m is None else max(LINE_WIDTH_M[0], 5 * res)
    w = float(rng.uniform(lo_w, LINE_WIDTH_M[1])) if line_width_m is None else line_width_m
    if w / res < MIN_PX_PER_LINE:
        raise LayoutRejected(f"{w * 1000:.1f} mm lines at {res * 1000:.1f} mm/px: under 5 px")
    r_lo = max(FORK_RADIUS_M[0], FORK_RADIUS_PER_LINE * w)
    r_hi = min(FORK_RADIUS_M[1], MAX_VISIBLE_JUNCTION_M**2 / w)
    if r_lo > r_hi:
        raise LayoutRejected(
            f"{w * 1000:.1f} mm lines: no fork radius is both {FORK_RADIUS_PER_LINE:g} line widths "
            f"and close enough for the visible junction to lie {MAX_VISIBLE_JUNCTION_M} m from "
            "the tangent point"
        )
    shape: LoopShape = LOOP_SHAPES[int(rng.integers(len(LOOP_SHAPES)))]
    n_loops = int(rng.integers(1, 5))
    n_spurs = int(rng.integers(0, 4))
    verts, corner = _outline(shape, n_loops + n_spurs, rng)
    loop_elements, edges = _rounded_loop(verts, corner)
    direction: Direction = "ccw" if rng.random() < 0.5 else "cw"
    kinds = ["side_loop"] * n_loops + ["spur"] * n_spurs
    rng.shuffle(kinds)
    # free intervals on every edge (t along the edge) where a side track may go
    free: list[list[tuple[float, float]]] = [
        [(CORNER_MARGIN_M, e.length - CORNER_MARGIN_M)] if e.length > 2 * CORNER_MARGIN_M else []
        for e in edges
    ]
    loop_pts = _sample(loop_elements, 0.01, w)
    tracks: list[_Track] = []
    for kind in kinds:
        for _attempt in range(20):
            r = float(
                rng.uniform(max(FORK_RADIUS_M[0], FORK_RADIUS_PER_LINE * w), FORK_RADIUS_M[1])
            )
            if math.sqrt(r * w) > MAX_VISIBLE_JUNCTION_M:
                r = MAX_VISIBLE_JUNCTION_M**2 / w
            if kind == "side_loop":
                width = float(rng.uniform(max(0.3, 2 * r + 0.1), 0.9))
                span = width + 2 * r
            else:
                width = 0.0
                span = 2 * r
            options = [(i, a, b) for i, spans in enumerate(free) for a, b in spans if b - a >= span]
            if not options:
                continue
            i, a, b = options[int(rng.integers(len(options)))]
            t0 = float(rng.uniform(a, b - span))
            edge = edges[i]
            if kind == "side_loop":
                depth = float(rng.uniform(r + 0.25, r + 0.6))
                rc = float(rng.uniform(0.1, min(0.2, width / 2, depth - r)))
                track = _side_loop(edge, t0 + r, width, depth, r, rc)
            else:
                track = _spur(edge, t0 + r, float(rng.uniform(r + 0.25, r + 0.6)), r)
            pts = _sample(track.elements, 0.01, w)
            # clear of the loop beyond its own edge, and of the other tracks
            others = [p for p in (_sample(t.elements, 0.01, w) for t in tracks)]
            far = (
                np.linalg.norm(
                    pts - edge.start - np.outer((pts - edge.start) @ edge.u, edge.u), axis=1
                )
                > MIN_TRACK_GAP_M
            )
            away = pts[far]
            if len(away) and _min_gap(loop_pts, away) < MIN_TRACK_GAP_M - 1e-6:
                continue
            if any(_min_gap(o, pts) < MIN_TRACK_GAP_M for o in others):
                continue
            tracks.append(track)
            cut_a, cut_b = t0 - MIN_FORK_GAP_M, t0 + span + MIN_FORK_GAP_M
            free[i] = [
                piece
                for s0, s1 in free[i]
                for piece in ((s0, min(s1, cut_a)), (max(s0, cut_b), s1))
                if piece[1] - piece[0] > 0
            ]
            break
        else:
            raise LayoutRejected(f"no room for a {kind.replace('_', ' ')} on a {shape} loop")
    elements: list[Element] = list(loop_elements) + [e for t in tracks for e in t.elements]
    everything = _sample(elements, 0.01, w)
    lo = everything.min(axis=0)
    hi = everything.max(axis=0)
    shift = BORDER_M + 0.1 - lo
    size = (
        float(hi[0] - lo[0] + 2 * (BORDER_M + 0.1)),
        float(hi[1] - lo[1] + 2 * (BORDER_M + 0.1)),
    )
    elements = [_shifted(e, shift) for e in elements]
    layout = Layout(size, w, tuple(elements))
    tags: list[Tag] = []
    next_id = 1
    for k, track in enumerate(tracks):
        along = track.edge.u if track.kind == "side_loop" else track.edge.n
        station = track.station + shift + float(rng.uniform(-0.01, 0.01)) * along
        name = f"{'Bay' if track.kind == 'side_loop' else 'Stock'} {k + 1}"
        tags.append(Tag(100 * (k + 1), float(station[0]), float(station[1]), name))
        first, last = track.fork_t
        # the first fork's arm leaves toward +u, the last's toward -u (either is the leave
        # fork, by the direction)
        for fork_t, arm in ((first, +1), (last, -1)):
            p = _switch_tag(track, fork_t, arm, w, rng) + shift
            tags.append(Tag(100 * (k + 1) + next_id, float(p[0]), float(p[1])))
            next_id += 1
    tags.append(_line_tag(loop_elements, tracks, shift))
    return GeneratedLayout(seed, shape, layout, res, direction, tuple(tags), n_loops, n_spurs)


def _line_tag(loop_elements: list[Element], tracks: list[_Track], shift: np.ndarray) -> Tag:
    pts = _sample(loop_elements, 0.01, 0.0)
    forks = np.array([t.edge.at(f, 0.0) for t in tracks for f in t.fork_t])
    from scipy.spatial import cKDTree

    d, _ = cKDTree(forks).query(pts)
    p = pts[int(np.argmax(d))] + shift
    return Tag(9, float(p[0]), float(p[1]))


def _shifted(e: Element, shift: np.ndarray) -> Element:
    dx, dy = float(shift[0]), float(shift[1])
    if isinstance(e, Line):
        return Line((e.start_m[0] + dx, e.start_m[1] + dy), (e.end_m[0] + dx, e.end_m[1] + dy))
    if isinstance(e, Arc):
        return Arc((e.centre_m[0] + dx, e.centre_m[1] + dy), e.radius_m, e.start_deg, e.end_deg)
    if isinstance(e, Crossbar):
        return Crossbar((e.centre_m[0] + dx, e.centre_m[1] + dy), e.length_m, e.angle_deg)
    raise InputError(f"cannot shift a {type(e).__name__}")


def generate_layouts(
    count: int,
    *,
    seed: int = 0,
    resolution_m: float | None = None,
    line_width_m: float | None = None,
) -> tuple[list[GeneratedLayout], int]:
    """Draw layouts from seeds ``seed, seed + 1, ...`` until ``count`` are in the family.

    Parameters
    ----------
    count : int
        How many layouts to return.
    seed : int
        First seed.
    resolution_m, line_width_m : float, optional
        As in :func:`generate_layout`.

    Returns
    -------
    layouts : list of GeneratedLayout
    rejected : int
        How many draws fell outside the family.
    """
    out: list[GeneratedLayout] = []
    rejected = 0
    for s in _seeds(seed):
        if len(out) == count:
            break
        try:
            out.append(generate_layout(s, resolution_m=resolution_m, line_width_m=line_width_m))
        except LayoutRejected:
            rejected += 1
    return out, rejected


def _seeds(first: int) -> Iterator[int]:
    s = first
    while True:
        yield s
        s += 1
