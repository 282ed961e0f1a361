"""A navigation potential without spurious local minima: geodesic distance to the goal.

Beyond the thesis. Section 2.2 ends with the observation that a potential field with a single
global minimum is rarely to be had (fig. 2.8). The wavefront potential fixes that: the value of
a free cell is the length of the shortest 8-connected path through free cells to the nearest goal
cell (Dijkstra with ``scipy.sparse.csgraph``, all goal cells as sources; straight steps cost one
cell edge, diagonal steps sqrt(2) of it; a diagonal step may not squeeze between two obstacle
cells). Every reachable non-goal cell has a neighbour that is strictly closer to the goal (its
Dijkstra predecessor), so the only local minima on free space are the goal regions.

The force of a cell is the unit vector towards its predecessor (the geodesic distance has
gradient norm 1); it is zero on goal cells, on obstacles and on free cells from which the goal
cannot be reached (their value is ``inf``), so a descent started there ends ``STALLED``.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import sparse
from scipy.sparse import csgraph

from auranav.fields.grid_frame import GridFrame
from auranav.fields.grid_potential import PotentialMap, check_goal_and_obstacles
from auranav.types import BoolGrid

__all__ = ["navigation_function"]


def _pairs(free: BoolGrid, dr: int, dc: int) -> tuple[np.ndarray, np.ndarray]:
    """Return flat indices (a, b) of free cells a and b = a + (dr, dc), dr >= 0, both free."""
    h, w = free.shape
    rows = slice(0, h - dr)
    rows_b = slice(dr, h)
    cols = slice(max(0, -dc), w - max(0, dc))
    cols_b = slice(max(0, dc), w - max(0, -dc))
    ok = free[rows, cols] & free[rows_b, cols_b]
    if dr and dc:  # no corner cutting: both cells beside the diagonal must be free too
        ok &= free[rows_b, cols] & free[rows, cols_b]
    index = np.arange(h * w, dtype=np.int64).reshape(h, w)
    return index[rows, cols][ok], index[rows_b, cols_b][ok]


def navigation_function(
    obstacles: BoolGrid,
    goal: BoolGrid,
    *,
    resolution_m: float,
    origin_m: tuple[float, float] = (0.0, 0.0),
) -> PotentialMap:
    """Return the geodesic distance to the goal through free space as a potential map.

    Parameters
    ----------
    obstacles : (H, W) bool array
        True on obstacle cells. Row 0 is the top edge.
    goal : (H, W) bool array
        True on goal cells; at least one, none on an obstacle.
    resolution_m : float
        Edge length of one cell, in metres.
    origin_m : (float, float)
        World position of the grid's lower-left corner, in metres.

    Returns
    -------
    PotentialMap
        ``value`` (H, W) float64: shortest 8-connected path length to the nearest goal cell, in
        metres; 0 on goal cells, ``inf`` on obstacles and unreachable cells. ``force``
        (H, W, 2) float32: unit world-frame vectors (vx, vy) towards the next cell of the
        shortest path; zero where ``value`` is 0 or ``inf``.

    Notes
    -----
    Time O(N log N) and roughly 100 bytes per cell while the graph is built; meant for maps of
    up to a few million cells.
    """
    obst, target = check_goal_and_obstacles(obstacles, goal)
    frame = GridFrame(obst.shape[0], obst.shape[1], resolution_m, origin_m)
    h, w = obst.shape
    free = ~obst
    sources, targets, lengths = [], [], []
    for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
        a, b = _pairs(free, dr, dc)
        sources.append(a)
        targets.append(b)
        lengths.append(np.full(len(a), resolution_m * math.hypot(dr, dc)))
    graph = sparse.csr_matrix(
        (np.concatenate(lengths), (np.concatenate(sources), np.concatenate(targets))),
        shape=(h * w, h * w),
    )
    goal_nodes = np.flatnonzero(target.ravel())
    distance, predecessor, _ = csgraph.dijkstra(
        graph, directed=False, indices=goal_nodes, return_predecessors=True, min_only=True
    )
    value = distance.reshape(h, w)
    value[obst] = np.inf
    force = np.zeros((h, w, 2), dtype=np.float32)
    has_next = predecessor >= 0
    here = np.flatnonzero(has_next)
    nxt = predecessor[has_next]
    d_col = (nxt % w - here % w).astype(np.float64)
    d_row = (nxt // w - here // w).astype(np.float64)
    norm = np.hypot(d_col, d_row)
    flat = force.reshape(-1, 2)
    flat[here, 0] = d_col / norm
    flat[here, 1] = -d_row / norm  # y up: a smaller row lies above
    return PotentialMap(frame, value, force, target, obst)
