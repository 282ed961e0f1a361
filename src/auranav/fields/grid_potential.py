"""Potential maps of occupancy grids, their force fields and their local minima (thesis 2.2).

A map is an (H, W) grid of cells; row 0 is the top edge; cell centres sit where
:class:`~auranav.fields.grid_frame.GridFrame` puts them. Goal cells carry the attractive
potential, obstacle cells the repulsive one. Each cell's potential depends on its distance to the
*nearest* goal cell centre and to the *nearest* obstacle cell centre (the thesis: "in
Abhangigkeit ihrer Distanz zu einer blauen oder roten Zelle bestimmt und anschliessend
summiert"); both distances and the vectors to the nearest feature come from one exact Euclidean
distance transform each (``scipy.ndimage.distance_transform_edt`` with ``return_indices``),
O(cells), never a loop over obstacles. The force field is the analytic negative gradient built
from those nearest-feature vectors.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import ndimage

from auranav.errors import InputError
from auranav.fields.grid_frame import GridFrame
from auranav.fields.potentials import Potential
from auranav.types import BoolGrid, FloatGrid, IntGrid, VectorGrid

__all__ = [
    "LocalMinima",
    "NearestFeature",
    "PotentialMap",
    "check_bool_grid",
    "check_goal_and_obstacles",
    "local_minima",
    "nearest_feature",
    "potential_map",
]

_EIGHT = np.ones((3, 3), dtype=bool)


def check_bool_grid(name: str, grid: ArrayLike, shape: tuple[int, ...] | None = None) -> BoolGrid:
    """Return ``grid`` as an (H, W) bool array or raise :class:`InputError` naming it.

    Parameters
    ----------
    name : str
        What the grid is, for the message (``"obstacles"``).
    grid : array_like
        Must be 2-D with dtype bool.
    shape : tuple of int, optional
        Required shape (that of a companion grid).

    Returns
    -------
    (H, W) bool array
    """
    arr = np.asarray(grid)
    if arr.dtype != np.bool_:
        raise InputError(f"{name} must be a bool array, got dtype {arr.dtype}")
    if arr.ndim != 2 or 0 in arr.shape:
        raise InputError(f"{name} must be a non-empty 2-D (H, W) grid, got shape {arr.shape}")
    if shape is not None and arr.shape != shape:
        raise InputError(f"{name} must have the map's shape {shape}, got shape {arr.shape}")
    return arr


def _spacing(spacing_m: float | tuple[float, float]) -> tuple[float, float]:
    pair = np.atleast_1d(np.asarray(spacing_m, dtype=np.float64)).ravel()
    if pair.size == 1:
        pair = np.repeat(pair, 2)
    if pair.size != 2 or not np.all(np.isfinite(pair) & (pair > 0)):
        raise InputError(
            f"spacing must be one or two (row, col) positive cell sizes in metres, got {spacing_m}"
        )
    return (float(pair[0]), float(pair[1]))


@dataclass(frozen=True)
class NearestFeature:
    """Distance and vector from every cell centre to the nearest feature cell centre.

    Attributes
    ----------
    distance_m : (H, W) float64 array
        Euclidean distance in metres; 0 on features; ``inf`` everywhere if there is no feature.
    offset_m : (H, W, 2) float64 array
        World-frame vector (x right, y up) from the nearest feature cell centre to this cell
        centre, in metres; its norm is ``distance_m`` (0 where there is no feature).
    index : (2, H, W) int array
        (row, col) of the nearest feature cell; -1 where there is no feature.
    """

    distance_m: NDArray[np.float64]
    offset_m: NDArray[np.float64]
    index: IntGrid


def nearest_feature(
    features: BoolGrid, *, spacing_m: float | tuple[float, float]
) -> NearestFeature:
    """Return the distance and vector from every cell to the nearest feature cell.

    Parameters
    ----------
    features : (H, W) bool array
        True on feature cells (goal or obstacle). Row 0 is the top edge.
    spacing_m : float or (float, float)
        Cell size in metres, one number or (row height, column width); unequal sizes are
        supported here (the potential maps themselves use the square cells of ``GridFrame``).

    Returns
    -------
    NearestFeature
    """
    feats = check_bool_grid("features", features)
    dy, dx = _spacing(spacing_m)
    h, w = feats.shape
    if not feats.any():
        return NearestFeature(
            np.full((h, w), np.inf), np.zeros((h, w, 2)), np.full((2, h, w), -1, dtype=np.intp)
        )
    distance, index = ndimage.distance_transform_edt(
        ~feats, sampling=(dy, dx), return_distances=True, return_indices=True
    )
    rows, cols = np.indices((h, w))
    offset = np.empty((h, w, 2))
    offset[..., 0] = (cols - index[1]) * dx
    offset[..., 1] = (index[0] - rows) * dy  # y up: a feature below (larger row) gives dy > 0
    return NearestFeature(np.asarray(distance, dtype=np.float64), offset, index)


@dataclass(frozen=True)
class PotentialMap:
    """A potential on a grid with its force field, ready for gradient descent.

    Attributes
    ----------
    frame : GridFrame
        Placement of the grid in the world.
    value : (H, W) float64 array
        Potential at every cell centre (dimensionless; ``inf`` allowed, e.g. on obstacles).
    force : (H, W, 2) float32 array
        Negative gradient at every cell centre, world-frame (vx, vy); 0 where undefined.
    goal : (H, W) bool array
        Goal cells: a descent that arrives in one has reached the goal.
    obstacles : (H, W) bool array
        Obstacle cells: a descent that arrives in one has hit an obstacle.
    """

    frame: GridFrame
    value: FloatGrid
    force: VectorGrid
    goal: BoolGrid
    obstacles: BoolGrid

    def __post_init__(self) -> None:
        shape = self.frame.shape
        if self.value.shape != shape or self.force.shape != (*shape, 2):
            raise InputError(
                f"value must have shape {shape} and force {(*shape, 2)}, got shapes "
                f"{self.value.shape} and {self.force.shape}"
            )
        check_bool_grid("goal", self.goal, shape)
        check_bool_grid("obstacles", self.obstacles, shape)


def check_goal_and_obstacles(obstacles: ArrayLike, goal: ArrayLike) -> tuple[BoolGrid, BoolGrid]:
    """Return validated (obstacles, goal) grids: same shape, a goal cell, no overlap.

    Parameters
    ----------
    obstacles, goal : (H, W) bool array_like
        The map's obstacle and goal cells.

    Returns
    -------
    (BoolGrid, BoolGrid)
        The two grids as bool arrays.
    """
    obst = check_bool_grid("obstacles", obstacles)
    target = check_bool_grid("goal", goal, obst.shape)
    if not target.any():
        raise InputError("goal must contain at least one cell, got none")
    clash = np.argwhere(target & obst)
    if len(clash):
        first = tuple(clash[0].tolist())
        raise InputError(
            f"goal and obstacles overlap in {len(clash)} cells, first (row, col) {first}"
        )
    return obst, target


def potential_map(
    obstacles: BoolGrid,
    goal: BoolGrid,
    *,
    resolution_m: float,
    attractive: Potential,
    repulsive: Potential | None,
    origin_m: tuple[float, float] = (0.0, 0.0),
) -> PotentialMap:
    """Return the potential ``attractive(d_goal) + repulsive(d_obstacle)`` of a grid and its force.

    Parameters
    ----------
    obstacles : (H, W) bool array
        True on obstacle cells (the thesis's red cells). Row 0 is the top edge.
    goal : (H, W) bool array
        True on goal cells (blue); at least one, none on an obstacle.
    resolution_m : float
        Edge length of one cell, in metres (1.0 for the thesis's dimensionless cells).
    attractive : Potential
        Potential of the distance to the nearest goal cell centre (e.g. ``EQ_2_11``).
    repulsive : Potential or None
        Potential of the distance to the nearest obstacle cell centre (e.g. ``EQ_2_12``);
        ``None`` for none. The term is zero everywhere when there are no obstacle cells.
    origin_m : (float, float)
        World position of the grid's lower-left corner, in metres.

    Returns
    -------
    PotentialMap
        ``value`` (H, W) float64, ``inf`` on obstacle cells for singular repulsions; ``force``
        (H, W, 2) float32, the analytic negative gradient (1/m) from the nearest-feature
        vectors; each term contributes nothing where its direction is undefined (the
        attraction on goal cells, the repulsion on obstacle cells).
    """
    obst, target = check_goal_and_obstacles(obstacles, goal)
    frame = GridFrame(obst.shape[0], obst.shape[1], resolution_m, origin_m)
    to_goal = nearest_feature(target, spacing_m=resolution_m)
    value = attractive.value(to_goal.distance_m)
    gradient = attractive.gradient(to_goal.offset_m)
    if repulsive is not None and obst.any():
        to_obstacle = nearest_feature(obst, spacing_m=resolution_m)
        value = value + repulsive.value(to_obstacle.distance_m)
        gradient = gradient + repulsive.gradient(to_obstacle.offset_m)
    force = (-gradient).astype(np.float32)
    return PotentialMap(frame, value, force, target, obst)


@dataclass(frozen=True)
class LocalMinima:
    """Every local minimum of a grid potential; a plateau minimum counts once.

    Attributes
    ----------
    cells : (N, 2) int array
        One (row, col) per minimum: the region's cell nearest to the region's centroid. Sorted by
        value, then row, then column.
    values : (N,) float64 array
        The potential of each minimum.
    labels : (H, W) int32 array
        ``k + 1`` on the cells of minimum ``k`` (a plateau has several), 0 elsewhere.
    """

    cells: NDArray[np.intp]
    values: NDArray[np.float64]
    labels: NDArray[np.int32]

    def __len__(self) -> int:
        return len(self.cells)


def local_minima(value: FloatGrid, *, free: BoolGrid | None = None) -> LocalMinima:
    """List every local minimum of a grid potential, 8-connected, plateaus included.

    A minimum is a connected (8-neighbour) region of cells of exactly equal, finite value whose
    every 8-neighbour outside the region is strictly higher. A single cell lower than all its
    neighbours is the common case; a flat region (such as a block of goal cells with potential 0)
    counts once, and only if no cell of the flat region touches a lower cell. Neighbours off the
    map, outside ``free`` or with value NaN are ignored; ``+inf`` cells are never minima.

    Parameters
    ----------
    value : (H, W) float array
        The potential.
    free : (H, W) bool array, optional
        Cells to consider (e.g. ``~obstacles``); all cells when omitted.

    Returns
    -------
    LocalMinima
    """
    v = np.asarray(value, dtype=np.float64)
    if v.ndim != 2 or 0 in v.shape:
        raise InputError(f"value must be a non-empty 2-D (H, W) grid, got shape {v.shape}")
    mask = np.ones(v.shape, dtype=bool) if free is None else check_bool_grid("free", free, v.shape)
    mask = mask & ~np.isnan(v)
    work = np.where(mask, v, np.inf)
    lowest = ndimage.minimum_filter(work, footprint=_EIGHT, mode="constant", cval=np.inf)
    candidate = mask & np.isfinite(work) & (work <= lowest)
    # A candidate whose equal-valued neighbour is not a candidate sits on a plateau that drains
    # somewhere else: the whole connected candidate region is then no minimum.
    padded_v = np.pad(work, 1, constant_values=np.inf)
    padded_c = np.pad(candidate, 1, constant_values=True)
    h, w = v.shape
    drains = np.zeros(v.shape, dtype=bool)
    for dr in (-1, 0, 1):
        for dc in (-1, 0, 1):
            if dr == 0 and dc == 0:
                continue
            nv = padded_v[1 + dr : 1 + dr + h, 1 + dc : 1 + dc + w]
            nc = padded_c[1 + dr : 1 + dr + h, 1 + dc : 1 + dc + w]
            drains |= candidate & (nv == work) & ~nc
    labels, count = ndimage.label(candidate, structure=_EIGHT)
    if count == 0:
        return LocalMinima(
            np.zeros((0, 2), dtype=np.intp), np.zeros(0), np.zeros(v.shape, dtype=np.int32)
        )
    bad = np.bincount(labels[drains], minlength=count + 1).astype(bool)
    bad[0] = True
    keep = np.flatnonzero(~bad)
    remap = np.zeros(count + 1, dtype=np.int32)
    cells, values = _representatives(labels, keep, work)
    order = np.lexsort((cells[:, 1], cells[:, 0], values))
    remap[keep[order]] = np.arange(1, len(keep) + 1, dtype=np.int32)
    return LocalMinima(cells[order], values[order], remap[labels])


def _representatives(
    labels: NDArray[np.int32], keep: NDArray[np.intp], work: NDArray[np.float64]
) -> tuple[NDArray[np.intp], NDArray[np.float64]]:
    """Return, for each kept label, the cell nearest its centroid and the region's value."""
    rows, cols = np.nonzero(np.isin(labels, keep))
    lab = labels[rows, cols]
    slot = np.searchsorted(keep, lab)
    n = np.bincount(slot, minlength=len(keep))
    cr = np.bincount(slot, rows, minlength=len(keep)) / n
    cc = np.bincount(slot, cols, minlength=len(keep)) / n
    dist = (rows - cr[slot]) ** 2 + (cols - cc[slot]) ** 2
    # the first cell (raster order) with the smallest distance to its region's centroid
    order = np.lexsort((cols, rows, dist, slot))
    first = order[np.r_[0, np.flatnonzero(np.diff(slot[order])) + 1]]
    cells = np.stack([rows[first], cols[first]], axis=1).astype(np.intp)
    return cells, work[rows[first], cols[first]]
