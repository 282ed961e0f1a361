"""The track of issue 11, drawn and tagged by hand (OpenCV strokes, not auranav's renderer).

A rounded loop whose long edges run 0.3 m apart (semicircle ends of radius 0.15 m), two side
loops above it, two Y-shaped stock spurs below it, forks of two quarter arcs of radius 0.15 m,
19 mm lines at 2.5 mm/px, travel counter-clockwise. The switch tags sit where a person puts
them by eye: 1-6 cm from the centre lines' tangent points, on the loop or on the branch, before
or after the tangent point.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import cv2
import numpy as np
import yaml

from auranav.fields.grid_frame import GridFrame

RES_M = 0.0025
FRAME = GridFrame(760, 1480, RES_M)  # 3.7 m x 1.9 m
LINE_M = 0.019
Y_LOW, Y_HIGH, X_LEFT, X_RIGHT = 0.8, 1.1, 0.5, 3.3


def arc(cx: float, cy: float, r: float, a0: float, a1: float) -> np.ndarray:
    t = np.radians(np.linspace(a0, a1, 90))
    return np.column_stack([cx + r * np.cos(t), cy + r * np.sin(t)])


def line(x0: float, y0: float, x1: float, y1: float) -> np.ndarray:
    return np.array([[x0, y0], [x1, y1]])


def side_loop(c1: float, c2: float, r: float = 0.15, top: float = 1.55) -> list[np.ndarray]:
    y0 = Y_HIGH
    rc = 0.1
    return [
        arc(c1 - r, y0 + r, r, 270, 360),
        arc(c1 + r, y0 + r, r, 180, 270),
        arc(c2 - r, y0 + r, r, 270, 360),
        arc(c2 + r, y0 + r, r, 180, 270),
        line(c1, y0 + r, c1, top - rc),
        arc(c1 + rc, top - rc, rc, 90, 180),
        line(c1 + rc, top, c2 - rc, top),
        arc(c2 - rc, top - rc, rc, 0, 90),
        line(c2, top - rc, c2, y0 + r),
        line((c1 + c2) / 2, top - 0.075, (c1 + c2) / 2, top + 0.075),  # crossbar
    ]


def spur(c: float, r: float = 0.15, bottom: float = 0.35) -> list[np.ndarray]:
    y0 = Y_LOW
    return [
        arc(c - r, y0 - r, r, 0, 90),
        arc(c + r, y0 - r, r, 90, 180),
        line(c, y0 - r, c, bottom),
        line(c - 0.075, bottom, c + 0.075, bottom),  # T crossbar
    ]


def strokes() -> list[np.ndarray]:
    h = (Y_HIGH - Y_LOW) / 2
    mid = (Y_HIGH + Y_LOW) / 2
    return [
        line(X_LEFT, Y_LOW, X_RIGHT, Y_LOW),
        arc(X_RIGHT, mid, h, -90, 90),
        line(X_RIGHT, Y_HIGH, X_LEFT, Y_HIGH),
        arc(X_LEFT, mid, h, 90, 270),
        *side_loop(0.9, 1.4),
        *side_loop(2.2, 2.7),
        *spur(1.2),
        *spur(2.2),
    ]


TAGS: list[dict[str, Any]] = [
    {"id": 1, "x": 1.15, "y": 1.55, "station": "Assembly A"},
    {"id": 2, "x": 2.45, "y": 1.55, "station": "Assembly B"},
    {"id": 3, "x": 1.2, "y": 0.352, "station": "Stock 1"},
    {"id": 4, "x": 2.2, "y": 0.355, "station": "Stock 2"},
    # side loop A (top edge, travel -x): leave at x 1.55, join at x 0.75
    {"id": 11, "x": 1.510, "y": 1.105},  # on the branch arc, 4 cm past the tangent point
    {"id": 12, "x": 0.800, "y": 1.100},  # on the loop, 5 cm on the branch's side
    # side loop B: leave at x 2.85, join at x 2.05
    {"id": 21, "x": 2.800, "y": 1.100},  # on the loop, 5 cm past the tangent point
    {"id": 22, "x": 2.080, "y": 1.103},  # on the branch arc, 3 cm from the tangent point
    # stock 1 (bottom edge, travel +x): leave the loop at x 1.05, join it at x 1.35
    {"id": 31, "x": 1.030, "y": 0.800},  # on the loop, 2 cm before the tangent point
    {"id": 32, "x": 1.292, "y": 0.788},  # on the branch arc, 6 cm from the tangent point
    # stock 2: leave at x 2.05, join at x 2.35
    {"id": 41, "x": 2.110, "y": 0.800},  # on the loop, 6 cm past the tangent point
    {"id": 42, "x": 2.360, "y": 0.800},  # on the loop, 1 cm past the tangent point
    {"id": 50, "x": 3.45, "y": 0.95},  # a line tag on the right end
]


def draw(polylines: list[np.ndarray], width_m: float = LINE_M) -> np.ndarray:
    image = np.full(FRAME.shape, 255, dtype=np.uint8)
    shift = 3
    thickness = max(1, round(width_m / RES_M))
    for pts in polylines:
        rc = FRAME.to_grid(pts)
        px = np.rint(rc[:, ::-1] * (1 << shift)).astype(np.int32).reshape(-1, 1, 2)
        cv2.polylines(image, [px], False, 0, thickness=thickness, lineType=cv2.LINE_AA, shift=shift)
    return image


def write_world(
    folder: Path,
    *,
    tags: list[dict[str, Any]] | None = None,
    extra: list[np.ndarray] | None = None,
    name: str = "issue11",
) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(folder / f"{name}.png"), draw(strokes() + (extra or [])))
    spec = {
        "name": name,
        "map": {"image": f"{name}.png", "resolution": RES_M, "origin": [0.0, 0.0]},
        "direction": "ccw",
        "tags": tags if tags is not None else TAGS,
    }
    path = folder / f"{name}.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return path
