"""Gradient-descent navigation on a potential map, with an honest outcome (thesis 2.2, fig. 2.7).

The agent moves in continuous world coordinates: at every step it samples the map's force field
bilinearly between the four surrounding cell centres and moves a fixed distance ``step_m`` in
that direction. The descent stops with the first rule that applies, checked in this order:

1. ``REACHED``: the cell nearest to the current point is a goal cell.
2. ``HIT_OBSTACLE``: that cell is an obstacle cell. This can happen: a bounded repulsion
   (``QuadraticRepulsive``), no repulsion at all, or a step longer than the repulsion's reach
   lets the attraction pull the agent into an obstacle. The descent stops there rather than
   walking through it.
3. Stall: the sampled force is (numerically) zero, at most ``1e-9`` times the map's strongest
   force. ``LOCAL_MINIMUM`` if a local minimum of the potential (:func:`local_minima`, on the
   free cells, minima touching the goal excluded) lies within 1.5 cells; otherwise ``STALLED``
   (a saddle, a ridge, or a region the field does not cover, such as cells a navigation
   function cannot reach).
4. ``STEP_LIMIT``: ``max_steps`` steps were taken.
5. ``LEFT_MAP``: the next point lies off the grid; it is the last point of the path.
6. No progress: the potential at the path's points (bilinear between the finite values of the
   four surrounding cells) has not set a new low for ``patience_steps`` steps. A descent that
   makes progress, even zig-zagging slowly down a narrow valley, keeps setting new lows; one
   that jitters round a minimum, overshoots or circles does not. Then ``LOCAL_MINIMUM`` if a
   local minimum (as in 3.) lies within ``r + 1.5`` cells of the mean of those last points,
   ``r`` being their largest distance from the mean; else ``OSCILLATION``: the agent moves for
   ever without settling at a spurious minimum, e.g. it overshoots the goal back and forth (the
   thesis's "konstantes Uberschwingen" of the linear attraction, 2.1.1) or circles in a vortex
   field.

A ``LOCAL_MINIMUM`` result names the minimum's representative cell, one of the cells that
:func:`~auranav.fields.grid_potential.local_minima` lists.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auranav.errors import InputError
from auranav.fields.grid_potential import LocalMinima, PotentialMap, local_minima
from auranav.types import Points

__all__ = ["Descent", "Outcome", "descend"]

_STALL_FRACTION = 1e-9
"""A sampled force below this fraction of the map's strongest force counts as zero."""


class Outcome(Enum):
    """How a gradient descent ended."""

    REACHED = "reached the goal"
    LOCAL_MINIMUM = "stuck in a local minimum"
    OSCILLATION = "oscillating without progress"
    STALLED = "stalled where the force vanishes"
    LEFT_MAP = "left the map"
    HIT_OBSTACLE = "ran into an obstacle"
    STEP_LIMIT = "hit the step limit"


@dataclass(frozen=True)
class Descent:
    """The result of :func:`descend`.

    Attributes
    ----------
    outcome : Outcome
        Why the descent stopped.
    path_m : (N, 2) float64 array
        World points (x, y) in metres from the start; N - 1 steps. For ``LEFT_MAP`` the last
        point is the first one off the map.
    minimum_cell : (int, int) or None
        For ``LOCAL_MINIMUM``: (row, col) of the minimum's representative cell as listed by
        ``local_minima``; None otherwise.
    message : str
        One line for humans: outcome, where, after how many steps.
    """

    outcome: Outcome
    path_m: Points
    minimum_cell: tuple[int, int] | None
    message: str

    @property
    def steps(self) -> int:
        """Number of steps taken."""
        return len(self.path_m) - 1

    @property
    def end_m(self) -> tuple[float, float]:
        """Last point of the path, (x, y) in metres."""
        return (float(self.path_m[-1, 0]), float(self.path_m[-1, 1]))


@dataclass
class _Minima:
    """Local minima of the map away from the goal, computed only when a trap needs them."""

    pmap: PotentialMap
    found: LocalMinima | None = None
    spurious: NDArray[np.bool_] | None = None  # per label: True unless it touches the goal

    def near(self, row: float, col: float, radius_cells: float) -> tuple[int, int] | None:
        if self.found is None:
            self.found = local_minima(self.pmap.value, free=~self.pmap.obstacles)
            touching = np.unique(self.found.labels[self.pmap.goal])
            self.spurious = np.ones(len(self.found) + 1, dtype=bool)
            self.spurious[touching] = False
            self.spurious[0] = False
        assert self.spurious is not None
        h, w = self.pmap.frame.shape
        k = int(math.ceil(radius_cells))
        r0, r1 = max(0, int(row) - k - 1), min(h, int(row) + k + 2)
        c0, c1 = max(0, int(col) - k - 1), min(w, int(col) + k + 2)
        window = self.found.labels[r0:r1, c0:c1]
        rr, cc = np.nonzero(self.spurious[window])
        if len(rr) == 0:
            return None
        dist = np.hypot(rr + r0 - row, cc + c0 - col)
        best = int(np.argmin(dist))
        if dist[best] > radius_cells:
            return None
        label = int(window[rr[best], cc[best]])
        cell = self.found.cells[label - 1]
        return (int(cell[0]), int(cell[1]))


def _bilinear(force: NDArray[np.float32], row: float, col: float) -> tuple[float, float]:
    """Sample an (H, W, 2) field between the four cell centres around (row, col)."""
    h, w = force.shape[:2]
    r = min(max(row, 0.0), h - 1.0)
    c = min(max(col, 0.0), w - 1.0)
    r0, c0 = min(int(r), max(h - 2, 0)), min(int(c), max(w - 2, 0))
    fr, fc = r - r0, c - c0
    r1, c1 = min(r0 + 1, h - 1), min(c0 + 1, w - 1)
    top = (1 - fc) * force[r0, c0].astype(np.float64) + fc * force[r0, c1]
    bottom = (1 - fc) * force[r1, c0].astype(np.float64) + fc * force[r1, c1]
    v = (1 - fr) * top + fr * bottom
    return (float(v[0]), float(v[1]))


def _bilinear_value(value: NDArray[np.floating], row: float, col: float) -> float:
    """Sample an (H, W) grid bilinearly, using only the finite ones of the four corners."""
    h, w = value.shape
    r = min(max(row, 0.0), h - 1.0)
    c = min(max(col, 0.0), w - 1.0)
    r0, c0 = min(int(r), max(h - 2, 0)), min(int(c), max(w - 2, 0))
    r1, c1 = min(r0 + 1, h - 1), min(c0 + 1, w - 1)
    fr, fc = r - r0, c - c0
    total = weight = 0.0
    for rr, cc, wgt in (
        (r0, c0, (1 - fr) * (1 - fc)),
        (r0, c1, (1 - fr) * fc),
        (r1, c0, fr * (1 - fc)),
        (r1, c1, fr * fc),
    ):
        v = float(value[rr, cc])
        if math.isfinite(v) and wgt > 0:
            total += wgt * v
            weight += wgt
    return total / weight if weight > 0 else math.inf


def _start_point(
    pmap: PotentialMap, start_m: ArrayLike | None, start_cell: tuple[int, int] | None
) -> tuple[float, float]:
    if (start_m is None) == (start_cell is None):
        raise InputError("give exactly one of start_m (x, y metres) or start_cell (row, col)")
    frame = pmap.frame
    if start_cell is not None:
        r, c = start_cell
        if not (0 <= r < frame.height and 0 <= c < frame.width) or r != int(r) or c != int(c):
            raise InputError(
                f"start_cell must be an integer (row, col) on the {frame.height}x{frame.width} "
                f"grid, got {start_cell}"
            )
        point = frame.to_world(r, c)
    else:
        point = np.asarray(start_m, dtype=np.float64)
        if point.shape != (2,) or not np.all(np.isfinite(point)):
            raise InputError(f"start_m must be a finite (x, y) in metres, got {start_m!r}")
        if not frame.contains(point):
            raise InputError(f"start_m {tuple(point.tolist())} lies off the map {frame}")
    return (float(point[0]), float(point[1]))


def descend(
    pmap: PotentialMap,
    *,
    step_m: float,
    start_m: ArrayLike | None = None,
    start_cell: tuple[int, int] | None = None,
    max_steps: int = 10_000,
    patience_steps: int | None = None,
) -> Descent:
    """Follow the force field of a potential map from a start point with fixed steps.

    Parameters
    ----------
    pmap : PotentialMap
        From :func:`~auranav.fields.grid_potential.potential_map` or
        :func:`~auranav.fields.navigation_function.navigation_function`.
    step_m : float
        Length of every step, in metres; positive.
    start_m : (2,) array_like, optional
        Start point (x, y) in metres, on the map. Give this or ``start_cell``.
    start_cell : (int, int), optional
        Start cell (row, col); the descent starts at its centre.
    max_steps : int
        Most steps to take before giving up with ``STEP_LIMIT``; non-negative.
    patience_steps : int, optional
        Steps without a new low of the potential after which the descent counts as making no
        progress (rule 6); >= 1; default ``max(20, ceil(2 resolution / step_m))``.

    Returns
    -------
    Descent
        The outcome and the path; see the module docstring for the rules.
    """
    if not (math.isfinite(step_m) and step_m > 0):
        raise InputError(f"step_m must be a positive number of metres, got {step_m}")
    if int(max_steps) != max_steps or max_steps < 0:
        raise InputError(f"max_steps must be a non-negative integer, got {max_steps}")
    frame = pmap.frame
    res = frame.resolution_m
    if patience_steps is None:
        patience_steps = max(20, int(math.ceil(2.0 * res / step_m)))
    if int(patience_steps) != patience_steps or patience_steps < 1:
        raise InputError(f"patience_steps must be an integer >= 1, got {patience_steps}")
    x, y = _start_point(pmap, start_m, start_cell)
    h, w = frame.shape
    norms = np.hypot(pmap.force[..., 0], pmap.force[..., 1])
    finite = norms[np.isfinite(norms)]
    stall = _STALL_FRACTION * float(finite.max()) if finite.size else 0.0
    minima = _Minima(pmap)
    path: list[tuple[float, float]] = [(x, y)]
    best = math.inf
    best_step = 0

    def grid(px: float, py: float) -> tuple[float, float]:
        return (h - 0.5 - (py - frame.origin_m[1]) / res, (px - frame.origin_m[0]) / res - 0.5)

    def cell_of(row: float, col: float) -> tuple[int, int]:
        return (
            min(max(int(math.floor(row + 0.5)), 0), h - 1),
            min(max(int(math.floor(col + 0.5)), 0), w - 1),
        )

    def done(outcome: Outcome, where: str, minimum: tuple[int, int] | None = None) -> Descent:
        steps = len(path) - 1
        px, py = path[-1]
        text = f"{outcome.value} {where} at ({px:.4g}, {py:.4g}) m after {steps} steps"
        return Descent(outcome, np.asarray(path, dtype=np.float64), minimum, text)

    def trapped(why: str) -> Descent:
        recent = np.asarray(path[-patience_steps - 1 :])
        centre = recent.mean(axis=0)
        spread_cells = float(np.max(np.hypot(*(recent - centre).T))) / res
        crow, ccol = grid(float(centre[0]), float(centre[1]))
        found = minima.near(crow, ccol, spread_cells + 1.5)
        if found is not None:
            return done(Outcome.LOCAL_MINIMUM, f"(cell {found}; {why})", found)
        return done(Outcome.OSCILLATION, f"({why})")

    row, col = grid(x, y)
    cell = cell_of(row, col)
    while True:
        if pmap.goal[cell]:
            return done(Outcome.REACHED, f"in cell {cell}")
        if pmap.obstacles[cell]:
            return done(Outcome.HIT_OBSTACLE, f"in cell {cell}")
        steps = len(path) - 1
        fx, fy = _bilinear(pmap.force, row, col)
        norm = math.hypot(fx, fy)
        if not norm > stall:  # also catches NaN
            found = minima.near(row, col, 1.5)
            if found is not None:
                return done(Outcome.LOCAL_MINIMUM, f"(cell {found}; zero force)", found)
            return done(Outcome.STALLED, f"in cell {cell}")
        if steps >= max_steps:
            return done(Outcome.STEP_LIMIT, f"in cell {cell}")
        level = _bilinear_value(pmap.value, row, col)
        if steps == 0 or level < best - 1e-12 * max(1.0, abs(best)):
            best, best_step = level, steps
        elif steps - best_step >= patience_steps:
            return trapped(f"no new low of the potential for {patience_steps} steps")
        x, y = x + step_m * fx / norm, y + step_m * fy / norm
        path.append((x, y))
        row, col = grid(x, y)
        if not (-0.5 <= row < h - 0.5 and -0.5 <= col < w - 0.5):
            return done(Outcome.LEFT_MAP, "past the edge")
        cell = cell_of(row, col)
