"""The fitted response of the AMiRo's VCNL4020 ring sensors (DESIGN.md section 4).

On the real robot a reading is about ``v = 0.9427 / d**2 - 16.25`` ticks for an obstacle at
``d`` metres in front of the sensor (raw range 0..65535). The schemas use the fit only to turn a
chosen distance into a threshold in ticks, once, when a configuration is built.
"""

from __future__ import annotations

import math

RING_FIT_GAIN_TICKS_M2 = 0.9427
"""Numerator of the fitted response, in ticks x m^2."""
RING_FIT_OFFSET_TICKS = 16.25
"""Constant subtracted by the fitted response, in ticks."""
RING_MAX_TICKS = 65535
"""Largest raw reading of a ring sensor."""


def ring_ticks_at(distance_m: float) -> float:
    """Return the fitted ring reading for an obstacle straight ahead of a sensor.

    Parameters
    ----------
    distance_m : float
        Distance from the sensor to the obstacle, in metres; must be positive.

    Returns
    -------
    float
        Expected raw reading, in ticks, clipped to [0, 65535].
    """
    if not math.isfinite(distance_m) or distance_m <= 0:
        raise ValueError(f"distance must be a positive number of metres, got {distance_m}")
    ticks = RING_FIT_GAIN_TICKS_M2 / distance_m**2 - RING_FIT_OFFSET_TICKS
    return min(max(ticks, 0.0), float(RING_MAX_TICKS))


def ring_distance_at(ticks: float) -> float:
    """Return the distance at which the fitted response gives ``ticks`` (inverse of the fit).

    Parameters
    ----------
    ticks : float
        A raw reading, in ticks; must be above ``-16.25``.

    Returns
    -------
    float
        Distance in metres.
    """
    if not math.isfinite(ticks) or ticks <= -RING_FIT_OFFSET_TICKS:
        raise ValueError(f"reading must be a finite number above -16.25 ticks, got {ticks}")
    return math.sqrt(RING_FIT_GAIN_TICKS_M2 / (ticks + RING_FIT_OFFSET_TICKS))
