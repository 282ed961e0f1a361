"""Small planar helpers: angle wrapping, rotation and a 2-D pose (SI units, world frame)."""

from __future__ import annotations

import math
from dataclasses import dataclass

_TWO_PI = 2.0 * math.pi


def wrap_angle(angle_rad: float) -> float:
    """Return ``angle_rad`` wrapped into [-pi, pi).

    Parameters
    ----------
    angle_rad : float
        Any angle, in radians.

    Returns
    -------
    float
        The same direction in [-pi, pi).
    """
    return (angle_rad + math.pi) % _TWO_PI - math.pi


def rotate(x: float, y: float, angle_rad: float) -> tuple[float, float]:
    """Return the vector (x, y) rotated counter-clockwise by ``angle_rad``.

    Parameters
    ----------
    x, y : float
        Vector components.
    angle_rad : float
        Rotation angle, in radians, counter-clockwise.

    Returns
    -------
    tuple of float
        The rotated (x, y).
    """
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return (c * x - s * y, s * x + c * y)


@dataclass(frozen=True, slots=True)
class Pose2:
    """A planar pose: position in metres and heading in radians (counter-clockwise from +x).

    Parameters
    ----------
    x_m, y_m : float
        Position, in metres.
    heading_rad : float
        Heading, in radians; stored wrapped into [-pi, pi).
    """

    x_m: float
    y_m: float
    heading_rad: float

    def __post_init__(self) -> None:
        heading = self.heading_rad
        if not (math.isfinite(self.x_m) and math.isfinite(self.y_m) and math.isfinite(heading)):
            raise ValueError(f"pose must be finite, got {self}")
        object.__setattr__(self, "heading_rad", (heading + math.pi) % _TWO_PI - math.pi)

    def compose(self, other: Pose2) -> Pose2:
        """Return ``self * other``: ``other`` expressed in the frame this pose defines.

        Parameters
        ----------
        other : Pose2
            A pose relative to this one.

        Returns
        -------
        Pose2
        """
        dx, dy = rotate(other.x_m, other.y_m, self.heading_rad)
        return Pose2(self.x_m + dx, self.y_m + dy, self.heading_rad + other.heading_rad)

    def inverse(self) -> Pose2:
        """Return the pose ``p`` with ``self.compose(p)`` the identity.

        Returns
        -------
        Pose2
        """
        x, y = rotate(-self.x_m, -self.y_m, -self.heading_rad)
        return Pose2(x, y, -self.heading_rad)
