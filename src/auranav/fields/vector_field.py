"""A vector field on a grid, placed in the world, sampled at world points.

The array is ``(H, W, 2)`` float32 of world-frame components ``(vx, vy)`` (x right, y up), with a
``(H, W)`` bool mask of the cells where the field is defined. The :class:`GridFrame` says where
the (possibly cropped) array lies in the world, so a field cropped to its band samples exactly
like the full frame it came from.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auranav.errors import InputError
from auranav.fields.grid_frame import GridFrame
from auranav.types import BoolGrid, VectorGrid


@dataclass(frozen=True)
class VectorField:
    """A world-frame vector field on a grid with a validity mask.

    Parameters
    ----------
    vectors : (H, W, 2) float32 array
        World-frame components (vx, vy) of each cell; 0 where ``mask`` is False.
    mask : (H, W) bool array
        True where the field is defined.
    frame : GridFrame
        Placement of the array in the world (its shape must be (H, W)).
    """

    vectors: VectorGrid
    mask: BoolGrid
    frame: GridFrame
    _xy_frame: tuple[float, float, float, int, int] = field(init=False, repr=False, compare=False)
    """Plain-float constants of the one-point samplers: origin x, y, resolution, height, width."""

    def __post_init__(self) -> None:
        vectors = np.asarray(self.vectors)
        mask = np.asarray(self.mask)
        if vectors.ndim != 3 or vectors.shape[2] != 2:
            raise InputError(f"vectors must have shape (H, W, 2), got {vectors.shape}")
        if mask.shape != vectors.shape[:2]:
            raise InputError(f"mask shape {mask.shape} does not match vectors {vectors.shape}")
        if mask.shape != self.frame.shape:
            raise InputError(f"frame shape {self.frame.shape} does not match mask {mask.shape}")
        object.__setattr__(self, "vectors", vectors.astype(np.float32, copy=False))
        object.__setattr__(self, "mask", mask.astype(np.bool_, copy=False))
        frame = self.frame
        object.__setattr__(
            self,
            "_xy_frame",
            (
                float(frame.origin_m[0]),
                float(frame.origin_m[1]),
                float(frame.resolution_m),
                frame.height,
                frame.width,
            ),
        )

    @property
    def nbytes(self) -> int:
        """Memory held by the vector and mask arrays, in bytes."""
        return int(self.vectors.nbytes + self.mask.nbytes)

    def _points(self, points: ArrayLike) -> tuple[NDArray[np.float64], bool]:
        p = np.asarray(points, dtype=np.float64)
        single = p.shape == (2,)
        p = p.reshape(1, 2) if single else p
        if p.ndim != 2 or p.shape[1] != 2:
            raise InputError(
                f"points must have shape (N, 2) or (2,) of (x, y) metres, got {p.shape}"
            )
        return p, single

    def _nearest_cells(
        self, p: NDArray[np.float64]
    ) -> tuple[NDArray[np.intp], NDArray[np.intp], NDArray[np.bool_]]:
        rc = self.frame.to_grid(p)
        r = np.rint(rc[:, 0]).astype(np.intp)
        c = np.rint(rc[:, 1]).astype(np.intp)
        on = self.frame.contains(p) & np.isfinite(rc).all(axis=1)
        r = np.clip(r, 0, self.frame.height - 1)
        c = np.clip(c, 0, self.frame.width - 1)
        inside = on & self.mask[r, c]
        return r, c, inside

    def contains(self, points: ArrayLike) -> NDArray[np.bool_]:
        """Return whether world points fall into a cell where the field is defined.

        Parameters
        ----------
        points : (N, 2) or (2,) array_like
            World (x, y) in metres.

        Returns
        -------
        (N,) or () bool array
            True where the nearest cell is on the grid and inside the mask.
        """
        p, single = self._points(points)
        inside = self._nearest_cells(p)[2]
        return inside[0] if single else inside

    def at(
        self, points: ArrayLike, *, method: Literal["bilinear", "nearest"] = "bilinear"
    ) -> NDArray[np.float64]:
        """Sample the field at world points.

        Bilinear sampling interpolates between the four surrounding cell centres, using only
        cells inside the mask (weights renormalised), so the field keeps its length up to the
        edge of the mask and has no dead cell on a centre line.

        Parameters
        ----------
        points : (N, 2) or (2,) array_like
            World (x, y) in metres.
        method : {"bilinear", "nearest"}
            Interpolation between cell centres.

        Returns
        -------
        (N, 2) or (2,) float64 array
            World-frame (vx, vy); 0 off the grid and where the nearest cell is outside the mask.
        """
        if method not in ("bilinear", "nearest"):
            raise InputError(f"method must be 'bilinear' or 'nearest', got {method!r}")
        p, single = self._points(points)
        if single:
            # One point per call is what a control loop asks for: plain floats beat the
            # vectorised path (numpy's per-call overhead) by an order of magnitude.
            return self._at_one(float(p[0, 0]), float(p[0, 1]), method)
        r, c, inside = self._nearest_cells(p)
        out = np.zeros((p.shape[0], 2), dtype=np.float64)
        if method == "nearest":
            out[inside] = self.vectors[r[inside], c[inside]]
        else:
            rc = self.frame.to_grid(p[inside])
            r0 = np.floor(rc[:, 0]).astype(np.intp)
            c0 = np.floor(rc[:, 1]).astype(np.intp)
            fr = rc[:, 0] - r0
            fc = rc[:, 1] - c0
            acc = np.zeros((rc.shape[0], 2), dtype=np.float64)
            wsum = np.zeros(rc.shape[0], dtype=np.float64)
            h, w = self.frame.shape
            for dr, dc, wt in (
                (0, 0, (1 - fr) * (1 - fc)),
                (0, 1, (1 - fr) * fc),
                (1, 0, fr * (1 - fc)),
                (1, 1, fr * fc),
            ):
                rr = r0 + dr
                cc = c0 + dc
                ok = (rr >= 0) & (rr < h) & (cc >= 0) & (cc < w)
                rr = np.clip(rr, 0, h - 1)
                cc = np.clip(cc, 0, w - 1)
                wt = np.where(ok & self.mask[rr, cc], wt, 0.0)
                acc += wt[:, None] * self.vectors[rr, cc]
                wsum += wt
            # The nearest cell is inside the mask, so its weight is >= 1/4 and wsum > 0.
            out[inside] = acc / np.maximum(wsum, 1e-12)[:, None]
        return out[0] if single else out

    def _at_one(self, x: float, y: float, method: str) -> NDArray[np.float64]:
        """Sample one world point as a (2,) array (the single-point path of :meth:`at`)."""
        if method == "nearest":
            cell = self._cell_xy(x, y)
            if cell is None:
                return np.zeros(2, dtype=np.float64)
            return np.array(self.vectors[cell], dtype=np.float64)
        return np.array(self.at_xy(x, y), dtype=np.float64)

    def _cell_xy(self, x: float, y: float) -> tuple[int, int] | None:
        """Return the nearest cell (row, col) of a world point when it is inside the mask."""
        x0, y0, res, h, w = self._xy_frame
        col = (x - x0) / res - 0.5
        row = h - 0.5 - (y - y0) / res
        if not (-0.5 <= row < h - 0.5 and -0.5 <= col < w - 0.5):
            return None  # also for NaN
        rn = min(max(round(row), 0), h - 1)
        cn = min(max(round(col), 0), w - 1)
        return (rn, cn) if self.mask[rn, cn] else None

    def contains_xy(self, x_m: float, y_m: float) -> bool:
        """Return whether one world point falls into a cell where the field is defined.

        The same rule as :meth:`contains`, for one point in plain floats (no array is made).

        Parameters
        ----------
        x_m, y_m : float
            World point in metres.

        Returns
        -------
        bool
        """
        return self._cell_xy(x_m, y_m) is not None

    def at_xy(self, x_m: float, y_m: float) -> tuple[float, float]:
        """Sample the field bilinearly at one world point, in plain floats.

        The same rules and values as :meth:`at` with ``method="bilinear"`` for one point, without
        numpy's per-call overhead (what a control loop asks for: one point per tick).

        Parameters
        ----------
        x_m, y_m : float
            World point in metres.

        Returns
        -------
        (float, float)
            World-frame (vx, vy); (0, 0) off the grid and where the nearest cell is outside the
            mask.
        """
        x0, y0, res, h, w = self._xy_frame
        col = (x_m - x0) / res - 0.5
        row = h - 0.5 - (y_m - y0) / res
        if not (-0.5 <= row < h - 0.5 and -0.5 <= col < w - 0.5):
            return (0.0, 0.0)  # also for NaN
        mask = self.mask
        rn = min(max(round(row), 0), h - 1)
        cn = min(max(round(col), 0), w - 1)
        if not mask[rn, cn]:
            return (0.0, 0.0)
        item = self.vectors.item
        r0 = math.floor(row)
        c0 = math.floor(col)
        r1 = r0 + 1
        c1 = c0 + 1
        fr = row - r0
        fc = col - c0
        # The four surrounding centres in a fixed order (the vectorised path's order, so the
        # sums round alike); a neighbour counts when its weight is positive, it is on the grid
        # and inside the mask.
        ax = ay = wsum = 0.0
        wt = (1 - fr) * (1 - fc)
        if wt > 0.0 and 0 <= r0 and 0 <= c0 and mask[r0, c0]:
            ax += wt * item(r0, c0, 0)
            ay += wt * item(r0, c0, 1)
            wsum += wt
        wt = (1 - fr) * fc
        if wt > 0.0 and 0 <= r0 and c1 < w and mask[r0, c1]:
            ax += wt * item(r0, c1, 0)
            ay += wt * item(r0, c1, 1)
            wsum += wt
        wt = fr * (1 - fc)
        if wt > 0.0 and r1 < h and 0 <= c0 and mask[r1, c0]:
            ax += wt * item(r1, c0, 0)
            ay += wt * item(r1, c0, 1)
            wsum += wt
        wt = fr * fc
        if wt > 0.0 and r1 < h and c1 < w and mask[r1, c1]:
            ax += wt * item(r1, c1, 0)
            ay += wt * item(r1, c1, 1)
            wsum += wt
        if wsum <= 0.0:  # exactly on the nearest centre with zero weight elsewhere
            return (item(rn, cn, 0), item(rn, cn, 1))
        return (ax / wsum, ay / wsum)

    def cropped(self, margin_px: int = 1) -> VectorField:
        """Return the field cut to the bounding box of its mask plus a margin.

        Parameters
        ----------
        margin_px : int
            Cells kept around the mask's bounding box (clipped at the grid's edge).

        Returns
        -------
        VectorField
            Same samples at every world point; its frame is a sub-frame of this one.
        """
        if margin_px < 0:
            raise InputError(f"margin_px must be >= 0, got {margin_px}")
        rows = np.flatnonzero(self.mask.any(axis=1))
        cols = np.flatnonzero(self.mask.any(axis=0))
        if rows.size == 0:
            raise InputError("cannot crop an empty field (its mask is False everywhere)")
        r0 = max(int(rows[0]) - margin_px, 0)
        r1 = min(int(rows[-1]) + margin_px + 1, self.frame.height)
        c0 = max(int(cols[0]) - margin_px, 0)
        c1 = min(int(cols[-1]) + margin_px + 1, self.frame.width)
        return VectorField(
            vectors=self.vectors[r0:r1, c0:c1].copy(),
            mask=self.mask[r0:r1, c0:c1].copy(),
            frame=self.frame.sub_frame(r0, c0, r1 - r0, c1 - c0),
        )
