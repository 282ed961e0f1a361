"""Polyline arithmetic: arclength, point at an arclength, cut, projection.

A polyline is an ``(N, 2)`` float64 array of points (world metres or pixel coordinates; the
functions do not care which, as long as one call uses one unit). Arclengths are measured from
the first point along the segments.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auranav.types import Points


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
    """Return the length of a polyline (0 for fewer than two points)."""
    return float(arclength(points)[-1]) if len(points) > 1 else 0.0


def point_at(points: Points, s: float) -> NDArray[np.float64]:
    """Return the point at arclength ``s`` (clamped to the polyline), shape (2,)."""
    arc = arclength(points)
    s = float(np.clip(s, 0.0, arc[-1]))
    return np.array([np.interp(s, arc, points[:, 0]), np.interp(s, arc, points[:, 1])])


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
    """Return the two parts of a polyline before and after arclength ``s`` (sharing that point)."""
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
    q = np.asarray(p, dtype=np.float64)
    a, b = points[:-1], points[1:]
    ab = b - a
    denom = np.einsum("ij,ij->i", ab, ab)
    t = np.clip(np.einsum("ij,ij->i", q - a, ab) / np.where(denom > 0, denom, 1.0), 0.0, 1.0)
    foot = a + t[:, None] * ab
    d = np.linalg.norm(foot - q, axis=1)
    i = int(np.argmin(d))
    seg = np.linalg.norm(ab, axis=1)
    s = float(seg[:i].sum() + t[i] * seg[i])
    return float(d[i]), s, foot[i]


def direction(points: Points, reach: float) -> NDArray[np.float64]:
    """Return the unit vector from the first point to the point ``reach`` along the polyline.

    ``reach`` is capped at half the polyline's length; a degenerate polyline gives (1, 0).
    """
    s = min(reach, length(points) / 2)
    d = point_at(points, s) - points[0]
    n = float(np.linalg.norm(d))
    return d / n if n > 0 else np.array([1.0, 0.0])
