"""Response of the AMiRo floor proximity sensors, fitted to measured data.

The coefficients below come from ``data/aal/amiro_robot/sensor_mockup/model_regression/
floor_prox_sense_amiro38.csv`` (GPL-3.0 reference data, not copied here): AMiRo 38 read printed
gray patches 0, 8, ..., 248, 255 with all four floor sensors, 200 samples per patch. The fit was
made at development time (scipy ``least_squares``) as follows:

1. per sensor, the black level ``b`` is the mean at gray 0 and the white level ``w`` the mean
   over the saturated patches (gray >= 160);
2. the normalised means ``(v - b) / (w - b)`` of all four sensors were pooled and fitted with one
   shared shape ``s(g) = min(1, a x + (1 - a) x**p)``, ``x = g / g_sat``: a linear part plus a
   steep power rise that saturates at ``g_sat`` ~ 152.5 (rms residual 0.037, the patch-to-patch
   scatter of the data; the largest residual, 0.17, is one outlying white patch);
3. noise: per sensor, the median over patches of (sample sd / mean), a relative sd.

A simulated sensor reads ``b + (w - b) * s(g)`` times a per-robot gain (drawn around 1 with
``gain_spread_sd``; only one robot was measured, so the spread is an assumption), plus noise.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

FLOOR_SHAPE_LINEAR = 0.1684185
"""Linear share ``a`` of the fitted shape."""
FLOOR_SHAPE_SATURATION_GRAY = 152.51653
"""Gray value ``g_sat`` at which the response saturates (white level)."""
FLOOR_SHAPE_POWER = 5.396992
"""Exponent ``p`` of the steep part of the fitted shape."""

FLOOR_BLACK_TICKS: tuple[float, ...] = (5319.0, 4613.0, 4620.0, 5030.0)
"""Black level per sensor (0 FRONT_RIGHT, 1 WHEEL_RIGHT, 2 WHEEL_LEFT, 3 FRONT_LEFT), ticks."""
FLOOR_WHITE_TICKS: tuple[float, ...] = (42105.0, 33194.0, 31970.0, 37852.0)
"""White (saturated) level per sensor, same order, ticks."""
FLOOR_NOISE_RELATIVE: tuple[float, ...] = (0.0165, 0.0030, 0.0047, 0.0194)
"""Relative noise sd per sensor (sd / value), same order."""
FLOOR_GAIN_SPREAD_SD = 0.05
"""Default sd of the per-robot, per-sensor gain around 1 (an assumption, see module doc)."""


def floor_shape(gray: ArrayLike) -> NDArray[np.float64]:
    """Return the fitted normalised response ``s(g)``: 0 on black, 1 from ``g_sat`` up.

    Parameters
    ----------
    gray : array_like
        Floor gray value, 0 (black) .. 255 (white), may be fractional.

    Returns
    -------
    float64 array
        Normalised response in 0..1, same shape as ``gray``.
    """
    x = np.asarray(gray, dtype=np.float64) * (1.0 / FLOOR_SHAPE_SATURATION_GRAY)
    x = np.minimum(np.maximum(x, 0.0), 1.0)
    out: NDArray[np.float64] = (
        FLOOR_SHAPE_LINEAR * x + (1.0 - FLOOR_SHAPE_LINEAR) * x**FLOOR_SHAPE_POWER
    )
    return out


@dataclass(frozen=True)
class FloorResponse:
    """Black and white levels and noise of the four floor sensors of one robot model.

    Parameters
    ----------
    black_ticks, white_ticks : tuple of 4 float
        Level on black and on white per sensor, in ticks (sensor order of ``amiro``).
    noise_relative : tuple of 4 float
        Noise sd as a fraction of the value, per sensor.
    """

    black_ticks: tuple[float, ...] = FLOOR_BLACK_TICKS
    white_ticks: tuple[float, ...] = FLOOR_WHITE_TICKS
    noise_relative: tuple[float, ...] = FLOOR_NOISE_RELATIVE

    def __post_init__(self) -> None:
        for name in ("black_ticks", "white_ticks", "noise_relative"):
            value = getattr(self, name)
            if len(value) != 4 or not all(np.isfinite(v) and v >= 0 for v in value):
                raise ValueError(f"{name} must be 4 non-negative numbers, got {value}")
        if any(w <= b for b, w in zip(self.black_ticks, self.white_ticks, strict=True)):
            raise ValueError(
                "white levels must exceed black levels, "
                f"got {self.white_ticks} vs {self.black_ticks}"
            )

    def ticks(self, gray: ArrayLike) -> NDArray[np.float64]:
        """Return the noise-free, unit-gain values for gray levels under the four sensors.

        Parameters
        ----------
        gray : (..., 4) array_like
            Gray value under sensors 0..3.

        Returns
        -------
        (..., 4) float64 array
            Value in ticks.
        """
        b = np.asarray(self.black_ticks)
        w = np.asarray(self.white_ticks)
        out: NDArray[np.float64] = b + (w - b) * floor_shape(gray)
        return out
