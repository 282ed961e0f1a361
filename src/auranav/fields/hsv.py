"""HSV colouring of vector fields, as in the thesis's figures (fig. 9.12).

Hue is the direction on the colour wheel, measured counter-clockwise from the world x axis
(0 deg red, 120 deg green, 240 deg blue; y up); value is the length relative to ``max_length``;
saturation is 1. Cells outside the mask are gray.
"""

from __future__ import annotations

import cv2
import numpy as np
from numpy.typing import NDArray

from auranav.errors import InputError
from auranav.types import BoolGrid, VectorGrid

BACKGROUND_RGB = (128, 128, 128)
"""Colour of cells where the field is not defined (the thesis's gray plane)."""


def field_to_rgb(
    vectors: VectorGrid,
    mask: BoolGrid | None = None,
    *,
    max_length: float | None = None,
    background: tuple[int, int, int] = BACKGROUND_RGB,
) -> NDArray[np.uint8]:
    """Colour a vector field: hue = direction, value = length.

    Parameters
    ----------
    vectors : (H, W, 2) float array
        World-frame (vx, vy); row 0 is the top of the picture.
    mask : (H, W) bool array, optional
        Where the field is defined; default where the vector is not zero.
    max_length : float, optional
        Length shown at full value; default the longest vector.
    background : tuple of int
        RGB of cells outside the mask.

    Returns
    -------
    (H, W, 3) uint8 array
        RGB picture.
    """
    v = np.asarray(vectors, dtype=np.float32)
    if v.ndim != 3 or v.shape[2] != 2:
        raise InputError(f"vectors must have shape (H, W, 2), got {v.shape}")
    length = np.hypot(v[..., 0], v[..., 1])
    m = length > 0 if mask is None else np.asarray(mask, dtype=bool)
    if m.shape != v.shape[:2]:
        raise InputError(f"mask shape {m.shape} does not match vectors {v.shape}")
    top = float(length[m].max()) if max_length is None and m.any() else (max_length or 1.0)
    if top <= 0:
        top = 1.0
    hue = np.degrees(np.arctan2(v[..., 1], v[..., 0])) % 360.0
    hsv = np.stack([hue, np.ones_like(hue), np.clip(length / top, 0.0, 1.0)], axis=-1).astype(
        np.float32
    )
    rgb = cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB)
    out: NDArray[np.uint8] = np.rint(np.clip(rgb, 0.0, 1.0) * 255.0).astype(np.uint8)
    out[~m] = background
    return out


def colour_wheel(size_px: int = 128) -> NDArray[np.uint8]:
    """Return the colour wheel legend: a disc of unit vectors scaled by radius.

    Parameters
    ----------
    size_px : int
        Width and height of the picture.

    Returns
    -------
    (size_px, size_px, 3) uint8 array
        Direction as hue, distance from the centre as value; gray outside the disc.
    """
    if size_px < 3:
        raise InputError(f"size_px must be at least 3, got {size_px}")
    c = (size_px - 1) / 2.0
    r, col = np.mgrid[0:size_px, 0:size_px].astype(np.float32)
    v = np.stack([(col - c) / c, (c - r) / c], axis=-1)
    inside = np.hypot(v[..., 0], v[..., 1]) <= 1.0
    return field_to_rgb(v, inside, max_length=1.0)
