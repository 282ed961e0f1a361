"""Render a vector layout to a gray map image (black lines on white, anti-aliased)."""

from __future__ import annotations

import math

import cv2
import numpy as np
from scipy.spatial import cKDTree

from auranav.errors import InputError
from auranav.fields.grid_frame import GridFrame
from auranav.types import Image
from auranav.world.layout import Layout


def layout_frame(
    layout: Layout, resolution_m: float, origin_m: tuple[float, float] = (0.0, 0.0)
) -> GridFrame:
    """Return the grid a layout renders to: its size at ``resolution_m``, placed at ``origin_m``.

    Parameters
    ----------
    layout : Layout
        The drawing; its ``size_m`` sets the map extent.
    resolution_m : float
        Metres per pixel.
    origin_m : tuple of float
        World position of the map's lower-left corner, in metres.

    Returns
    -------
    GridFrame
    """
    if not math.isfinite(resolution_m) or resolution_m <= 0:
        raise InputError(
            f"resolution must be a positive number of metres per pixel, got {resolution_m}"
        )
    width = round(layout.size_m[0] / resolution_m)
    height = round(layout.size_m[1] / resolution_m)
    if width * height > 64_000_000 or width < 1 or height < 1:
        raise InputError(
            f"a {layout.size_m[0]} m x {layout.size_m[1]} m layout at {resolution_m} m/px gives a "
            f"{width}x{height} px map (expected 1 px to 64 Mpx)"
        )
    return GridFrame(height, width, resolution_m, origin_m)


def render_layout(layout: Layout, frame: GridFrame) -> Image:
    """Draw every element of a layout as a stroke of the layout's line width.

    Each pixel's gray value follows the distance ``d`` from its centre to the nearest centre
    line: 0 (black) for ``d <= w/2 - res/2``, 255 (white) for ``d >= w/2 + res/2``, linear in
    between (so strokes are anti-aliased and a threshold at 128 gives the exact stroke).

    Parameters
    ----------
    layout : Layout
        The drawing, in world coordinates (metres).
    frame : GridFrame
        The grid to draw on (see :func:`layout_frame`).

    Returns
    -------
    (H, W) uint8 array
        Gray image, 0 black (line) to 255 white; row 0 is the top edge.
    """
    res = frame.resolution_m
    half_w = layout.line_width_m / 2
    samples = np.concatenate(layout.polylines(step_m=res / 5))
    image = np.full(frame.shape, 255, dtype=np.uint8)
    rc = frame.to_grid(samples)
    inside = (
        (rc[:, 0] > -1 - half_w / res)
        & (rc[:, 0] < frame.height + half_w / res)
        & (rc[:, 1] > -1 - half_w / res)
        & (rc[:, 1] < frame.width + half_w / res)
    )
    if not inside.any():
        return image
    # Candidate pixels: those within the stroke's reach of a sample's pixel.
    seeds = np.zeros(frame.shape, dtype=np.uint8)
    r = np.clip(np.rint(rc[inside, 0]).astype(np.intp), 0, frame.height - 1)
    c = np.clip(np.rint(rc[inside, 1]).astype(np.intp), 0, frame.width - 1)
    seeds[r, c] = 1
    reach = 2 * math.ceil(half_w / res + 1.5) + 1
    candidates = cv2.dilate(seeds, np.ones((reach, reach), np.uint8)) > 0
    rows, cols = np.nonzero(candidates)
    centres = frame.to_world(rows, cols)
    distance, _ = cKDTree(samples).query(centres, distance_upper_bound=half_w + res)
    darkness = np.clip((half_w - distance) / res + 0.5, 0.0, 1.0)  # inf -> 0
    image[rows, cols] = np.rint(255.0 * (1.0 - darkness)).astype(np.uint8)
    return image
