"""Contacts between robots (discs), obstacles and the map border, and the events reporting them."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from auranav.sim.obstacles import ObstacleArrays

ContactKind = Literal["robot", "obstacle", "wall"]


@dataclass(frozen=True)
class CollisionEvent:
    """The start of a contact, as reported by the simulator.

    Attributes
    ----------
    time_s : float
        Simulated time of the first step at which the bodies overlap.
    kind : {"robot", "obstacle", "wall"}
        What the robot touched: another robot, an obstacle, or the map border.
    robots : tuple of str
        The robot(s) involved: two names for ``"robot"``, one otherwise.
    other : str
        The other party: the second robot's name, the obstacle's name, or ``"border"``.
    x_m, y_m : float
        Contact point in the map frame, in metres (the point of the other body nearest to the
        robot centre; for two robots the midpoint of their centres).
    """

    time_s: float
    kind: ContactKind
    robots: tuple[str, ...]
    other: str
    x_m: float
    y_m: float

    def key(self) -> tuple[str, tuple[str, ...], str]:
        """Return the identity of the contact (kind, robots, other), independent of time."""
        return (self.kind, self.robots, self.other)


@dataclass(frozen=True)
class Contact:
    """An overlap found at one instant (indices, not names).

    Attributes
    ----------
    kind : {"robot", "cylinder", "box", "wall"}
    robot : int
        Index of the (first) robot.
    other : int
        Second robot, cylinder or box index; -1 for the wall.
    x_m, y_m : float
        Contact point, metres.
    """

    kind: str
    robot: int
    other: int
    x_m: float
    y_m: float


def find_contacts(
    xy: NDArray[np.float64],
    radius_m: float,
    obstacles: ObstacleArrays,
    lower: tuple[float, float],
    upper: tuple[float, float],
) -> list[Contact]:
    """Return every overlap of robot discs with each other, obstacles and the map border.

    Parameters
    ----------
    xy : (N, 2) float64 array
        Robot centres, metres.
    radius_m : float
        Robot body radius, metres.
    obstacles : ObstacleArrays
        Static obstacles.
    lower, upper : tuple of float
        Corners of the map rectangle (its border is a wall), metres.

    Returns
    -------
    list of Contact
        In a fixed order: robot pairs (i < j), cylinders, boxes, walls, each by robot index.
    """
    contacts: list[Contact] = []
    n = xy.shape[0]
    if n > 1:
        diff = xy[:, None, :] - xy[None, :, :]
        d2 = np.einsum("ijk,ijk->ij", diff, diff)
        touching = d2 < (2.0 * radius_m) ** 2
        # the diagonal always touches: more than n True entries means a real contact
        if np.count_nonzero(touching) > n:
            for i, j in zip(*np.nonzero(np.triu(touching, 1)), strict=True):
                mid = 0.5 * (xy[i] + xy[j])
                contacts.append(Contact("robot", int(i), int(j), float(mid[0]), float(mid[1])))
    if obstacles.cylinder_xy.shape[0]:
        diff = xy[:, None, :] - obstacles.cylinder_xy[None, :, :]
        dist = np.sqrt(np.einsum("ijk,ijk->ij", diff, diff))
        reach = radius_m + obstacles.cylinder_radius[None, :]
        for i, j in zip(*np.nonzero(dist < reach), strict=True):
            toward = diff[i, j] / max(dist[i, j], 1e-12)
            point = obstacles.cylinder_xy[j] + obstacles.cylinder_radius[j] * toward
            contacts.append(Contact("cylinder", int(i), int(j), float(point[0]), float(point[1])))
    if obstacles.box_xy.shape[0]:
        rel = xy[:, None, :] - obstacles.box_xy[None, :, :]
        c = obstacles.box_cos[None, :]
        s = obstacles.box_sin[None, :]
        lx = c * rel[..., 0] + s * rel[..., 1]
        ly = -s * rel[..., 0] + c * rel[..., 1]
        half = obstacles.box_half
        qx = np.clip(lx, -half[None, :, 0], half[None, :, 0])
        qy = np.clip(ly, -half[None, :, 1], half[None, :, 1])
        dist2 = (lx - qx) ** 2 + (ly - qy) ** 2
        for i, j in zip(*np.nonzero(dist2 < radius_m**2), strict=True):
            px = obstacles.box_xy[j, 0] + c[0, j] * qx[i, j] - s[0, j] * qy[i, j]
            py = obstacles.box_xy[j, 1] + s[0, j] * qx[i, j] + c[0, j] * qy[i, j]
            contacts.append(Contact("box", int(i), int(j), float(px), float(py)))
    low_x, low_y = np.minimum.reduce(xy, axis=0).tolist()
    high_x, high_y = np.maximum.reduce(xy, axis=0).tolist()
    if (
        low_x - radius_m >= lower[0]
        and low_y - radius_m >= lower[1]
        and high_x + radius_m <= upper[0]
        and high_y + radius_m <= upper[1]
    ):
        return contacts
    out_low = xy - radius_m < np.asarray(lower)
    out_high = xy + radius_m > np.asarray(upper)
    for i in np.flatnonzero(out_low.any(axis=1) | out_high.any(axis=1)):
        px = float(np.clip(xy[i, 0], lower[0], upper[0]))
        py = float(np.clip(xy[i, 1], lower[1], upper[1]))
        gaps = (xy[i, 0] - lower[0], upper[0] - xy[i, 0], xy[i, 1] - lower[1], upper[1] - xy[i, 1])
        side = int(np.argmin(gaps))
        if side == 0:
            px = lower[0]
        elif side == 1:
            px = upper[0]
        elif side == 2:
            py = lower[1]
        else:
            py = upper[1]
        contacts.append(Contact("wall", int(i), -1, px, py))
    return contacts
