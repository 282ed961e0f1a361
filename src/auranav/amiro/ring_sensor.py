"""Response of the AMiRo ring proximity sensor (VCNL4020) fitted on the real robot.

DESIGN.md section 4: ``v = 0.9427 / d**2 - 16.25`` ticks for a surface at distance ``d`` metres on
the sensor axis, attenuated by ``|cos(1.2365 * theta)|`` for a surface ``theta`` radians off the
axis, noise sd about 4.6 ticks, raw range 0..65535 (about 9.4k at 1 cm, 361 at 5 cm, 78 at 10 cm).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

RING_GAIN_TICKS_M2 = 0.9427
"""Numerator of the fitted inverse-square response, in ticks * m^2."""
RING_OFFSET_TICKS = 16.25
"""Offset subtracted from the inverse-square term, in ticks."""
RING_ANGLE_FACTOR = 1.2365
"""Factor of the off-axis angle inside the attenuation ``|cos(factor * theta)|``."""
RING_NOISE_SD_TICKS = 4.6
"""Standard deviation of the measurement noise, in ticks."""
RING_MAX_TICKS = 65535
"""Largest raw value (16 bit)."""

RING_RANGE_M = float(np.sqrt(RING_GAIN_TICKS_M2 / RING_OFFSET_TICKS))
"""Distance beyond which the fitted response is zero (about 0.241 m)."""
RING_HALF_CONE_RAD = float(np.pi / 2.0 / RING_ANGLE_FACTOR)
"""Half opening of the sensor cone, where the attenuation reaches zero (about 72.8 deg)."""


def ring_response_ticks(
    distance_m: ArrayLike, off_axis_rad: ArrayLike = 0.0
) -> NDArray[np.float64]:
    """Return the noise-free ring sensor value for a surface at a distance and angle.

    Parameters
    ----------
    distance_m : array_like
        Distance from the sensor to the surface, in metres (``inf`` for nothing in range).
    off_axis_rad : array_like
        Angle between the sensor axis and the direction to the surface, in radians; broadcast
        against ``distance_m``. Beyond the cone (``RING_HALF_CONE_RAD``) the value is 0.

    Returns
    -------
    float64 array
        Value in ticks, clipped to 0..65535 (not rounded).
    """
    d = np.asarray(distance_m, dtype=np.float64)
    theta = np.abs(np.asarray(off_axis_rad, dtype=np.float64))
    with np.errstate(divide="ignore"):
        base = RING_GAIN_TICKS_M2 / (d * d) - RING_OFFSET_TICKS
    attenuation = np.where(
        theta < RING_HALF_CONE_RAD, np.abs(np.cos(RING_ANGLE_FACTOR * theta)), 0.0
    )
    return np.clip(base * attenuation, 0.0, float(RING_MAX_TICKS))


def ring_ticks_at(distance_m: float) -> float:
    """Return the fitted reading for a surface straight ahead of a sensor (scalar form).

    The schemas use it to turn a chosen distance into a threshold in ticks, once, when a
    configuration is built.

    Parameters
    ----------
    distance_m : float
        Distance from the sensor to the surface, in metres; must be positive.

    Returns
    -------
    float
        Expected raw reading, in ticks, clipped to [0, 65535].
    """
    if not math.isfinite(distance_m) or distance_m <= 0:
        raise ValueError(f"distance must be a positive number of metres, got {distance_m}")
    return float(ring_response_ticks(distance_m))


def ring_distance_at(ticks: float) -> float:
    """Return the distance at which the fitted response gives ``ticks`` (inverse of the fit).

    Parameters
    ----------
    ticks : float
        A raw reading, in ticks; must be above ``-RING_OFFSET_TICKS``.

    Returns
    -------
    float
        Distance in metres.
    """
    if not math.isfinite(ticks) or ticks <= -RING_OFFSET_TICKS:
        raise ValueError(
            f"reading must be a finite number above {-RING_OFFSET_TICKS} ticks, got {ticks}"
        )
    return math.sqrt(RING_GAIN_TICKS_M2 / (ticks + RING_OFFSET_TICKS))
