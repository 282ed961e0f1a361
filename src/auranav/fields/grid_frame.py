"""The one conversion between grid indices and world coordinates.

World frame (DESIGN.md section 5): x right, y up, origin at the lower-left corner of the map image
(the ROS map_server convention). Pixel (row r, column c) of an H-row grid has its centre at
``x = origin_x + (c + 0.5) * res`` and ``y = origin_y + (H - r - 0.5) * res``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auranav.errors import InputError


@dataclass(frozen=True)
class GridFrame:
    """Placement of an (H, W) grid in the world.

    Parameters
    ----------
    height, width : int
        Grid size in cells (rows, columns).
    resolution_m : float
        Edge length of one cell, in metres; must be positive and finite.
    origin_m : tuple of float
        World position (x, y) of the grid's lower-left corner, in metres.
    """

    height: int
    width: int
    resolution_m: float
    origin_m: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        if self.height <= 0 or self.width <= 0:
            raise InputError(f"grid must have at least one cell, got {self.height}x{self.width}")
        if not np.isfinite(self.resolution_m) or self.resolution_m <= 0:
            raise InputError(
                f"resolution must be a positive number of metres per pixel, got {self.resolution_m}"
            )
        if len(self.origin_m) != 2 or not np.all(np.isfinite(self.origin_m)):
            raise InputError(
                f"origin must be two finite numbers (x, y) in metres, got {self.origin_m}"
            )
        object.__setattr__(self, "origin_m", (float(self.origin_m[0]), float(self.origin_m[1])))

    @property
    def shape(self) -> tuple[int, int]:
        """(H, W) of the grid."""
        return (self.height, self.width)

    @property
    def size_m(self) -> tuple[float, float]:
        """Extent (width, height) of the grid in metres."""
        return (self.width * self.resolution_m, self.height * self.resolution_m)

    def to_world(self, rows: ArrayLike, cols: ArrayLike) -> NDArray[np.float64]:
        """Return the world positions of (possibly fractional) grid indices.

        Parameters
        ----------
        rows, cols : array_like
            Row and column indices of equal shape; integer indices address cell centres.

        Returns
        -------
        (..., 2) float64 array
            World (x, y) in metres.
        """
        r = np.asarray(rows, dtype=np.float64)
        c = np.asarray(cols, dtype=np.float64)
        x = self.origin_m[0] + (c + 0.5) * self.resolution_m
        y = self.origin_m[1] + (self.height - r - 0.5) * self.resolution_m
        return np.stack([x, y], axis=-1)

    def to_grid(self, points: ArrayLike) -> NDArray[np.float64]:
        """Return the fractional (row, col) indices of world points.

        Parameters
        ----------
        points : (..., 2) array_like
            World (x, y) in metres.

        Returns
        -------
        (..., 2) float64 array
            (row, col); integer values are cell centres, so rounding gives the nearest cell.
        """
        p = np.asarray(points, dtype=np.float64)
        if p.shape[-1:] != (2,):
            raise InputError(f"points must have shape (..., 2) of (x, y) metres, got {p.shape}")
        col = (p[..., 0] - self.origin_m[0]) / self.resolution_m - 0.5
        row = self.height - 0.5 - (p[..., 1] - self.origin_m[1]) / self.resolution_m
        return np.stack([row, col], axis=-1)

    def contains(self, points: ArrayLike) -> NDArray[np.bool_]:
        """Return whether world points lie on the grid (inside its outer edge).

        Parameters
        ----------
        points : (..., 2) array_like
            World (x, y) in metres.

        Returns
        -------
        (...) bool array
        """
        rc = self.to_grid(points)
        return (
            (rc[..., 0] >= -0.5)
            & (rc[..., 0] < self.height - 0.5)
            & (rc[..., 1] >= -0.5)
            & (rc[..., 1] < self.width - 0.5)
        )

    def sub_frame(self, row0: int, col0: int, height: int, width: int) -> GridFrame:
        """Return the frame of the window ``[row0:row0+height, col0:col0+width]`` of this grid.

        Parameters
        ----------
        row0, col0 : int
            Top-left cell of the window.
        height, width : int
            Window size in cells.

        Returns
        -------
        GridFrame
            Same resolution; its origin is the window's lower-left corner.
        """
        bottom_row = row0 + height  # the window's lower edge, counted from the top
        origin = (
            self.origin_m[0] + col0 * self.resolution_m,
            self.origin_m[1] + (self.height - bottom_row) * self.resolution_m,
        )
        return GridFrame(height, width, self.resolution_m, origin)
