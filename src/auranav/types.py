"""Array aliases shared by the layers; shapes, dtypes and units are in each function's docstring."""

from __future__ import annotations

from typing import TypeAlias

import numpy as np
from numpy.typing import NDArray

BoolGrid: TypeAlias = NDArray[np.bool_]
"""(H, W) bool array; row 0 is the top edge of the map."""

FloatGrid: TypeAlias = NDArray[np.floating]
"""(H, W) float array (a potential, a distance, a gray value)."""

IntGrid: TypeAlias = NDArray[np.integer]
"""(H, W) integer array (labels, indices)."""

VectorGrid: TypeAlias = NDArray[np.float32]
"""(H, W, 2) float32 array of world-frame components (vx, vy)."""

Points: TypeAlias = NDArray[np.float64]
"""(N, 2) float64 array of world points (x, y) in metres."""

Image: TypeAlias = NDArray[np.uint8]
"""(H, W), (H, W, 3) or (H, W, 4) uint8 image as read from disk."""
