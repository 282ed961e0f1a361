"""A world the tests draw themselves with OpenCV (not with auranav's layout renderer).

A rounded-rectangle loop 2.4 m x 1.2 m (corner radius 0.3 m), a side loop above its top edge
(station "North Bay") and a dead-end spur below its bottom edge (station "Dock"), forks made of
quarter arcs of radius 0.15 m, drawn 2 cm wide at 5 mm/px.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import cv2
import numpy as np
import yaml

from auranav.fields.grid_frame import GridFrame

RES_M = 0.005
FRAME = GridFrame(480, 640, RES_M)  # 3.2 m x 2.4 m


def arc(cx: float, cy: float, r: float, a0: float, a1: float) -> np.ndarray:
    t = np.radians(np.linspace(a0, a1, 60))
    return np.column_stack([cx + r * np.cos(t), cy + r * np.sin(t)])


def line(x0: float, y0: float, x1: float, y1: float) -> np.ndarray:
    return np.array([[x0, y0], [x1, y1]])


def strokes(extra: list[np.ndarray] | None = None) -> list[np.ndarray]:
    x0, x1, y0, y1, r = 0.4, 2.8, 0.6, 1.8, 0.3
    out = [
        line(x0 + r, y0, x1 - r, y0),
        arc(x1 - r, y0 + r, r, 270, 360),
        line(x1, y0 + r, x1, y1 - r),
        arc(x1 - r, y1 - r, r, 0, 90),
        line(x1 - r, y1, x0 + r, y1),
        arc(x0 + r, y1 - r, r, 90, 180),
        line(x0, y1 - r, x0, y0 + r),
        arc(x0 + r, y0 + r, r, 180, 270),
        # side loop above the top edge: stems at x 1.3 and 1.9
        arc(1.15, 1.95, 0.15, 270, 360),
        arc(1.45, 1.95, 0.15, 180, 270),
        line(1.3, 1.95, 1.3, 2.1),
        line(1.3, 2.1, 1.9, 2.1),
        line(1.9, 2.1, 1.9, 1.95),
        arc(1.75, 1.95, 0.15, 270, 360),
        arc(2.05, 1.95, 0.15, 180, 270),
        line(1.6, 2.05, 1.6, 2.15),  # crossbar of North Bay
        # spur below the bottom edge at x 1.6
        arc(1.45, 0.45, 0.15, 0, 90),
        arc(1.75, 0.45, 0.15, 90, 180),
        line(1.6, 0.45, 1.6, 0.15),
        line(1.525, 0.15, 1.675, 0.15),
    ]
    return out + (extra or [])


TAGS: list[dict[str, Any]] = [
    {"id": 1, "x": 1.6, "y": 2.1, "station": "North Bay"},
    {"id": 2, "x": 1.6, "y": 0.16, "station": "Dock"},
    {"id": 11, "x": 1.15, "y": 1.8},
    {"id": 12, "x": 1.45, "y": 1.8},
    {"id": 13, "x": 1.75, "y": 1.8},
    {"id": 14, "x": 2.05, "y": 1.8},
    {"id": 21, "x": 1.45, "y": 0.6},
    {"id": 22, "x": 1.75, "y": 0.6},
    {"id": 30, "x": 2.8, "y": 1.2},
]


def draw(polylines: list[np.ndarray]) -> np.ndarray:
    image = np.full(FRAME.shape, 255, dtype=np.uint8)
    shift = 3
    for pts in polylines:
        rc = FRAME.to_grid(pts)
        px = np.rint(rc[:, ::-1] * (1 << shift)).astype(np.int32).reshape(-1, 1, 2)
        cv2.polylines(image, [px], False, 0, thickness=4, lineType=cv2.LINE_AA, shift=shift)
    return image


def write_world(
    folder: Path,
    *,
    tags: list[dict[str, Any]] | None = None,
    extra: list[np.ndarray] | None = None,
    direction: str = "cw",
    name: str = "drawn",
) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(folder / f"{name}.png"), draw(strokes(extra)))
    spec = {
        "name": name,
        "map": {"image": f"{name}.png", "resolution": RES_M, "origin": [0.0, 0.0]},
        "direction": direction,
        "tags": tags if tags is not None else TAGS,
    }
    path = folder / f"{name}.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return path


def moved(tag_id: int, dx: float, dy: float) -> list[dict[str, Any]]:
    return [dict(t, x=t["x"] + dx, y=t["y"] + dy) if t["id"] == tag_id else t for t in TAGS]
