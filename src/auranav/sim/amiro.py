"""Geometry of the AMiRo mini robot (DESIGN.md section 4): body, wheels and sensor placement.

All positions are in the robot frame: origin at the centre of the wheel axle (which is also the
centre of the round body), x forward, y left, angles counter-clockwise from forward.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

RING_YAW_DEG: tuple[float, ...] = (157.5, 112.5, 67.5, 22.5, -22.5, -67.5, -112.5, -157.5)
"""Yaw of ring sensors 0..7, counter-clockwise from forward, in degrees."""

FLOOR_SENSOR_XY_M: tuple[tuple[float, float], ...] = (
    (0.0445, -0.0035),
    (0.0285, -0.032),
    (0.0285, 0.032),
    (0.0445, 0.0035),
)
"""Positions (x forward, y left) of floor sensors 0..3 from the wheel axle, in metres."""


@dataclass(frozen=True)
class AmiroBody:
    """Dimensions of one AMiRo.

    Parameters
    ----------
    body_diameter_m : float
        Diameter of the round body (the collision and ring-sensor rim), in metres.
    wheel_base_m : float
        Distance between the wheel contact points, in metres.
    wheel_diameter_m : float
        Nominal wheel diameter, in metres (odometry assumes it).
    floor_spot_diameter_m : float
        Diameter of the floor area a floor sensor averages over, in metres.
    rfid_range_m : float
        A tag reads when its centre is within this distance of the robot centre, in metres.
    """

    body_diameter_m: float = 0.099
    wheel_base_m: float = 0.069
    wheel_diameter_m: float = 0.05571
    floor_spot_diameter_m: float = 0.0115
    rfid_range_m: float = 0.10

    @property
    def radius_m(self) -> float:
        """Radius of the body, in metres."""
        return self.body_diameter_m / 2.0

    def ring_yaw_rad(self) -> NDArray[np.float64]:
        """Return the ring sensor yaws, (8,) float64 radians, sensor order 0..7."""
        return np.deg2rad(np.asarray(RING_YAW_DEG, dtype=np.float64))

    def floor_sensor_xy(self) -> NDArray[np.float64]:
        """Return the floor sensor positions in the robot frame, (4, 2) float64 metres."""
        return np.asarray(FLOOR_SENSOR_XY_M, dtype=np.float64)
