"""Small synthetic floors for the simulator tests (imported by the test modules)."""

from __future__ import annotations

import numpy as np

from auranav.fields.grid_frame import GridFrame
from auranav.sim.floor_map import FloorMap


def uniform_floor(gray: int, size_m: float = 1.0, resolution_m: float = 0.005) -> FloorMap:
    cells = int(round(size_m / resolution_m))
    return FloorMap(np.full((cells, cells), gray, np.uint8), GridFrame(cells, cells, resolution_m))


def line_floor(size_m: float = 2.0, resolution_m: float = 0.0025, y_m: float = 1.0) -> FloorMap:
    """White floor with a 2 cm black horizontal line centred at ``y_m``."""
    cells = int(round(size_m / resolution_m))
    image = np.full((cells, cells), 255, np.uint8)
    frame = GridFrame(cells, cells, resolution_m)
    rows = np.arange(cells)
    y = frame.to_world(rows, np.zeros(cells))[:, 1]
    image[np.abs(y - y_m) <= 0.01, :] = 0
    return FloorMap(image, frame)
