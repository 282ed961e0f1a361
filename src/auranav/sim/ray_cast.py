"""Distances along rays to circles, oriented boxes and the inside of a rectangle (vectorised).

Every function takes ray origins ``o`` and unit directions ``d`` of matching shape ``(..., 2)``
in metres and returns the distance to the first hit along each ray, ``inf`` when there is none
and 0 when the origin is already inside the shape.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


def ray_circle_distance(
    origin: FloatArray, direction: FloatArray, centre: FloatArray, radius: FloatArray
) -> FloatArray:
    """Return the distance along rays to circles.

    Parameters
    ----------
    origin, direction : (..., 2) float64 arrays
        Ray origins (metres) and unit directions.
    centre : (..., 2) float64 array
        Circle centres, broadcast against ``origin``.
    radius : (...) float64 array
        Circle radii in metres, broadcast against the ray shape.

    Returns
    -------
    (...) float64 array
        Distance in metres; ``inf`` for a miss or a circle behind the ray.
    """
    mx = origin[..., 0] - centre[..., 0]
    my = origin[..., 1] - centre[..., 1]
    b = mx * direction[..., 0] + my * direction[..., 1]
    c = mx * mx + my * my - radius * radius
    disc = b * b - c
    t = -b - np.sqrt(np.maximum(disc, 0.0))
    hit = (disc >= 0.0) & (t >= 0.0)
    return np.where(c <= 0.0, 0.0, np.where(hit, t, np.inf))


def ray_box_distance(
    origin: FloatArray,
    direction: FloatArray,
    centre: FloatArray,
    half: FloatArray,
    cos_yaw: FloatArray,
    sin_yaw: FloatArray,
) -> FloatArray:
    """Return the distance along rays to oriented boxes (slab method).

    Parameters
    ----------
    origin, direction : (..., 2) float64 arrays
        Ray origins (metres) and unit directions.
    centre, half : (..., 2) float64 arrays
        Box centres and half extents along the box axes, in metres; broadcast against the rays.
    cos_yaw, sin_yaw : (...) float64 arrays
        Cosine and sine of the box yaw.

    Returns
    -------
    (...) float64 array
        Distance in metres; ``inf`` for a miss.
    """
    rx = origin[..., 0] - centre[..., 0]
    ry = origin[..., 1] - centre[..., 1]
    # ray in the box frame (rotate by -yaw)
    ox = cos_yaw * rx + sin_yaw * ry
    oy = -sin_yaw * rx + cos_yaw * ry
    dx = cos_yaw * direction[..., 0] + sin_yaw * direction[..., 1]
    dy = -sin_yaw * direction[..., 0] + cos_yaw * direction[..., 1]
    dx = np.where(np.abs(dx) < 1e-12, 1e-12, dx)
    dy = np.where(np.abs(dy) < 1e-12, 1e-12, dy)
    hx = half[..., 0]
    hy = half[..., 1]
    tx1 = (-hx - ox) / dx
    tx2 = (hx - ox) / dx
    ty1 = (-hy - oy) / dy
    ty2 = (hy - oy) / dy
    t_near = np.maximum(np.minimum(tx1, tx2), np.minimum(ty1, ty2))
    t_far = np.minimum(np.maximum(tx1, tx2), np.maximum(ty1, ty2))
    hit = t_far >= np.maximum(t_near, 0.0)
    return np.where(hit, np.maximum(t_near, 0.0), np.inf)


def ray_rectangle_exit_distance(
    origin: FloatArray,
    direction: FloatArray,
    lower: tuple[float, float],
    upper: tuple[float, float],
) -> FloatArray:
    """Return the distance along rays from inside an axis-aligned rectangle to its border.

    Parameters
    ----------
    origin, direction : (..., 2) float64 arrays
        Ray origins (metres) and unit directions.
    lower, upper : tuple of float
        Corners (x_min, y_min) and (x_max, y_max) of the rectangle, in metres.

    Returns
    -------
    (...) float64 array
        Distance in metres, 0 for an origin outside the rectangle.
    """
    dx = direction[..., 0]
    dy = direction[..., 1]
    # the bound ahead along each axis; |d| is kept away from 0 (a parallel ray: t ~ 1e12 m)
    bound_x = np.where(dx > 0, upper[0], lower[0])
    bound_y = np.where(dy > 0, upper[1], lower[1])
    dx = np.where(dx > 0, np.maximum(dx, 1e-12), np.minimum(dx, -1e-12))
    dy = np.where(dy > 0, np.maximum(dy, 1e-12), np.minimum(dy, -1e-12))
    tx = (bound_x - origin[..., 0]) / dx
    ty = (bound_y - origin[..., 1]) / dy
    return np.maximum(np.minimum(tx, ty), 0.0)
