"""Vector fields of a drawn path: along it ("contour and redye") and toward it ("redye center").

Thesis section 9.1, rebuilt on distance transforms (O(pixels)) instead of the original's
exhaustive nearest-pixel search (O(white x coloured)).

Along the path (:func:`along_path_field`, thesis 9.1.1)
    The corridor is every pixel within ``corridor_m`` of the path's centre line
    (:mod:`auranav.fields.path_shape`). Its outline, the ring of pixels just outside it, is the
    contour; an open path's outline is cut at the two ends (the pixels past an end are dropped),
    so every path has exactly two contours. The contour on the right of the travel direction is
    dyed blue (attractive, ``P = -1/d_blue``), the one on the left red (repulsive,
    ``P = +1/d_red``), where ``d`` is the distance to the *nearest* pixel of that colour. The
    field is the negative gradient rotated by +90 degrees (a vortex field), scaled to a constant
    length. The gradient is analytic: with ``u`` the unit vector from the nearest dyed pixel to
    the point, ``grad(-1/d_blue) = u_blue / d_blue**2`` and ``grad(1/d_red) = -u_red / d_red**2``
    (exact, no finite differences, so no singular rim at the corridor's border); the nearest
    pixels come from :func:`nearest_feature`. Pixels where the two contours' pulls do not oppose
    (``u_blue . u_red > 0``: past an open path's end, outside the span of both contours) are the
    thesis's singular pixels and get no vector. On arcs the contour's pixel steps tilt the raw
    field by up to about 28 degrees; ``smooth_m`` averages the unit field with a Gaussian over
    the corridor (normalised convolution) and rescales it, which makes it tangent to the true
    curve within a few degrees.

Toward the path (:func:`toward_path_field`, thesis 9.1.2)
    The tolerance band is every pixel within ``band_m`` of the sub-pixel centre line. Each band
    pixel points at its nearest centre-line point (the foot point of the polyline, not a skeleton
    pixel): a distance transform with nearest-feature indices finds a centre point next to the
    answer and a few vectorised steps along the polyline move to the exact foot. The length is
    constant (the thesis) or grows linearly with the distance up to ``length`` at ``ramp_m``.

Travel direction is the caller's: ``direction="ccw"``/``"cw"`` (world frame, y up) for a loop,
``start_m`` (the end nearest to it is the start) for an open path.
"""

from __future__ import annotations

from typing import Literal

import cv2
import numpy as np
from numpy.typing import NDArray
from scipy import ndimage as ndi

from auranav.errors import InputError
from auranav.fields.grid_frame import GridFrame
from auranav.fields.path_shape import (
    CentreProjection,
    PathShape,
    PathTopologyError,
    analyse_path,
    project_rim,
    project_to_centre_line,
)
from auranav.fields.vector_field import VectorField
from auranav.types import BoolGrid

__all__ = [
    "PathTopologyError",
    "along_path_field",
    "dye_contours",
    "nearest_feature",
    "oriented_shape",
    "toward_path_field",
    "vortex_vectors",
]

DEFAULT_CORRIDOR_M = 0.05
"""Default half-width of the along-field corridor around the centre line, in metres."""

DEFAULT_SMOOTH_M = 0.01
"""Default standard deviation of the along-field smoothing, in metres."""

_CHUNK_PX = 65536
"""Pixels per block of the per-pixel arithmetic (a block's arrays stay in the cache)."""


def _check_positive(name: str, value: float, *, allow_zero: bool = False) -> float:
    v = float(value)
    if not np.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        need = "a non-negative" if allow_zero else "a positive"
        raise InputError(f"{name} must be {need} number, got {value}")
    return v


def oriented_shape(
    shape: PathShape,
    *,
    direction: Literal["ccw", "cw"] | None = None,
    start_m: tuple[float, float] | None = None,
) -> PathShape:
    """Return the path with its points in the travel order the caller asked for.

    Parameters
    ----------
    shape : PathShape
        The analysed path.
    direction : {"ccw", "cw"}, optional
        For a closed path: travel counter-clockwise or clockwise in the world frame (y up).
    start_m : tuple of float, optional
        For an open path: a world point (x, y) in metres; the end nearest to it is the start.

    Returns
    -------
    PathShape
        The same path, reversed if needed.

    Raises
    ------
    InputError
        A closed path without ``direction`` or with ``start_m``, an open path without
        ``start_m`` or with ``direction``, or an unknown direction.
    """
    if shape.closed:
        if start_m is not None:
            raise InputError(
                "the path is closed (a loop): give a direction (ccw or cw), not a start"
            )
        if direction is None:
            raise InputError("the path is closed (a loop): give a direction, ccw or cw")
        if direction not in ("ccw", "cw"):
            raise InputError(f"direction must be 'ccw' or 'cw', got {direction!r}")
        return shape if shape.orientation == direction else shape.reversed()
    if direction is not None:
        raise InputError(
            "the path is open (a line with two ends): give a start point, not a direction"
        )
    if start_m is None:
        raise InputError(
            "the path is open (a line with two ends): give a start point (x, y) in metres"
        )
    start = np.asarray(start_m, dtype=np.float64)
    if start.shape != (2,) or not np.isfinite(start).all():
        raise InputError(f"start must be a finite world point (x, y) in metres, got {start_m}")
    ends = shape.centre_m[[0, -1]]
    d = np.hypot(*(ends - start).T)
    return shape if d[0] <= d[1] else shape.reversed()


def _window(shape: PathShape, margin_px: float) -> tuple[int, int, int, int]:
    p = shape.centre_px
    h, w = shape.frame.shape
    m = margin_px + 3.0
    r0 = max(int(np.floor(p[:, 0].min() - m)), 0)
    c0 = max(int(np.floor(p[:, 1].min() - m)), 0)
    r1 = min(int(np.ceil(p[:, 0].max() + m)) + 1, h)
    c1 = min(int(np.ceil(p[:, 1].max() + m)) + 1, w)
    return r0, c0, r1 - r0, c1 - c0


def nearest_feature(
    features: BoolGrid,
    query_rc: NDArray[np.intp],
    *,
    method: Literal["edt", "brute"] = "edt",
    chunk_size: int = 2048,
) -> NDArray[np.intp]:
    """Return the nearest feature pixel of each query pixel.

    Parameters
    ----------
    features : (H, W) bool array
        True on the feature pixels (a dyed contour).
    query_rc : (M, 2) int array
        Query pixels (row, col).
    method : {"edt", "brute"}
        ``"edt"``: one Euclidean distance transform with nearest-feature indices over the grid,
        O(H W). ``"brute"``: the original method, the distance from each query pixel to every
        feature pixel (numpy, in chunks of ``chunk_size`` queries), O(M x features); a
        reference for tests and benchmarks. Ties may resolve to different pixels at the same
        distance.
    chunk_size : int
        Queries per chunk of the brute-force search.

    Returns
    -------
    (M, 2) intp array
        (row, col) of the nearest feature pixel.
    """
    q = np.asarray(query_rc, dtype=np.intp).reshape(-1, 2)
    if not features.any():
        raise InputError("no feature pixel to measure distances to")
    if method == "edt":
        _, (ir, ic) = ndi.distance_transform_edt(~features, return_indices=True)
        return np.stack([ir[q[:, 0], q[:, 1]], ic[q[:, 0], q[:, 1]]], axis=1).astype(np.intp)
    if method != "brute":
        raise InputError(f"method must be 'edt' or 'brute', got {method!r}")
    f = np.argwhere(features).astype(np.float64)
    out = np.empty_like(q)
    for k in range(0, q.shape[0], chunk_size):
        block = q[k : k + chunk_size].astype(np.float64)
        d2 = (block[:, None, 0] - f[None, :, 0]) ** 2 + (block[:, None, 1] - f[None, :, 1]) ** 2
        out[k : k + chunk_size] = f[np.argmin(d2, axis=1)].astype(np.intp)
    return out


def dye_contours(
    shape: PathShape, *, corridor_px: float, window: tuple[int, int, int, int]
) -> tuple[BoolGrid, BoolGrid, BoolGrid]:
    """Return the corridor and its two dyed contours on a window of the image.

    Parameters
    ----------
    shape : PathShape
        The path, its points in travel order (see :func:`oriented_shape`).
    corridor_px : float
        Half-width of the corridor around the centre line, in pixels.
    window : tuple of int
        ``(row0, col0, height, width)`` of the window in the analysed image.

    Returns
    -------
    corridor, blue, red : (h, w) bool arrays
        The white corridor; the contour on the right of travel (attractive, blue); the
        contour on the left (repulsive, red). An open path's outline is cut at its ends.

    Raises
    ------
    InputError
        The corridor leaves no contour on one side (a loop too small for the corridor).
    """
    r0, c0, h, w = window
    # Only the corridor's rim needs exact distances (and the outline its side of the path).
    corridor, proj = project_rim(shape, window, corridor_px + 3.0, inside_px=corridor_px)
    lr, lc = proj.rows - r0, proj.cols - c0
    inside = proj.distance_px <= corridor_px
    corridor[lr[inside], lc[inside]] = True
    square = np.ones((3, 3), dtype=np.uint8)
    outline = cv2.dilate(corridor.view(np.uint8), square).view(bool) & ~corridor
    side = np.zeros((h, w), dtype=np.int8)
    keep = ~proj.beyond_end
    side[lr[keep], lc[keep]] = np.where(proj.side[keep] > 0, 1, -1)
    outline &= side != 0  # cut an open path's outline at its ends
    # Dye each connected piece of the outline (8-connected) by the side most of its pixels lie
    # on, which is robust to the odd pixel at a sharp corner whose nearest centre point is
    # ambiguous.
    count, labels = cv2.connectedComponents(outline.view(np.uint8), connectivity=8)
    pixels = np.flatnonzero(outline)
    piece = labels.ravel()[pixels]
    vote = np.bincount(piece, weights=side.ravel()[pixels], minlength=count)
    pixel_side = np.sign(vote)[piece]
    blue = np.zeros((h, w), dtype=bool)
    red = np.zeros((h, w), dtype=bool)
    blue.ravel()[pixels[pixel_side < 0]] = True
    red.ravel()[pixels[pixel_side > 0]] = True
    if not blue.any() or not red.any():
        raise InputError(
            f"a corridor of half-width {corridor_px * shape.frame.resolution_m:g} m leaves no "
            "contour on one side of the path (the loop is too small); use a narrower corridor"
        )
    return corridor, blue, red


def _nearest_offsets(
    features: BoolGrid, where: BoolGrid, method: Literal["edt", "brute"]
) -> tuple[NDArray[np.int32], NDArray[np.int32]]:
    """Row and column offsets from each pixel to its nearest feature pixel (valid on ``where``)."""
    h, w = features.shape
    if method == "edt":
        if not features.any():
            raise InputError("no feature pixel to measure distances to")
        indices = ndi.distance_transform_edt(~features, return_distances=False, return_indices=True)
        off_r = indices[0].astype(np.int32, copy=False)
        off_c = indices[1].astype(np.int32, copy=False)
        off_r -= np.arange(h, dtype=np.int32)[:, None]
        off_c -= np.arange(w, dtype=np.int32)[None, :]
        return off_r, off_c
    q = np.argwhere(where)
    near = nearest_feature(features, q, method=method)
    off_r = np.zeros((h, w), dtype=np.int32)
    off_c = np.zeros((h, w), dtype=np.int32)
    off_r[q[:, 0], q[:, 1]] = near[:, 0] - q[:, 0]
    off_c[q[:, 0], q[:, 1]] = near[:, 1] - q[:, 1]
    return off_r, off_c


def vortex_vectors(
    corridor: BoolGrid,
    blue: BoolGrid,
    red: BoolGrid,
    *,
    method: Literal["edt", "brute"] = "edt",
) -> tuple[NDArray[np.float32], BoolGrid]:
    """Return the unit vortex field of the two dyed contours on the corridor.

    Parameters
    ----------
    corridor, blue, red : (h, w) bool arrays
        White corridor pixels and the attractive and repulsive contours.
    method : {"edt", "brute"}
        Nearest-pixel search of :func:`nearest_feature`.

    Returns
    -------
    vectors : (h, w, 2) float32 array
        Unit world-frame (vx, vy) of ``rot90(-grad(P_att + P_rep))``; 0 where not valid.
    valid : (h, w) bool array
        Corridor pixels with a regular vector (the two contours pull in opposing directions).
    """
    # Offsets e = pixel - nearest dyed pixel, world-aligned (X = col, Y = -row): with the
    # offset o = nearest - pixel in (row, col), e = (-o_col, o_row).
    vx, vy, valid = _vortex_planes(corridor, blue, red, method)
    return np.stack([vx, vy], axis=-1), valid


def _vortex_planes(
    corridor: BoolGrid, blue: BoolGrid, red: BoolGrid, method: Literal["edt", "brute"]
) -> tuple[NDArray[np.float32], NDArray[np.float32], BoolGrid]:
    """:func:`vortex_vectors` as separate (h, w) planes vx, vy and the valid mask."""
    br, bc = _nearest_offsets(blue, corridor, method)
    rr, rc = _nearest_offsets(red, corridor, method)
    h, w = corridor.shape
    vx = np.empty((h, w), dtype=np.float32)
    vy = np.empty((h, w), dtype=np.float32)
    valid = np.empty((h, w), dtype=bool)
    rows = max(_CHUNK_PX // max(w, 1), 1)
    for r in range(0, h, rows):  # row blocks that stay in the processor's cache
        b = slice(r, r + rows)
        _vortex_block(br[b], bc[b], rr[b], rc[b], corridor[b], vx[b], vy[b], valid[b])
    return vx, vy, valid


def _vortex_block(
    br: NDArray[np.int32],
    bc: NDArray[np.int32],
    rr: NDArray[np.int32],
    rc: NDArray[np.int32],
    corridor: BoolGrid,
    vx: NDArray[np.float32],
    vy: NDArray[np.float32],
    valid: BoolGrid,
) -> None:
    """Fill ``vx``, ``vy`` and ``valid`` of a block from the offsets to the nearest dyed pixels."""
    opposing = (bc * rc + br * rr) <= 0
    # Squared distances; a dyed pixel itself (0, never in the corridor) gets 1 to stay finite.
    db2 = np.maximum(br * br + bc * bc, 1).astype(np.float32)
    dr2 = np.maximum(rr * rr + rc * rc, 1).astype(np.float32)
    ib = 1.0 / (db2 * np.sqrt(db2))  # 1 / d^3
    ir = 1.0 / (dr2 * np.sqrt(dr2))
    # -grad P = u_red / d_red^2 - u_blue / d_blue^2 = e_red / d_red^3 - e_blue / d_blue^3;
    # rotated by +90 degrees: v = (-n_y, n_x).
    np.subtract(ib * br, ir * rr, out=vx)  # -n_y
    np.subtract(ib * bc, ir * rc, out=vy)  # n_x
    norm = np.hypot(vx, vy)
    np.logical_and(corridor, opposing, out=valid)
    valid &= norm > 0
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = np.where(valid, 1.0 / norm, np.float32(0.0)).astype(np.float32)
    vx *= scale
    vy *= scale


def _smooth_unit(
    vx: NDArray[np.float32], vy: NDArray[np.float32], valid: BoolGrid, sigma_px: float
) -> tuple[NDArray[np.float32], NDArray[np.float32], BoolGrid]:
    """Gaussian normalised convolution of a unit field over its valid pixels; unit result.

    The planes are 0 off ``valid``, so the blur of the field is the weighted sum over the valid
    pixels; its direction is that of the normalised convolution (the weight sum is a positive
    factor), and the result is rescaled to unit length.
    """
    ksize = 2 * int(np.ceil(3.0 * sigma_px)) + 1
    bx, by = (
        np.asarray(
            cv2.GaussianBlur(v, (ksize, ksize), sigma_px, borderType=cv2.BORDER_CONSTANT),
            dtype=np.float32,
        )
        for v in (vx, vy)
    )
    norm = np.asarray(cv2.magnitude(bx, by), dtype=np.float32)
    ok = valid & (norm > 1e-6)
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = np.where(ok, 1.0 / norm, np.float32(0.0)).astype(np.float32)
    bx *= scale
    by *= scale
    return bx, by, ok


def _analysed(
    path: BoolGrid, shape: PathShape | None, resolution_m: float, origin_m: tuple[float, float]
) -> PathShape:
    if shape is None:
        return analyse_path(path, resolution_m=resolution_m, origin_m=origin_m)
    expected = GridFrame(np.shape(path)[0], np.shape(path)[1], resolution_m, origin_m)
    if shape.frame != expected:
        raise InputError(f"the given shape was analysed on {shape.frame}, not on {expected}")
    return shape


def _full_field(
    frame: GridFrame,
    window: tuple[int, int, int, int],
    vx: NDArray[np.float32],
    vy: NDArray[np.float32],
    mask: BoolGrid,
) -> VectorField:
    """Place a window's field (planes already 0 off ``mask``) into the full frame."""
    r0, c0, h, w = window
    full = np.zeros(frame.shape + (2,), dtype=np.float32)
    full_mask = np.zeros(frame.shape, dtype=bool)
    full[r0 : r0 + h, c0 : c0 + w, 0] = vx
    full[r0 : r0 + h, c0 : c0 + w, 1] = vy
    full_mask[r0 : r0 + h, c0 : c0 + w] = mask
    return VectorField(vectors=full, mask=full_mask, frame=frame)


def along_path_field(
    path: BoolGrid,
    *,
    resolution_m: float,
    origin_m: tuple[float, float] = (0.0, 0.0),
    direction: Literal["ccw", "cw"] | None = None,
    start_m: tuple[float, float] | None = None,
    corridor_m: float | None = None,
    length: float = 2.5,
    smooth_m: float | None = DEFAULT_SMOOTH_M,
    shape: PathShape | None = None,
) -> VectorField:
    """Return the field that moves along a drawn path ("contour and redye", thesis 9.1.1).

    Parameters
    ----------
    path : (H, W) bool array
        True on the drawn line (any width). Row 0 is the top edge of the map.
    resolution_m : float
        Edge length of one pixel, in metres.
    origin_m : tuple of float
        World position (x, y) of the image's lower-left corner, in metres.
    direction : {"ccw", "cw"}, optional
        Travel sense of a closed path in the world frame (y up); required for a loop.
    start_m : tuple of float, optional
        World point (x, y) in metres; required for an open path: the end nearest to it is the
        start.
    corridor_m : float, optional
        Half-width of the corridor around the centre line, in metres; default the larger of
        0.05 m and the line's half-width plus 2 px.
    length : float
        Length of every vector (the thesis's direction length, 2.5).
    smooth_m : float or None
        Standard deviation of the Gaussian smoothing, in metres; None or 0 for the raw thesis
        field.
    shape : PathShape, optional
        The result of :func:`~auranav.fields.path_shape.analyse_path` on ``path``, to share it
        with :func:`toward_path_field`.

    Returns
    -------
    VectorField
        Full frame of ``path``: world-frame vectors of norm ``length`` on the corridor, 0
        elsewhere.

    Raises
    ------
    InputError
        Bad values, no line, several lines, or a direction/start not fitting the path.
    PathTopologyError
        The path crosses or branches.
    """
    length = _check_positive("length", length)
    shape = oriented_shape(
        _analysed(path, shape, resolution_m, origin_m), direction=direction, start_m=start_m
    )
    res = shape.frame.resolution_m
    min_corridor_px = shape.half_width_px + 2.0
    if corridor_m is None:
        corridor_px = max(DEFAULT_CORRIDOR_M / res, min_corridor_px)
    else:
        corridor_px = _check_positive("corridor_m", corridor_m) / res
        if corridor_px < 1.0:
            raise InputError(
                f"corridor_m {corridor_m} m is under one pixel ({res} m); use at least {res} m"
            )
    window = _window(shape, corridor_px + 2.0)
    corridor, blue, red = dye_contours(shape, corridor_px=corridor_px, window=window)
    vx, vy, valid = _vortex_planes(corridor, blue, red, "edt")
    if smooth_m:
        sigma_px = _check_positive("smooth_m", smooth_m) / res
        vx, vy, valid = _smooth_unit(vx, vy, valid, sigma_px)
    vx *= np.float32(length)
    vy *= np.float32(length)
    return _full_field(shape.frame, window, vx, vy, valid)


def toward_path_field(
    path: BoolGrid,
    *,
    resolution_m: float,
    origin_m: tuple[float, float] = (0.0, 0.0),
    band_m: float = 0.05,
    profile: Literal["constant", "linear"] = "linear",
    length: float = 3.75,
    ramp_m: float | None = None,
    shape: PathShape | None = None,
) -> VectorField:
    """Return the field that moves toward a drawn path's centre line ("redye center", 9.1.2).

    Parameters
    ----------
    path : (H, W) bool array
        True on the drawn line (any width). Row 0 is the top edge of the map.
    resolution_m : float
        Edge length of one pixel, in metres.
    origin_m : tuple of float
        World position (x, y) of the image's lower-left corner, in metres.
    band_m : float
        Half-width of the tolerance band around the centre line, in metres.
    profile : {"constant", "linear"}
        Vector length: ``length`` everywhere off the centre line (the thesis), or
        ``length * min(1, d / ramp_m)`` with ``d`` the distance to the centre line.
    length : float
        Length of the vectors (the clamp of the linear profile), 3.75 as in the thesis.
    ramp_m : float, optional
        Distance at which the linear profile reaches ``length``, in metres; default ``band_m``.
    shape : PathShape, optional
        The result of :func:`~auranav.fields.path_shape.analyse_path` on ``path``.

    Returns
    -------
    VectorField
        Full frame of ``path``: on the band, world-frame vectors pointing at the nearest
        centre-line point (0 on the centre line itself); 0 elsewhere.

    Raises
    ------
    InputError
        Bad values, no line, several lines.
    PathTopologyError
        The path crosses or branches.
    """
    band = _check_positive("band_m", band_m)
    length = _check_positive("length", length)
    if profile not in ("constant", "linear"):
        raise InputError(f"profile must be 'constant' or 'linear', got {profile!r}")
    ramp = band if ramp_m is None else _check_positive("ramp_m", ramp_m)
    shape = _analysed(path, shape, resolution_m, origin_m)
    res = shape.frame.resolution_m
    band_px = band / res
    window = _window(shape, band_px + 1.0)
    proj: CentreProjection = project_to_centre_line(shape, window, band_px)
    d = proj.distance_px
    if profile == "constant":
        size = np.where(d > 1e-9, length, 0.0)
    else:
        size = length * np.minimum(1.0, d * (res / ramp))
    scale = size / np.maximum(d, 1e-12)
    frame = shape.frame
    full = np.zeros(frame.shape + (2,), dtype=np.float32)
    full_mask = np.zeros(frame.shape, dtype=bool)
    flat = proj.rows * frame.width + proj.cols
    pairs = full.reshape(-1, 2)
    pairs[flat, 0] = (proj.foot[:, 1] - proj.cols) * scale
    pairs[flat, 1] = (proj.rows - proj.foot[:, 0]) * scale
    full_mask.ravel()[flat] = True
    return VectorField(vectors=full, mask=full_mask, frame=frame)
