"""The 50x50 example maps of thesis section 2.2 (figs. 2.6-2.8), reconstructed.

What the thesis shows: fig. 2.6 (right) is a discrete geometric map of 50x50 cells with red
obstacle cells, a blue *Target* that is "a group of cells, not a single cell", and a *Start*;
its potential (left) follows eq. 2.11 ``P_att = d_goal / 450`` and eq. 2.12
``P_rep = 1 / (8 d_obst)`` with dimensionless cell distances, summed per cell from the distances
to the nearest blue and nearest red cell. Fig. 2.7 shows the gradient descent from Start to
Target. The text calls that map "partly idealised": its potential has one global minimum. Fig.
2.8 is "a slightly changed scenario" whose potential has "several local minima".

What we assumed (the plain text of the thesis has no coordinates; the figures are not in it):

- cells are 1 m (``resolution_m = 1``), so metres equal the thesis's dimensionless cells;
- Target: a 3x3 block near the top-right corner (rows 5-7, columns 41-43); Start: cell
  (44, 6) near the bottom-left corner; row 0 is the top edge;
- fig. 2.6: three 4x4 blocks: one upper left (rows 14-17, columns 12-15), one beside the
  direct route (rows 22-25, columns 26-29) that the descent passes on its left, and one lower
  right (rows 36-39, columns 36-39). Placed so that, as the thesis says, the only local minimum
  of the potential is at the Target (the tests check this with ``local_minima``);
- fig. 2.8: the middle block grown into an L-shaped wall (a bar along rows 22-23, columns
  16-29, and a bar along columns 28-29, rows 22-33) whose pocket opens towards the Start. The
  descent runs into the pocket and stops in a local minimum there; the map has further minima
  left of the bar and below the L.

Because the repulsion of eq. 2.12 outweighs the attraction of eq. 2.11 within
``sqrt(450 / 8) = 7.5`` cells of an obstacle, obstacles closer than about 15 cells to one another
or to the border easily create more minima; the layouts keep their distances for that reason.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from auranav.fields.grid_frame import GridFrame
from auranav.types import BoolGrid

__all__ = ["ExampleMap", "figure_2_6_map", "figure_2_8_map"]

_SIZE = 50


@dataclass(frozen=True)
class ExampleMap:
    """An occupancy grid with goal and start, in the thesis's dimensionless cells.

    Attributes
    ----------
    obstacles : (H, W) bool array
        Red cells. Row 0 is the top edge.
    goal : (H, W) bool array
        Blue cells (the Target).
    start_cell : (int, int)
        (row, col) of the Start.
    resolution_m : float
        Cell size in metres; 1.0, so that distances in metres are the thesis's cell counts.
    """

    obstacles: BoolGrid
    goal: BoolGrid
    start_cell: tuple[int, int]
    resolution_m: float = 1.0

    @property
    def frame(self) -> GridFrame:
        """Placement of the map in the world (origin at its lower-left corner)."""
        return GridFrame(self.obstacles.shape[0], self.obstacles.shape[1], self.resolution_m)


def _common() -> tuple[BoolGrid, BoolGrid]:
    obstacles = np.zeros((_SIZE, _SIZE), dtype=bool)
    obstacles[14:18, 12:16] = True  # upper left
    obstacles[36:40, 36:40] = True  # lower right
    goal = np.zeros_like(obstacles)
    goal[5:8, 41:44] = True
    return obstacles, goal


def figure_2_6_map() -> ExampleMap:
    """Return the "partly idealised" map of figs. 2.6/2.7: one global minimum, at the Target.

    Returns
    -------
    ExampleMap
        50x50 cells; see the module docstring for what is reconstructed and what assumed.
    """
    obstacles, goal = _common()
    obstacles[22:26, 26:30] = True  # beside the direct route
    return ExampleMap(obstacles, goal, (44, 6))


def figure_2_8_map() -> ExampleMap:
    """Return the "slightly changed" map of fig. 2.8: several local minima, one on the route.

    Returns
    -------
    ExampleMap
        50x50 cells; the block beside the route of fig. 2.6 is grown into an L-shaped wall.
    """
    obstacles, goal = _common()
    obstacles[22:26, 26:30] = True
    obstacles[22:24, 16:30] = True  # the L's top bar
    obstacles[22:34, 28:30] = True  # the L's right bar
    return ExampleMap(obstacles, goal, (44, 6))
