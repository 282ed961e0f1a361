"""Polyline arithmetic: arclength, point at an arclength, cut, resampling, projection.

The one place for this arithmetic: fields, the world's route graph and legs, the traffic
manager's loop coordinate, the metrics (cross-track error, overtakes) and the gym's leg progress
all use it, so that they agree on where a point lies along a line.

A polyline is an ``(N, 2)`` float64 array of points (world metres or pixel coordinates; the
functions do not care which, as long as one call uses one unit). Arclengths are measured from
the first point along the segments. The functions take a plain array; :class:`Polyline` holds
one prepared for many nearest-point queries (open, or closed with a wrapping arclength).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import cKDTree

from auranav.errors import InputError
from auranav.types import Points

CANDIDATE_VERTICES = (8, 64)
"""Nearest vertices whose segments :meth:`Polyline.locate_many` checks first, then on a miss."""

BRUTE_FORCE_SEGMENTS = 64
"""Polylines with at most this many segments are searched segment by segment."""

_CHUNK_ELEMENTS = 1 << 20
"""Point-segment pairs per block of the brute-force fallback (bounds its memory)."""

VERTEX_BLOCK = 32
"""Consecutive vertices per bounding circle of :meth:`Polyline.nearest_segment`'s search."""

BLOCK_SEARCH_SEGMENTS = 512
"""Polylines with more segments are searched block by block by :meth:`Polyline.nearest_segment`
(fewer: every segment, which is cheaper then)."""


def arclength(points: Points) -> NDArray[np.float64]:
    """Return the arclength at every point of a polyline.

    Parameters
    ----------
    points : (N, 2) float array
        The polyline.

    Returns
    -------
    (N,) float64 array
        0 at the first point, the polyline's length at the last (zeros for N < 2).
    """
    pts = np.asarray(points, dtype=np.float64)
    if len(pts) < 2:
        return np.zeros(len(pts))
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])


def length(points: Points) -> float:
    """Return the length of a polyline (0 for fewer than two points).

    Parameters
    ----------
    points : (N, 2) float array
        The polyline.

    Returns
    -------
    float
    """
    return float(arclength(points)[-1]) if len(points) > 1 else 0.0


def closed_length(points: Points) -> float:
    """Return the length of a closed polyline, its closing segment (last to first) included.

    Parameters
    ----------
    points : (N, 2) float array
        The loop's points, the first not repeated at the end.

    Returns
    -------
    float
    """
    pts = np.asarray(points, dtype=np.float64)
    return length(np.vstack([pts, pts[:1]])) if len(pts) > 1 else 0.0


def points_at(points: Points, s: ArrayLike) -> NDArray[np.float64]:
    """Return the points at arclengths ``s`` (each clamped to the polyline).

    Parameters
    ----------
    points : (N, 2) float array
        The polyline.
    s : (M,) array-like
        Arclengths from its first point.

    Returns
    -------
    (M, 2) float64 array
    """
    arc = arclength(points)
    at = np.asarray(s, dtype=np.float64)
    return np.stack([np.interp(at, arc, points[:, 0]), np.interp(at, arc, points[:, 1])], axis=-1)


def point_at(points: Points, s: float) -> NDArray[np.float64]:
    """Return the point at arclength ``s`` (clamped to the polyline), shape (2,).

    Parameters
    ----------
    points : (N, 2) float array
        The polyline.
    s : float
        Arclength from its first point.

    Returns
    -------
    (2,) float64 array
    """
    arc = arclength(points)
    s = float(np.clip(s, 0.0, arc[-1]))
    return np.array([np.interp(s, arc, points[:, 0]), np.interp(s, arc, points[:, 1])])


def resample(points: Points, count: int, *, closed: bool = False) -> NDArray[np.float64]:
    """Return ``count`` points evenly spaced along a polyline.

    Parameters
    ----------
    points : (N, 2) float array
        The polyline (for a closed one, the first point not repeated at the end).
    count : int
        Number of points, >= 2.
    closed : bool
        Closed: the closing segment counts and the points wrap (the last lies one spacing before
        the first). Open: the first and last points are the polyline's ends.

    Returns
    -------
    (count, 2) float64 array
    """
    p = np.vstack([points, points[:1]]) if closed else np.asarray(points, dtype=np.float64)
    total = length(p)
    return points_at(p, np.linspace(0.0, total, count, endpoint=not closed))


def cut(points: Points, start: float, end: float) -> Points:
    """Return the part of a polyline between arclengths ``start < end`` (interpolated ends).

    Parameters
    ----------
    points : (N, 2) float array
        The polyline.
    start, end : float
        Arclengths from its first point.

    Returns
    -------
    (M, 2) float64 array
    """
    arc = arclength(points)
    inner = points[(arc > start) & (arc < end)]
    return np.vstack([point_at(points, start), inner, point_at(points, end)])


def split(points: Points, s: float) -> tuple[Points, Points]:
    """Return the two parts of a polyline before and after arclength ``s`` (sharing that point).

    Parameters
    ----------
    points : (N, 2) float array
        The polyline.
    s : float
        Arclength from its first point (clamped to the polyline).

    Returns
    -------
    tuple of (M, 2) float64 arrays
    """
    arc = arclength(points)
    s = float(np.clip(s, 0.0, arc[-1]))
    p = point_at(points, s)
    return np.vstack([points[arc < s], p]), np.vstack([p, points[arc > s]])


def project(points: Points, p: ArrayLike) -> tuple[float, float, NDArray[np.float64]]:
    """Return the nearest point of a polyline to ``p``.

    Parameters
    ----------
    points : (N, 2) float array, N >= 2
        The polyline.
    p : (2,) array-like
        The point.

    Returns
    -------
    distance : float
        From ``p`` to the polyline.
    s : float
        Arclength of the nearest point.
    foot : (2,) float64 array
        The nearest point.
    """
    line = Polyline(points)
    q = np.asarray(p, dtype=np.float64)
    i, t, dist, _ = line.nearest_segment(float(q[0]), float(q[1]))
    s = float(line.vertex_s[i] + t * line.segment_length[i])
    foot: NDArray[np.float64] = line.segment_start[i] + t * line.segment_vector[i]
    return dist, s, foot


def nearest_vertex(points: Points, p: ArrayLike) -> int:
    """Return the index of the polyline's vertex nearest to ``p`` (the first one on a tie).

    Parameters
    ----------
    points : (N, 2) float array, N >= 1
        The polyline.
    p : (2,) array-like
        The point.

    Returns
    -------
    int
    """
    q = np.asarray(p, dtype=np.float64)
    return int(np.argmin(np.linalg.norm(np.asarray(points) - q, axis=1)))


def direction(points: Points, reach: float) -> NDArray[np.float64]:
    """Return the unit vector from the first point to the point ``reach`` along the polyline.

    Parameters
    ----------
    points : (N, 2) float array
        The polyline.
    reach : float
        How far along to aim; capped at half the polyline's length.

    Returns
    -------
    (2,) float64 array
        Unit vector; (1, 0) for a degenerate polyline.
    """
    s = min(reach, length(points) / 2)
    d = point_at(points, s) - points[0]
    n = float(np.linalg.norm(d))
    return d / n if n > 0 else np.array([1.0, 0.0])


def angle_deg(u: NDArray[np.float64], v: NDArray[np.float64]) -> float:
    """Return the angle between two unit vectors, in degrees (0 to 180).

    Parameters
    ----------
    u, v : (2,) float arrays
        Unit vectors (as :func:`direction` returns them).

    Returns
    -------
    float
    """
    return math.degrees(math.acos(float(np.clip(np.dot(u, v), -1.0, 1.0))))


class Polyline:
    """A polyline prepared for many nearest-point queries.

    Parameters
    ----------
    points : (N, 2) float array
        The vertices, N >= 2 (N >= 3 when closed). A closed polyline's last point may repeat its
        first; the closing segment is added otherwise.
    closed : bool
        Closed: arclengths wrap at :attr:`length` and the closing segment counts.

    Notes
    -----
    The signed offset of :meth:`locate` is positive to the left of the direction of travel
    (from the first vertex to the last). Both query methods compute the foot point on every
    candidate segment with the same arithmetic, so one point located singly or among many gets
    the same answer.
    """

    def __init__(self, points: Points, *, closed: bool = False) -> None:
        pts = np.asarray(points, dtype=np.float64)
        least = 3 if closed else 2
        if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < least:
            raise InputError(f"a polyline needs (N >= {least}, 2) points, got shape {pts.shape}")
        if closed and np.allclose(pts[0], pts[-1]):
            pts = pts[:-1]
        self.closed = closed
        self.vertices = pts
        """The vertices (a closed polyline's first not repeated at the end)."""
        ends = np.roll(pts, -1, axis=0) if closed else pts[1:]
        self._a = pts if closed else pts[:-1]
        self._ab = ends - self._a
        self._seg_len = np.hypot(self._ab[:, 0], self._ab[:, 1])
        self._seg_len_sq = np.maximum(self._seg_len**2, 1e-18)
        self._s0 = np.concatenate([[0.0], np.cumsum(self._seg_len)[:-1]])
        self.length = float(self._seg_len.sum())
        """Length, the closing segment included when closed."""
        self._tree: cKDTree | None = None
        self._blocks: _VertexBlocks | None = None

    @property
    def segment_count(self) -> int:
        """Number of segments."""
        return int(self._seg_len.shape[0])

    @property
    def segment_start(self) -> Points:
        """(M, 2) first point of every segment."""
        return self._a

    @property
    def segment_vector(self) -> Points:
        """(M, 2) end minus start of every segment."""
        return self._ab

    @property
    def segment_length(self) -> NDArray[np.float64]:
        """(M,) length of every segment."""
        return self._seg_len

    @property
    def vertex_s(self) -> NDArray[np.float64]:
        """(M,) arclength of every segment's first point."""
        return self._s0

    def locate(self, x: float, y: float) -> tuple[float, float]:
        """Return ``(s, offset)`` of the nearest point: arclength and signed distance.

        Parameters
        ----------
        x, y : float
            The point.

        Returns
        -------
        tuple of float
            ``s`` in [0, length] (open) or [0, length) (closed); ``offset`` positive to the
            left of the direction of travel, its magnitude the distance.
        """
        i, t, dist, side = self.nearest_segment(x, y)
        offset = dist if side >= 0 else -dist
        return self._wrap(float(self._s0[i] + t * self._seg_len[i])), offset

    def nearest_segment(self, x: float, y: float) -> tuple[int, float, float, float]:
        """Return the segment nearest to a point (the same answer as checking every segment).

        Parameters
        ----------
        x, y : float
            The point.

        Returns
        -------
        index : int
            Of the segment (the first one on a tie).
        t : float
            Place of the foot point on it, 0 at its start, 1 at its end.
        distance : float
            From the point to the foot point.
        side : float
            Cross product of the segment vector and the point relative to its start: positive
            when the point lies to the left.
        """
        p = np.array([x, y], dtype=np.float64)
        if self.segment_count <= BLOCK_SEARCH_SEGMENTS:
            a, ab, seg_len_sq = self._a, self._ab, self._seg_len_sq
            rows = None
        else:
            # only the segments that may be nearest, in index order, with the same arithmetic
            # per segment as over all of them: the same first nearest segment, far cheaper
            if self._blocks is None:
                self._blocks = _VertexBlocks(self.vertices, float(self._seg_len.max()))
            rows = self._blocks.candidates(x, y, self.segment_count, self.closed)
            a, ab, seg_len_sq = self._a[rows], self._ab[rows], self._seg_len_sq[rows]
        rel = p - a
        t = np.clip(np.einsum("ij,ij->i", rel, ab) / seg_len_sq, 0.0, 1.0)
        nearest = a + t[:, None] * ab
        dist = np.hypot(*(p - nearest).T)
        k = int(np.argmin(dist))
        side = float(ab[k, 0] * rel[k, 1] - ab[k, 1] * rel[k, 0])
        i = k if rows is None else int(rows[k])
        return i, float(t[k]), float(dist[k]), side

    def locate_many(self, points: Points) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Return the arclength and signed offset of the nearest point to each of ``points``.

        Exact: the segments next to the nearest vertices are checked first; a point for which
        a segment further away could still be nearer (its candidate distance plus half the
        longest segment reaches past the farthest candidate vertex) is checked again with more
        candidates, then against every segment.

        Parameters
        ----------
        points : (N, 2) float array
            The points.

        Returns
        -------
        s, offset : (N,) float64 arrays
            As :meth:`locate`.
        """
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        s = np.empty(len(pts))
        offset = np.empty(len(pts))
        m = self.segment_count
        if m <= BRUTE_FORCE_SEGMENTS:
            self._locate_on(pts, np.arange(len(pts)), _every(len(pts), m), s, offset)
            return s, offset
        todo = np.arange(len(pts))
        reach = 0.5 * float(self._seg_len.max())
        for k in CANDIDATE_VERTICES:
            if todo.size == 0:
                return s, offset
            k = min(k, len(self.vertices))
            far, near = self._vertex_tree().query(pts[todo], k=k)
            segs = np.concatenate([near - 1, near], axis=1)
            segs = segs % m if self.closed else np.clip(segs, 0, m - 1)
            dist = self._locate_on(pts, todo, segs, s, offset)
            if k == len(self.vertices):
                return s, offset
            todo = todo[dist + reach >= far[:, -1]]
        step = max(1, _CHUNK_ELEMENTS // m)
        for lo in range(0, todo.size, step):
            rows = todo[lo : lo + step]
            self._locate_on(pts, rows, _every(len(rows), m), s, offset)
        return s, offset

    def point_at(self, s: float) -> NDArray[np.float64]:
        """Return the point at arclength ``s`` (taken modulo the length when closed, else clamped).

        Parameters
        ----------
        s : float
            Arclength.

        Returns
        -------
        (2,) float64 array
        """
        s = self._wrap(s) if self.closed else min(max(s, 0.0), self.length)
        i = max(int(np.searchsorted(self._s0, s, side="right") - 1), 0)
        t = (s - self._s0[i]) / self._seg_len[i] if self._seg_len[i] > 0 else 0.0
        out: NDArray[np.float64] = self._a[i] + min(t, 1.0) * self._ab[i]
        return out

    def _wrap(self, s: float) -> float:
        return s % self.length if self.closed and self.length > 0 else s

    def _vertex_tree(self) -> cKDTree:
        if self._tree is None:
            self._tree = cKDTree(self.vertices)
        return self._tree

    def _locate_on(
        self,
        pts: Points,
        rows: NDArray[np.intp],
        segs: NDArray[np.intp],
        s: NDArray[np.float64],
        offset: NDArray[np.float64],
    ) -> NDArray[np.float64]:
        """Locate ``pts[rows]`` on their candidate segments (one row of ``segs`` each).

        Writes ``s`` and ``offset`` at ``rows``; returns the distances found.
        """
        p = pts[rows][:, None, :]
        a = self._a[segs]
        ab = self._ab[segs]
        rel = p - a
        t = np.clip(np.einsum("nkj,nkj->nk", rel, ab) / self._seg_len_sq[segs], 0.0, 1.0)
        diff = p - (a + t[..., None] * ab)
        dist = np.hypot(diff[..., 0], diff[..., 1])
        j = np.argmin(dist, axis=1)
        n = np.arange(len(rows))
        best: NDArray[np.float64] = dist[n, j]
        seg = segs[n, j]
        cross = ab[n, j, 0] * rel[n, j, 1] - ab[n, j, 1] * rel[n, j, 0]
        along = self._s0[seg] + t[n, j] * self._seg_len[seg]
        if self.closed and self.length > 0:
            along = along % self.length
        s[rows] = along
        offset[rows] = np.where(cross >= 0, best, -best)
        return best


class _VertexBlocks:
    """Bounding circles of runs of :data:`VERTEX_BLOCK` consecutive vertices of a polyline.

    A segment at distance ``d`` from a point has both ends within ``d`` plus its length of the
    point, and the nearest segment is no farther than the nearest vertex, which lies within
    (distance to a block's centre + its radius) for every block. So the segments starting in
    the blocks that come within that bound plus the longest segment hold every nearest
    segment.

    Parameters
    ----------
    vertices : (N, 2) float64 array
        The polyline's vertices.
    longest_m : float
        Length of its longest segment.
    """

    def __init__(self, vertices: Points, longest_m: float) -> None:
        count = len(vertices)
        starts = np.arange(0, count, VERTEX_BLOCK)
        sizes = np.diff(np.append(starts, count))
        self.centre = np.add.reduceat(vertices, starts, axis=0) / sizes[:, None]
        spread = np.hypot(*(vertices - np.repeat(self.centre, sizes, axis=0)).T)
        self.radius = np.maximum.reduceat(spread, starts) + 1e-9  # + rounding
        self.reach = longest_m + 1e-9
        self.starts = starts.tolist()
        self.count = count

    def candidates(self, x: float, y: float, segments: int, closed: bool) -> NDArray[np.intp]:
        """Return the indices of the segments that may be nearest to (x, y), ascending.

        Parameters
        ----------
        x, y : float
            The point.
        segments : int
            Number of segments (vertices, or vertices - 1 when open).
        closed : bool
            Whether the last segment runs from the last vertex back to the first.

        Returns
        -------
        (K,) intp array
        """
        gap = np.hypot(self.centre[:, 0] - x, self.centre[:, 1] - y)
        bound = float((gap + self.radius).min()) + self.reach
        blocks = np.flatnonzero(gap - self.radius <= bound).tolist()
        starts, last = self.starts, len(self.starts) - 1
        # both ends of a nearest segment lie within the bound, so its first vertex's block is
        # chosen: the segments starting in the chosen blocks are enough
        pieces = [
            np.arange(starts[b], min(starts[b + 1] if b < last else self.count, segments))
            for b in blocks
        ]
        return np.concatenate(pieces)


def _every(rows: int, segments: int) -> NDArray[np.intp]:
    """Every segment index as the candidates of each of ``rows`` points."""
    return np.broadcast_to(np.arange(segments), (rows, segments))


@dataclass(frozen=True)
class SegmentTable:
    """A polyline as contiguous per-segment arrays, for projecting millions of points at once.

    The field-scale projection (:func:`auranav.fields.path_shape.project_rim`) seeds every
    pixel with a segment from a distance transform and moves it to the nearest segment with
    :meth:`newton_step` and :meth:`descend`; coordinates are (row, col) pixels of a window, kept
    as separate planes so the arithmetic runs in place.

    Parameters
    ----------
    closed : bool
        A loop (the last segment joins the last point to the first).
    start_r, start_c : (N,) float64 arrays
        Start point of every segment.
    step_r, step_c : (N,) float64 arrays
        End minus start of every segment (an open polyline's last one repeats the one before).
    inv_length2 : (N,) float64 array
        1 / squared segment length.
    turn : (N,) float64 array
        Signed turn from segment i to segment i + 1, in radians (row/col axes).
    """

    closed: bool
    start_r: NDArray[np.float64]
    start_c: NDArray[np.float64]
    step_r: NDArray[np.float64]
    step_c: NDArray[np.float64]
    inv_length2: NDArray[np.float64]
    turn: NDArray[np.float64]

    @classmethod
    def of(cls, points: Points, *, closed: bool) -> SegmentTable:
        """Return the table of a polyline.

        Parameters
        ----------
        points : (N, 2) float64 array
            The polyline's points (a loop's first not repeated at the end).
        closed : bool
            A loop.

        Returns
        -------
        SegmentTable
        """
        p = points
        d = (np.roll(p, -1, axis=0) if closed else np.vstack([p[1:], p[-1:]])) - p
        inv_length2 = 1.0 / np.maximum((d**2).sum(axis=1), 1e-12)
        d_next = np.roll(d, -1, axis=0) if closed else np.vstack([d[1:], d[-1:]])
        turn = np.arctan2(d[:, 0] * d_next[:, 1] - d[:, 1] * d_next[:, 0], (d * d_next).sum(axis=1))
        return cls(
            closed,
            np.ascontiguousarray(p[:, 0]),
            np.ascontiguousarray(p[:, 1]),
            np.ascontiguousarray(d[:, 0]),
            np.ascontiguousarray(d[:, 1]),
            inv_length2,
            turn,
        )

    @property
    def count(self) -> int:
        """Number of points (and of table rows)."""
        return int(self.start_r.size)

    @property
    def last(self) -> int:
        """Index of the last segment (an open path has one segment fewer than points)."""
        return self.count - 1 if self.closed else self.count - 2

    def wrap(self, i: NDArray[np.intp]) -> NDArray[np.intp]:
        """Move indices at most one lap out back into range (round a loop; clamp if open)."""
        if not self.closed:
            return np.asarray(np.clip(i, 0, self.last))
        n = self.count
        return np.asarray(np.where(i < 0, i + n, np.where(i >= n, i - n, i)))

    def foot(
        self, qr: NDArray[np.float64], qc: NDArray[np.float64], i: NDArray[np.intp]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:
        """Return the squared distance from queries to segments ``i``, foot parameter, past an end.

        Parameters
        ----------
        qr, qc : (M,) float64 arrays
            The query points (row, col).
        i : (M,) int array
            One segment per query.

        Returns
        -------
        d2, t : (M,) float64 arrays
            Squared distance to the foot point and its parameter on the segment (0 to 1).
        past : (M,) bool array
            The foot lies past an open polyline's end.
        """
        dr = self.step_r[i]
        dc = self.step_c[i]
        ur = qr - self.start_r[i]
        uc = qc - self.start_c[i]
        t = ur * dr
        scratch = uc * dc
        t += scratch
        t *= self.inv_length2[i]
        if self.closed:
            past = np.zeros(t.shape, dtype=bool)
        else:
            past = ((i == 0) & (t < 0.0)) | ((i == self.last) & (t > 1.0))
        np.clip(t, 0.0, 1.0, out=t)
        np.multiply(t, dr, out=dr)
        ur -= dr
        np.multiply(t, dc, out=dc)
        uc -= dc
        ur *= ur
        uc *= uc
        ur += uc
        return ur, t, past

    def newton_step(
        self, qr: NDArray[np.float64], qc: NDArray[np.float64], seg: NDArray[np.intp]
    ) -> NDArray[np.intp]:
        """Return the segment one Newton step of each query's foot along the polyline reaches.

        The step is the projection parameter on the current segment divided by ``1 - k h`` (``k``
        the curvature, ``h`` the signed offset along the normal; without it the step falls short
        on the inside of a bend), rounded down and capped at 32 self.

        Parameters
        ----------
        qr, qc : (M,) float64 arrays
            The query points (row, col).
        seg : (M,) int array
            The current segment of each.

        Returns
        -------
        (M,) int array
        """
        i = seg
        ur = qr - self.start_r[i]
        uc = qc - self.start_c[i]
        dr = self.step_r[i]
        dc = self.step_c[i]
        inv = self.inv_length2[i]
        t = (ur * dr + uc * dc) * inv
        # k h = turn * ((q - a) x d) / |d|^2, the turn from segment i to i + 1 in radians; past
        # the centre of curvature (1 - k h <= 0.1) the plain parameter is used.
        slope = 1.0 - (uc * dr - ur * dc) * inv * self.turn[i]
        slope = np.where(slope > 0.1, slope, 1.0)
        step = np.clip(np.floor(t / slope), -32, 32).astype(np.intp)
        return self.wrap(seg + step)

    def descend(
        self, qr: NDArray[np.float64], qc: NDArray[np.float64], start: NDArray[np.intp]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_], NDArray[np.intp]]:
        """Return the local minimum of the distance over the segments, searched from ``start``.

        A pattern search per direction (the step doubles after a success and halves after a
        failure, down to one segment), then plain one-segment steps for the pixels that jumped, so
        the result is never beaten by a neighbouring segment. Far from a slightly wavy centre line
        the distance is nearly flat along it and the minimum can lie dozens of segments away.

        Parameters
        ----------
        qr, qc : (M,) float64 arrays
            The query points (row, col).
        start : (M,) int array
            The segment each search starts from.

        Returns
        -------
        d2, t : (M,) float64 arrays
            Squared distance and foot parameter on the segment found.
        past : (M,) bool array
            The foot lies past an open polyline's end.
        seg : (M,) int array
            The segment found.
        """
        best_d2, best_t, beyond = self.foot(qr, qc, start)
        best_seg = start.copy()
        jumped = np.zeros(start.size, dtype=bool)
        for direction, max_step in ((-1, 64), (1, 64), (-1, 1), (1, 1)):
            size = np.ones(start.size, dtype=np.intp)
            current = best_seg.copy()
            if max_step == 1:
                active = np.flatnonzero(jumped)
            else:
                # First step of everyone on whole arrays (no gathers of the queries).
                i = self.wrap(current + direction)
                d2, t, past = self.foot(qr, qc, i)
                better = d2 < best_d2 - 1e-12
                won = np.flatnonzero(better)
                best_d2[won] = d2[won]
                best_t[won] = t[won]
                beyond[won] = past[won]
                best_seg[won] = i[won]
                current[won] = i[won]
                size[won] = 2
                active = won
            for _ in range(4 * self.count):
                if active.size == 0:
                    break
                step = size[active]
                i = self.wrap(current[active] + direction * step)
                d2, t, past = self.foot(qr[active], qc[active], i)
                better = d2 < best_d2[active] - 1e-12
                won = active[better]
                best_d2[won] = d2[better]
                best_t[won] = t[better]
                beyond[won] = past[better]
                best_seg[won] = i[better]
                current[won] = i[better]
                if max_step > 1:
                    jumped[won] |= step[better] > 1
                    size[won] = np.minimum(step[better] * 2, max_step)
                lost = active[~better]
                size[lost] //= 2
                active = np.concatenate([won, lost[size[lost] > 0]])
        return best_d2, best_t, beyond, best_seg
