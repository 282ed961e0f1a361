"""Curvature of a path from its along field, and the message move-to-target sends it in.

move-to-target knows the leg's along field; move-robot's heading law adds ``v * kappa`` as a
feed-forward. The curvature travels on ``/R/path_curvature`` as plain data.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from auranav.bus import topics
from auranav.bus.messages import Message
from auranav.fields.vector_field import VectorField
from auranav.schemas.planar import wrap_angle


@dataclass(frozen=True, slots=True)
class PathCurvature(Message):
    """The path's curvature at the robot, as estimated by move-to-target.

    Parameters
    ----------
    sender : str
        Schema that estimated it.
    curvature_per_m : float
        Signed curvature in 1/m, positive when the path turns left (counter-clockwise).
    stamp_s : float
        Bus time of the estimate, in seconds.
    """

    TYPE_NAME: ClassVar[str] = "schemas.PathCurvature"
    sender: str
    curvature_per_m: float
    stamp_s: float


def path_curvature_topic(robot: str) -> str:
    """Return ``/R/path_curvature``.

    Parameters
    ----------
    robot : str
        Robot name.

    Returns
    -------
    str
    """
    return topics.join(robot, "path_curvature")


def along_curvature(
    field: VectorField,
    x_m: float,
    y_m: float,
    lookahead_m: float,
    here: tuple[float, float] | None = None,
) -> float:
    """Return the curvature of the along field's streamline at (x, y), looking ahead.

    The field is sampled at the point and at ``lookahead_m`` along its direction there; the
    curvature is the change of direction over that distance.

    Parameters
    ----------
    field : VectorField
        An along-path field.
    x_m, y_m : float
        The point, world frame, in metres.
    lookahead_m : float
        Sampling distance ahead, in metres.
    here : tuple of float or None
        The field's sample at (x, y) if the caller has it already (saves one lookup).

    Returns
    -------
    float
        Curvature in 1/m (positive: turning left); 0 where the field or the point ahead is
        undefined.
    """
    if here is None:
        here = field.at_xy(x_m, y_m)
    hx, hy = here
    norm = math.hypot(hx, hy)
    if norm == 0.0:
        return 0.0
    # The field is 0 off the grid and outside its mask, so a zero sample ahead covers both.
    ax, ay = field.at_xy(x_m + lookahead_m * hx / norm, y_m + lookahead_m * hy / norm)
    if ax == 0.0 and ay == 0.0:
        return 0.0
    turn = wrap_angle(math.atan2(ay, ax) - math.atan2(hy, hx))
    return turn / lookahead_m
