"""The thesis's four example paths (figs 9.8-9.11): circle, rectangle, line and triangle.

Each is drawn as a black line on white at any size and line width (OpenCV drawing, optionally
anti-aliased) together with its true centre curve, so tests can compare fields with the exact
geometry.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import cv2
import numpy as np
from numpy.typing import NDArray

from auranav.errors import InputError
from auranav.types import Image

ShapeName = Literal["circle", "rectangle", "line", "triangle"]
SHAPE_NAMES: tuple[ShapeName, ...] = ("circle", "rectangle", "line", "triangle")
"""Names of the built-in example shapes, in the thesis's order."""

_SHIFT = 4  # OpenCV's fractional bits for sub-pixel drawing


@dataclass(frozen=True)
class ExampleShape:
    """A drawn example path and its true centre curve.

    Parameters
    ----------
    name : str
        One of :data:`SHAPE_NAMES`.
    image : (H, W) uint8 array
        Black (0) line on white (255).
    centre_px : (N, 2) float64 array
        The true centre curve, densely sampled, (row, col) in pixels (pixel centres at integers).
    closed : bool
        True for the loops (circle, rectangle, triangle).
    corners_px : (K, 2) float64 array
        Corners of the polygonal shapes (row, col); empty for circle and line.
    """

    name: str
    image: Image
    centre_px: NDArray[np.float64]
    closed: bool
    corners_px: NDArray[np.float64]


def _polygon(points: NDArray[np.float64], closed: bool, step: float) -> NDArray[np.float64]:
    p = np.vstack([points, points[:1]]) if closed else points
    out = []
    for a, b in zip(p[:-1], p[1:], strict=True):
        n = max(int(np.ceil(np.hypot(*(b - a)) / step)), 1)
        out.append(a + (b - a) * (np.arange(n)[:, None] / n))
    if not closed:
        out.append(p[-1:])
    return np.vstack(out)


def draw_example_shape(
    name: ShapeName,
    *,
    size_px: int = 200,
    line_width_px: int = 8,
    antialias: bool = False,
) -> ExampleShape:
    """Draw one of the thesis's example paths.

    Parameters
    ----------
    name : {"circle", "rectangle", "line", "triangle"}
        Which shape.
    size_px : int
        Width and height of the square image.
    line_width_px : int
        Stroke width in pixels (at least 1).
    antialias : bool
        Draw with anti-aliased edges (gray rim) instead of hard ones.

    Returns
    -------
    ExampleShape
        The image and the true centre curve.
    """
    if name not in SHAPE_NAMES:
        raise InputError(f"unknown example shape {name!r}; choose one of {', '.join(SHAPE_NAMES)}")
    if size_px < 16:
        raise InputError(f"size_px must be at least 16, got {size_px}")
    if not 1 <= line_width_px <= size_px // 8:
        raise InputError(f"line_width_px must be in 1..{size_px // 8}, got {line_width_px}")
    image = np.full((size_px, size_px), 255, dtype=np.uint8)
    kind = cv2.LINE_AA if antialias else cv2.LINE_8
    s = float(size_px)
    scale = 1 << _SHIFT
    step = 0.25
    corners = np.zeros((0, 2))
    if name == "circle":
        centre = np.array([0.5 * s - 0.5, 0.5 * s - 0.5])  # (row, col)
        radius = 0.35 * s
        cv2.circle(
            image,
            (int(round(centre[1] * scale)), int(round(centre[0] * scale))),
            int(round(radius * scale)),
            0,
            line_width_px,
            kind,
            _SHIFT,
        )
        a = np.arange(0.0, 2 * np.pi, step / radius)
        truth = np.stack([centre[0] - radius * np.sin(a), centre[1] + radius * np.cos(a)], axis=1)
        closed = True
    else:
        if name == "rectangle":
            corners = np.array([[0.25, 0.15], [0.25, 0.85], [0.75, 0.85], [0.75, 0.15]]) * s
        elif name == "line":
            corners = np.array([[0.8, 0.15], [0.2, 0.85]]) * s
        else:
            corners = np.array([[0.8, 0.12], [0.8, 0.88], [0.18, 0.5]]) * s
        closed = name != "line"
        pts = np.rint(corners[:, ::-1] * scale).astype(np.int32)
        cv2.polylines(image, [pts], closed, 0, line_width_px, kind, _SHIFT)
        corners = pts[:, ::-1].astype(np.float64) / scale
        truth = _polygon(corners, closed, step)
        if not closed:
            corners = np.zeros((0, 2))
    return ExampleShape(name=name, image=image, centre_px=truth, closed=closed, corners_px=corners)
