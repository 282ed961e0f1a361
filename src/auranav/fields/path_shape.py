"""The shape of a drawn path: closed or open, its ends, and its sub-pixel centre line.

:func:`analyse_path` turns a line mask into a :class:`PathShape`:

1. the mask must be one 8-connected piece;
2. it is thinned to a one-pixel skeleton (:func:`~auranav.fields.thinning.zhang_suen`);
3. spurs shorter than two line widths (artefacts of thick corners) are pruned, the true ends
   regrown;
4. a skeleton pixel whose neighbours form three or more separate runs is a junction: the path
   crosses or branches and is refused with :class:`PathTopologyError` naming the place;
5. no ends means closed, two ends means open;
6. the skeleton is ordered (OpenCV's border following), resampled every half pixel, smoothed,
   and each point is moved to the centroid of the line's cross-section along the normal. That
   puts the centre line between the two edges to a fraction of a pixel, also for even line
   widths, which have no centre pixel; open ends are extended along their tangent to half a line
   width inside the stroke's tip (the centre of a round cap).

:func:`project_to_centre_line` finds, for every pixel of a window, the nearest point of the
centre line: a Euclidean distance transform with nearest-feature indices against the rasterised
centre points (O(pixels)) gives a segment next to the answer, and a few vectorised steps along the
polyline move to the exact foot point.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import cv2
import numpy as np
from numpy.typing import NDArray
from scipy import ndimage as ndi

from auranav.errors import InputError
from auranav.fields import polyline
from auranav.fields.grid_frame import GridFrame
from auranav.fields.polyline import SegmentTable
from auranav.fields.thinning import NEIGHBOUR_COUNT, NEIGHBOUR_RUNS, codes_at, zhang_suen
from auranav.types import BoolGrid

SAMPLE_SPACING_PX = 0.5
"""Spacing of the centre-line polyline's points, in pixels."""


class PathTopologyError(InputError):
    """The path crosses or branches, so it has no single direction to follow.

    Parameters
    ----------
    message : str
        What is wrong and where.
    pixel : tuple of int
        (row, col) of the crossing or branching in the input image.
    world_m : tuple of float
        Its world position (x, y) in metres.
    """

    def __init__(self, message: str, *, pixel: tuple[int, int], world_m: tuple[float, float]):
        super().__init__(message)
        self.pixel = pixel
        self.world_m = world_m


def _end_like(code: NDArray[np.uint8]) -> NDArray[np.bool_]:
    """Pixels whose removal cannot split the skeleton: a tip, or a bump on a corner."""
    return np.asarray(
        (NEIGHBOUR_COUNT[code] <= 1) | ((NEIGHBOUR_RUNS[code] == 1) & (NEIGHBOUR_COUNT[code] <= 3))
    )


def _prune(skel: NDArray[np.uint8], length_px: int) -> NDArray[np.uint8]:
    """Remove branches shorter than ``length_px`` that end free, then regrow the true ends."""
    pruned = skel.copy()
    rows, cols = np.nonzero(pruned)
    for _ in range(length_px):
        end = _end_like(codes_at(pruned, rows, cols))
        if not end.any() or end.all():
            break
        pruned[rows[end], cols[end]] = 0
        rows, cols = rows[~end], cols[~end]
    ends = _end_like(codes_at(pruned, rows, cols))
    if not ends.any():
        return pruned
    grown = np.zeros(skel.shape, dtype=bool)
    grown[rows[ends], cols[ends]] = True
    original = skel.astype(bool)
    square = np.ones((3, 3), bool)
    for _ in range(length_px):
        grown = ndi.binary_dilation(grown, structure=square) & original
    out = (pruned.astype(bool) | grown).astype(np.uint8)
    # One pass removes the corner bumps the regrowth brought back (and at most a tip pixel).
    rows, cols = np.nonzero(out)
    code = codes_at(out, rows, cols)
    bump = (NEIGHBOUR_RUNS[code] == 1) & (NEIGHBOUR_COUNT[code] >= 2) & (NEIGHBOUR_COUNT[code] <= 3)
    out[rows[bump], cols[bump]] = 0
    return out


@dataclass(frozen=True)
class PathShape:
    """A simple drawn path: closed or open, with its ordered sub-pixel centre line.

    Parameters
    ----------
    closed : bool
        True for a loop, False for a line with two ends.
    centre_px : (N, 2) float64 array
        Centre-line points (row, col) in pixels of the analysed image, spaced about half a
        pixel; ordered from ``centre_px[0]`` to ``centre_px[-1]`` (a loop wraps around).
    half_width_px : float
        Half the drawn line's width, in pixels.
    frame : GridFrame
        Placement of the analysed image in the world.
    """

    closed: bool
    centre_px: NDArray[np.float64]
    half_width_px: float
    frame: GridFrame

    @property
    def centre_m(self) -> NDArray[np.float64]:
        """(N, 2) float64 world points (x, y) of the centre line, in metres."""
        return self.frame.to_world(self.centre_px[:, 0], self.centre_px[:, 1])

    @property
    def length_m(self) -> float:
        """Length of the centre line (a loop includes its closing segment), in metres."""
        p = self.centre_px
        length_px = polyline.closed_length(p) if self.closed else polyline.length(p)
        return length_px * self.frame.resolution_m

    @property
    def orientation(self) -> Literal["ccw", "cw"]:
        """Travel sense of the point order in the world frame (y up): "ccw" or "cw"."""
        x = self.centre_px[:, 1]
        y = -self.centre_px[:, 0]
        area = 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
        return "ccw" if area > 0 else "cw"

    def reversed(self) -> PathShape:
        """Return the same path with its points in the opposite order."""
        return PathShape(self.closed, self.centre_px[::-1].copy(), self.half_width_px, self.frame)


def _world(frame: GridFrame, row: float, col: float) -> tuple[float, float]:
    x, y = frame.to_world(row, col)
    return (round(float(x), 4), round(float(y), 4))


def _order_skeleton(skel: NDArray[np.uint8], ends: NDArray[np.intp]) -> NDArray[np.float64]:
    """Return the skeleton pixels (row, col) in order along the curve."""
    contours, _ = cv2.findContours(skel, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    contour = max(contours, key=len)[:, 0, ::-1].astype(np.intp)  # (row, col)
    if ends.shape[0] == 0:
        return contour.astype(np.float64)
    # An open curve is traced out and back: keep the stretch from one end to the other.
    hits = [np.flatnonzero((contour == e).all(axis=1)) for e in ends]
    i0, i1 = int(hits[0][0]), int(hits[1][0])
    if i0 > i1:
        i0, i1 = i1, i0
    return contour[i0 : i1 + 1].astype(np.float64)


def _resample(points: NDArray[np.float64], closed: bool, spacing: float) -> NDArray[np.float64]:
    total = polyline.closed_length(points) if closed else polyline.length(points)
    return polyline.resample(points, max(int(round(total / spacing)), 2), closed=closed)


def _smooth(points: NDArray[np.float64], closed: bool, sigma: float) -> NDArray[np.float64]:
    if sigma <= 0:
        return points
    mode = "wrap" if closed else "nearest"
    return np.asarray(ndi.gaussian_filter1d(points, sigma, axis=0, mode=mode))


def _tangents(points: NDArray[np.float64], closed: bool) -> NDArray[np.float64]:
    if closed:
        d = np.roll(points, -1, axis=0) - np.roll(points, 1, axis=0)
    else:
        d = np.gradient(points, axis=0)
    return d / np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-12)[:, None]


def _centre_on_cross_section(
    points: NDArray[np.float64], closed: bool, line: NDArray[np.float64], reach_px: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Move points to the centroid of the line's cross-section; return points and widths."""
    t = _tangents(points, closed)
    normal = np.stack([-t[:, 1], t[:, 0]], axis=1)
    step = 0.25
    s = np.arange(-reach_px, reach_px + step / 2, step)
    sample = points[:, None, :] + s[None, :, None] * normal[:, None, :]
    w = ndi.map_coordinates(line, [sample[..., 0], sample[..., 1]], order=1, mode="constant")
    mass = w.sum(axis=1)
    offset = (w * s[None, :]).sum(axis=1) / np.maximum(mass, 1e-12)
    # The skeleton is within a pixel of the centre except at corners, where the cross-section
    # runs through the corner's bulk: clamp and smooth the shift so the curve never folds.
    offset = _smooth(np.clip(offset, -1.0, 1.0)[:, None], closed, 2.0 / SAMPLE_SPACING_PX)[:, 0]
    return points + offset[:, None] * normal, mass * step


def _extend_ends(
    points: NDArray[np.float64], line: NDArray[np.float64], half_width: float, spacing: float
) -> NDArray[np.float64]:
    """Extend both ends of an open centre line along their tangents to the round-cap centre."""
    pieces = [points]
    reach = np.arange(0.0, 4.0 * half_width + 6.0, 0.25)
    for at_start in (True, False):
        end = points[0] if at_start else points[-1]
        k = min(6, points.shape[0] - 1)
        inner = points[k] if at_start else points[-1 - k]
        direction = end - inner
        direction /= max(float(np.hypot(*direction)), 1e-12)
        probe = end[None, :] + reach[:, None] * direction[None, :]
        val = ndi.map_coordinates(line, [probe[:, 0], probe[:, 1]], order=1, mode="constant")
        outside = np.flatnonzero(val < 0.5)
        tip = float(reach[outside[0]]) if outside.size else float(reach[-1])
        extra = tip - half_width
        if extra > spacing:
            n = int(extra // spacing)
            add = end[None, :] + (np.arange(1, n + 1) * spacing)[:, None] * direction[None, :]
            pieces.insert(0, add[::-1]) if at_start else pieces.append(add)
    return np.vstack(pieces)


def analyse_path(
    path: BoolGrid,
    *,
    resolution_m: float,
    origin_m: tuple[float, float] = (0.0, 0.0),
    smooth_px: float | None = None,
) -> PathShape:
    """Classify a drawn path and find its sub-pixel centre line.

    Parameters
    ----------
    path : (H, W) bool array
        True on the drawn line (any width). Row 0 is the top edge of the map.
    resolution_m : float
        Edge length of one pixel, in metres.
    origin_m : tuple of float
        World position (x, y) of the image's lower-left corner, in metres.
    smooth_px : float, optional
        Standard deviation of the Gaussian that smooths the centre line along its length, in
        pixels; default 2 px (the cross-section centroid does the centring, this only
        removes the skeleton's staircase).

    Returns
    -------
    PathShape
        Closed or open, with the ordered centre line.

    Raises
    ------
    InputError
        The mask is not 2-D, holds no line, or holds several separate pieces.
    PathTopologyError
        The path crosses or branches (names the pixel and the world position).
    """
    mask = np.asarray(path)
    if mask.ndim != 2:
        raise InputError(f"path must be a 2-D mask, got shape {mask.shape}")
    mask = mask.astype(bool, copy=False)
    frame = GridFrame(mask.shape[0], mask.shape[1], resolution_m, origin_m)
    rows = np.flatnonzero(mask.any(axis=1))
    cols = np.flatnonzero(mask.any(axis=0))
    if rows.size == 0:
        raise InputError("the path image holds no line (no dark pixel)")
    pad = 2
    r0, c0 = int(rows[0]) - pad, int(cols[0]) - pad
    crop = np.zeros((int(rows[-1]) - r0 + 1 + pad, int(cols[-1]) - c0 + 1 + pad), dtype=np.uint8)
    crop[pad:-pad, pad:-pad] = mask[rows[0] : rows[-1] + 1, cols[0] : cols[-1] + 1]
    _, pieces = ndi.label(crop, structure=np.ones((3, 3), bool))
    if pieces != 1:
        raise InputError(
            f"the path image holds {pieces} separate lines; it must hold exactly one path"
        )

    inside = cv2.distanceTransform(crop, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)  # exact EDT
    skel = zhang_suen(crop)
    skel_rows, skel_cols = np.nonzero(skel)
    half_width_guess = max(float(np.median(inside[skel_rows, skel_cols])) - 0.5, 0.5)
    prune_px = int(np.ceil(4.0 * half_width_guess)) + 2
    prune_px = max(min(prune_px, skel_rows.size // 4), 1)
    skel = _prune(skel, prune_px)
    skel_rows, skel_cols = np.nonzero(skel)
    code = codes_at(skel, skel_rows, skel_cols)
    junction = NEIGHBOUR_RUNS[code] >= 3
    if junction.any():
        jr, jc = skel_rows[junction], skel_cols[junction]
        r, c = int(jr[0]) + r0, int(jc[0]) + c0
        raise PathTopologyError(
            f"the path crosses or branches at pixel (row {r}, col {c}), world "
            f"{_world(frame, r, c)} m; a path image must be one simple line or loop",
            pixel=(r, c),
            world_m=_world(frame, r, c),
        )
    end_pixels = np.zeros(skel.shape, dtype=bool)
    tip = _end_like(code)
    end_pixels[skel_rows[tip], skel_cols[tip]] = True
    labels, n_ends = ndi.label(end_pixels, structure=np.ones((3, 3), bool))
    if n_ends:
        first = ndi.minimum_position(labels, labels, index=np.arange(1, n_ends + 1))
        ends = np.array([(int(r), int(c)) for r, c in first], dtype=np.intp)
    else:
        ends = np.zeros((0, 2), dtype=np.intp)
    if ends.shape[0] not in (0, 2):
        r, c = int(ends[0, 0]) + r0, int(ends[0, 1]) + c0
        raise PathTopologyError(
            f"the path has {ends.shape[0]} ends (one at pixel (row {r}, col {c}), world "
            f"{_world(frame, r, c)} m); a path must be a loop or a line with two ends",
            pixel=(r, c),
            world_m=_world(frame, r, c),
        )
    closed = ends.shape[0] == 0

    ordered = _order_skeleton(skel, ends)
    if closed and ordered.shape[0] < 8:
        raise InputError("the path's loop is too small to follow (under 8 pixels around)")
    line = crop.astype(np.float64)
    # Light smoothing only (the cross-section centroid does the centring): a Gaussian of
    # sigma s pulls an arc of radius R inwards by about s^2 / (2 R).
    sigma_px = 2.0 if smooth_px is None else float(smooth_px)
    sigma = sigma_px / SAMPLE_SPACING_PX
    points = _smooth(_resample(ordered, closed, SAMPLE_SPACING_PX), closed, sigma)
    points, widths = _centre_on_cross_section(points, closed, line, half_width_guess + 2.0)
    points = _smooth(points, closed, 0.75 * sigma)
    half_width = float(np.median(widths)) / 2.0
    if not closed:
        points = _extend_ends(points, line, half_width, SAMPLE_SPACING_PX)
    points = _resample(points, closed, SAMPLE_SPACING_PX)
    points += np.array([r0, c0], dtype=np.float64)
    return PathShape(closed=closed, centre_px=points, half_width_px=half_width, frame=frame)


@dataclass(frozen=True)
class CentreProjection:
    """Nearest centre-line points of the pixels of a window (flat arrays over ``rows, cols``).

    Parameters
    ----------
    rows, cols : (M,) intp arrays
        Pixels (in the analysed image) that were projected.
    foot : (M, 2) float64 array
        Nearest centre-line point (row, col) of each pixel.
    distance_px : (M,) float64 array
        Distance from the pixel centre to its foot point, in pixels.
    tangent : (M, 2) float64 array
        Unit tangent (row, col) of the centre line at the foot, in the point order.
    beyond_end : (M,) bool array
        For an open path: the pixel lies past an end (its foot is clamped to that end).
    """

    rows: NDArray[np.intp]
    cols: NDArray[np.intp]
    foot: NDArray[np.float64]
    distance_px: NDArray[np.float64]
    tangent: NDArray[np.float64]
    beyond_end: NDArray[np.bool_]

    @property
    def side(self) -> NDArray[np.float64]:
        """Signed side in the world frame (y up): > 0 left of the travel direction."""
        ex = self.cols - self.foot[:, 1]
        ey = -(self.rows - self.foot[:, 0])
        tx = self.tangent[:, 1]
        ty = -self.tangent[:, 0]
        return np.asarray(tx * ey - ty * ex)


_CHAMFER_SLACK = 1.025
"""Bound on the relative error of OpenCV's 5x5 chamfer distance (measured under 2 %)."""

_CHUNK = 65536
"""Pixels projected per batch (the arrays of a batch stay in the processor's cache)."""


def project_to_centre_line(
    shape: PathShape, window: tuple[int, int, int, int], max_distance_px: float
) -> CentreProjection:
    """Find the nearest centre-line point of every pixel of a window near the path.

    See :func:`project_rim` for the algorithm.

    Parameters
    ----------
    shape : PathShape
        The analysed path.
    window : tuple of int
        ``(row0, col0, height, width)`` of the window in the analysed image.
    max_distance_px : float
        Only pixels at most this far from the centre line (in pixels) are returned.

    Returns
    -------
    CentreProjection
        The pixels within ``max_distance_px`` of the centre line, with their foot points.
    """
    return project_rim(shape, window, max_distance_px, inside_px=0.0)[1]


def project_rim(
    shape: PathShape,
    window: tuple[int, int, int, int],
    max_distance_px: float,
    *,
    inside_px: float,
) -> tuple[BoolGrid, CentreProjection]:
    """Find the pixels certainly within ``inside_px`` and project the others near the path.

    A distance transform with nearest-feature labels (OpenCV, O(pixels)) against the centre
    points rounded to pixels gives every pixel a point next to its answer; one Newton step
    along the evenly spaced polyline (curvature-corrected) lands on or next to the segment
    holding the foot; a pattern-search descent over the segments makes it a local minimum of
    the distance that no neighbouring segment beats. Near the medial axis (inside a sharp bend)
    a pixel may have settled on the wrong branch of the curve: pixels whose neighbours chose a
    distant segment try that one too, until nothing improves. The per-pixel work runs in
    cache-sized batches.

    The result is the nearest point of the polyline except where the distance is nearly flat
    along it (close to a bend's centre of curvature, where the slightly wavy centre line has
    several local minima): on the AAL transit loop with a 0.25 m band, 35 of 761 623 pixels
    keep a foot up to 0.07 px further than the nearest one (checked against a dense k-d tree).

    Parameters
    ----------
    shape : PathShape
        The analysed path.
    window : tuple of int
        ``(row0, col0, height, width)`` of the window in the analysed image.
    max_distance_px : float
        Only pixels at most this far from the centre line (in pixels) are projected.
    inside_px : float
        Pixels that are certainly within this distance of the centre line (by a bound from
        the distance transform) are only marked, not projected; 0 projects every pixel.

    Returns
    -------
    inside : (h, w) bool array
        The window's pixels certainly within ``inside_px`` of the centre line (not projected).
    CentreProjection
        The other pixels within ``max_distance_px`` of the centre line, with their foot points.
    """
    r0, c0, h, w = window
    p = shape.centre_px - np.array([r0, c0], dtype=np.float64)
    n = p.shape[0]
    closed = shape.closed
    segments = SegmentTable.of(p, closed=closed)

    pr = np.rint(p[:, 0]).astype(np.intp)
    pc = np.rint(p[:, 1]).astype(np.intp)
    ok = (pr >= 0) & (pr < h) & (pc >= 0) & (pc < w)
    seeds = np.ones((h, w), dtype=np.uint8)
    seeds[pr[ok], pc[ok]] = 0
    vertex = np.empty(h * w, dtype=np.int32)
    vertex[pr[ok] * w + pc[ok]] = np.flatnonzero(ok)
    chamfer, labels = cv2.distanceTransformWithLabels(
        seeds, cv2.DIST_L2, 5, labelType=cv2.DIST_LABEL_PIXEL
    )
    # OpenCV numbers the seed pixels 1, 2, ... in raster order.
    label_vertex = vertex[np.flatnonzero(seeds.ravel() == 0)]
    # A rounded centre point is at most 0.96 px (half a spacing plus half a diagonal) further
    # than the foot; the chamfer distance is within _CHAMFER_SLACK of the Euclidean one.
    # Conversely the foot is at most 0.71 px further than the rounded point.
    reach = (max_distance_px + 1.0) * _CHAMFER_SLACK
    surely = (inside_px - 0.75) / _CHAMFER_SLACK
    inside = chamfer < surely
    near = chamfer <= reach
    if surely > 0:
        near &= ~inside
    flat = np.flatnonzero(near)
    seg = label_vertex[labels.ravel()[flat] - 1].astype(np.intp)
    if not closed:
        np.minimum(seg, n - 2, out=seg)
    qr_int = np.repeat(np.arange(h), np.count_nonzero(near, axis=1))
    qc_int = flat - qr_int * w
    qr = qr_int.astype(np.float64)
    qc = qc_int.astype(np.float64)

    # In chunks that stay in the processor's cache (about 1.5x faster than whole arrays).
    best_d2 = np.empty(flat.size)
    best_t = np.empty(flat.size)
    beyond = np.empty(flat.size, dtype=bool)
    best_seg = np.empty(flat.size, dtype=np.intp)
    for begin in range(0, flat.size, _CHUNK):
        part = slice(begin, begin + _CHUNK)
        start = segments.newton_step(qr[part], qc[part], seg[part])
        best_d2[part], best_t[part], beyond[part], best_seg[part] = segments.descend(
            qr[part], qc[part], start
        )

    # Medial axis: 4-neighbours whose segments are far apart along the curve offer theirs to
    # each other. Pixel positions in a padded raster (-1: not projected).
    stride = w + 2
    padded = (qr_int + 1) * stride + qc_int + 1
    position = np.full((h + 2) * stride, -1, dtype=np.int32)
    position[padded] = np.arange(flat.size, dtype=np.int32)
    offsets = (-stride, stride, -1, 1)
    targets = [np.zeros(0, dtype=np.intp)]
    sources = [np.zeros(0, dtype=np.intp)]
    for begin in range(0, flat.size, _CHUNK):
        part = slice(begin, begin + _CHUNK)
        seg_here = best_seg[part]
        for offset in (stride, 1):  # each neighbouring pair once, both ways
            nb = position[padded[part] + offset]
            gap = np.abs(seg_here - best_seg[nb])
            if closed:
                gap = np.minimum(gap, n - gap)
            far = np.flatnonzero((gap > 2) & (nb >= 0))
            here = far + begin
            there = nb[far].astype(np.intp)
            targets += [here, there]
            sources += [there, here]
    k = np.concatenate(targets)
    src = np.concatenate(sources)
    for _ in range(h + w):
        if k.size == 0:
            break
        start = segments.newton_step(qr[k], qc[k], best_seg[src])
        d2, t, past, sg = segments.descend(qr[k], qc[k], start)
        better = d2 < best_d2[k] - 1e-12
        k, d2, t, past, sg = k[better], d2[better], t[better], past[better], sg[better]
        # A pixel offered several better segments keeps the best one.
        order = np.lexsort((d2, k))
        k, d2, t, past, sg = k[order], d2[order], t[order], past[order], sg[order]
        first = np.ones(k.size, dtype=bool)
        first[1:] = k[1:] != k[:-1]
        k = k[first]
        best_d2[k] = d2[first]
        best_t[k] = t[first]
        beyond[k] = past[first]
        best_seg[k] = sg[first]
        # Offer the improved segments to the neighbours of the pixels that changed.
        targets = []
        sources = []
        for offset in offsets:
            nb = position[padded[k] + offset]
            keep_nb = nb >= 0
            targets.append(nb[keep_nb].astype(np.intp))
            sources.append(k[keep_nb])
        k = np.concatenate(targets)
        src = np.concatenate(sources)
        gap = np.abs(best_seg[k] - best_seg[src])
        if closed:
            gap = np.minimum(gap, n - gap)
        k, src = k[gap > 0], src[gap > 0]

    keep = np.flatnonzero(best_d2 <= max_distance_px**2)
    # Per segment: start (window -> image), step, unit tangent.
    d = np.column_stack([segments.step_r, segments.step_c])
    table = np.column_stack(
        [
            p + np.array([r0, c0], dtype=np.float64),
            d,
            d * np.sqrt(segments.inv_length2)[:, None],
        ]
    )
    foot = np.empty((keep.size, 2))
    tangent = np.empty((keep.size, 2))
    for begin in range(0, keep.size, _CHUNK):
        part = slice(begin, begin + _CHUNK)
        picked = keep[part]
        g = table[best_seg[picked]]
        np.multiply(g[:, 2:4], best_t[picked][:, None], out=foot[part])
        foot[part] += g[:, 0:2]
        tangent[part] = g[:, 4:6]
    return inside, CentreProjection(
        rows=qr_int[keep] + r0,
        cols=qc_int[keep] + c0,
        foot=foot,
        distance_px=np.sqrt(best_d2[keep]),
        tangent=tangent,
        beyond_end=beyond[keep],
    )
