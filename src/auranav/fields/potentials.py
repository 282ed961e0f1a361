"""Potential functions of the distance to a feature (thesis eq. 2.1-2.12 and 9.1-9.3).

Every potential is a small frozen dataclass holding its parameters, with three methods:

- ``value(distance_m)``: the potential ``P(d)`` (dimensionless);
- ``slope(distance_m)``: its derivative ``dP/dd`` (1/m), the "Betrag des Gradienten" of the
  thesis (eq. 2.2, 2.4, 2.7, 2.9);
- ``gradient(offset_m)``: the gradient vector ``dP/dd * offset / |offset|`` from the vector
  ``offset`` that points from the nearest feature point to the evaluated point, so a gradient
  field follows directly from nearest-feature vectors (a distance transform with indices).

The distance is Euclidean and non-negative. Where the direction is undefined (``offset = 0``,
on the feature itself) ``gradient`` returns the zero vector. The thesis's example maps use
dimensionless cell distances; pass ``resolution_m = 1`` grids for them.

:func:`vortex` rotates any vector field by +90 deg or -90 deg (thesis section 2.1.3).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from enum import Enum

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auranav.errors import InputError

__all__ = [
    "EQ_2_5",
    "EQ_2_10",
    "EQ_2_11",
    "EQ_2_12",
    "EQ_9_1",
    "EQ_9_2",
    "EQ_9_3_PER_PX",
    "ConicParabolicAttractive",
    "HyperbolicRepulsive",
    "InverseDistance",
    "LinearAttractive",
    "Potential",
    "QuadraticAttractive",
    "QuadraticRepulsive",
    "Turn",
    "vortex",
]


def _distances(distance_m: ArrayLike) -> NDArray[np.float64]:
    """Return distances as float64, refusing negative or NaN values."""
    d = np.asarray(distance_m, dtype=np.float64)
    if d.size and not np.all(d >= 0):  # also catches NaN
        bad = d[~(d >= 0)].flat[0]
        raise InputError(f"distance must be non-negative metres, got {bad}")
    return d


def _check_gain(name: str, gain: float, *, allow_negative: bool = False) -> None:
    ok = math.isfinite(gain) and (gain != 0 if allow_negative else gain > 0)
    if not ok:
        expected = "a finite non-zero number" if allow_negative else "a positive finite number"
        raise InputError(f"{name} must be {expected}, got {gain}")


def _check_positive_distance(name: str, distance_m: float, *, allow_inf: bool) -> None:
    ok = distance_m > 0 and (allow_inf or math.isfinite(distance_m))
    if not ok or math.isnan(distance_m):
        raise InputError(f"{name} must be a positive number of metres, got {distance_m}")


@dataclass(frozen=True)
class Potential(ABC):
    """A potential as a function of the distance to the nearest feature (goal or obstacle)."""

    @abstractmethod
    def value(self, distance_m: ArrayLike) -> NDArray[np.float64]:
        """Return the potential at the given distances.

        Parameters
        ----------
        distance_m : array_like
            Non-negative distances to the nearest feature, in metres; any shape.

        Returns
        -------
        float64 array
            Same shape; dimensionless potential (``inf`` at a singularity).
        """

    @abstractmethod
    def slope(self, distance_m: ArrayLike) -> NDArray[np.float64]:
        """Return the derivative ``dP/dd`` at the given distances.

        Parameters
        ----------
        distance_m : array_like
            Non-negative distances to the nearest feature, in metres; any shape.

        Returns
        -------
        float64 array
            Same shape, in 1/m; positive for attractive, negative for repulsive potentials.
        """

    def gradient(self, offset_m: ArrayLike) -> NDArray[np.float64]:
        """Return the gradient vector from the vectors feature -> point.

        Parameters
        ----------
        offset_m : (..., 2) array_like
            Vector from the nearest feature point to the evaluated point, in metres (world frame,
            x right, y up, or any other frame: the result is in the same frame).

        Returns
        -------
        (..., 2) float64 array
            ``slope(|offset|) * offset / |offset|`` in 1/m; zero where ``offset`` is zero (the
            direction is undefined there) and where the slope is zero. The force on the agent
            is the negative of this.
        """
        offset = np.asarray(offset_m, dtype=np.float64)
        if offset.shape[-1:] != (2,):
            raise InputError(f"offset must have shape (..., 2), got shape {offset.shape}")
        d = np.hypot(offset[..., 0], offset[..., 1])
        with np.errstate(divide="ignore", invalid="ignore"):
            scale = np.where(d > 0, self.slope(d) / np.where(d > 0, d, 1.0), 0.0)
        return offset * scale[..., None]


@dataclass(frozen=True)
class LinearAttractive(Potential):
    """Conic attraction ``P = gain * d`` (eq. 2.1, slope eq. 2.2; eq. 2.5/2.11 with 1/450).

    Parameters
    ----------
    gain_per_m : float
        ``eta_att`` in 1/m, positive.
    """

    gain_per_m: float = 1.0

    def __post_init__(self) -> None:
        _check_gain("gain_per_m", self.gain_per_m)

    def value(self, distance_m: ArrayLike) -> NDArray[np.float64]:  # noqa: D102
        return self.gain_per_m * _distances(distance_m)

    def slope(self, distance_m: ArrayLike) -> NDArray[np.float64]:  # noqa: D102
        return np.full_like(_distances(distance_m), self.gain_per_m)


@dataclass(frozen=True)
class QuadraticAttractive(Potential):
    """Parabolic attraction ``P = gain / 2 * d^2`` (eq. 2.3, slope eq. 2.4; eq. 9.3).

    Parameters
    ----------
    gain_per_m2 : float
        ``eta_att`` in 1/m^2, positive.
    """

    gain_per_m2: float = 1.0

    def __post_init__(self) -> None:
        _check_gain("gain_per_m2", self.gain_per_m2)

    def value(self, distance_m: ArrayLike) -> NDArray[np.float64]:  # noqa: D102
        d = _distances(distance_m)
        return 0.5 * self.gain_per_m2 * d * d

    def slope(self, distance_m: ArrayLike) -> NDArray[np.float64]:  # noqa: D102
        return self.gain_per_m2 * _distances(distance_m)


@dataclass(frozen=True)
class ConicParabolicAttractive(Potential):
    """Parabolic near the goal, conic beyond ``switch_m``, continuous in value and slope.

    The thesis (end of 2.1.1) argues for combining the linear and the quadratic attraction but
    gives no formula; this is the usual one (Choset et al., *Principles of Robot Motion*, 4.1):
    ``P = gain/2 d^2`` for ``d <= switch_m``, else ``switch_m gain d - gain/2 switch_m^2``.

    Parameters
    ----------
    gain_per_m2 : float
        Gain of the parabolic part, in 1/m^2, positive.
    switch_m : float
        Distance where the parabola hands over to the cone, in metres, positive; the slope
        beyond it is ``gain_per_m2 * switch_m``.
    """

    gain_per_m2: float = 1.0
    switch_m: float = 1.0

    def __post_init__(self) -> None:
        _check_gain("gain_per_m2", self.gain_per_m2)
        _check_positive_distance("switch_m", self.switch_m, allow_inf=False)

    def value(self, distance_m: ArrayLike) -> NDArray[np.float64]:  # noqa: D102
        d = _distances(distance_m)
        s = self.switch_m
        return np.where(
            d <= s, 0.5 * self.gain_per_m2 * d * d, self.gain_per_m2 * s * (d - 0.5 * s)
        )

    def slope(self, distance_m: ArrayLike) -> NDArray[np.float64]:  # noqa: D102
        return self.gain_per_m2 * np.minimum(_distances(distance_m), self.switch_m)


@dataclass(frozen=True)
class HyperbolicRepulsive(Potential):
    """FIRAS repulsion ``P = gain/2 (1/d - 1/d0)^2`` for ``d <= d0``, else 0 (eq. 2.6, 2.7).

    Singular at ``d = 0``: value ``inf``, slope ``-inf``.

    Parameters
    ----------
    gain_m2 : float
        ``eta_rep`` in m^2 (the potential is dimensionless), positive.
    influence_m : float
        ``d0``, the distance beyond which the potential is zero, in metres; positive, may be
        ``inf`` (then ``P = gain / (2 d^2)``).
    """

    gain_m2: float = 1.0
    influence_m: float = 0.5

    def __post_init__(self) -> None:
        _check_gain("gain_m2", self.gain_m2)
        _check_positive_distance("influence_m", self.influence_m, allow_inf=True)

    def value(self, distance_m: ArrayLike) -> NDArray[np.float64]:  # noqa: D102
        d = _distances(distance_m)
        with np.errstate(divide="ignore"):
            inner = 1.0 / d - 1.0 / self.influence_m
        return np.where(d <= self.influence_m, 0.5 * self.gain_m2 * inner * inner, 0.0)

    def slope(self, distance_m: ArrayLike) -> NDArray[np.float64]:  # noqa: D102
        d = _distances(distance_m)
        d0 = self.influence_m
        with np.errstate(divide="ignore", invalid="ignore"):
            # eq. 2.7: eta (d - d0) / (d0 d^3), written so that d0 = inf works
            inner = -(1.0 / d - 1.0 / d0) / (d * d)
        return np.where(d <= d0, np.where(d > 0, self.gain_m2 * inner, -np.inf), 0.0)


@dataclass(frozen=True)
class QuadraticRepulsive(Potential):
    """Repulsion ``P = gain/2 (d - d0)^2`` for ``d <= d0``, else 0 (eq. 2.8, 2.9).

    Parameters
    ----------
    gain_per_m2 : float
        ``eta_rep`` in 1/m^2, positive.
    influence_m : float
        ``d0``, the distance beyond which the potential is zero, in metres; positive, finite.
    """

    gain_per_m2: float = 1.0
    influence_m: float = 0.5

    def __post_init__(self) -> None:
        _check_gain("gain_per_m2", self.gain_per_m2)
        _check_positive_distance("influence_m", self.influence_m, allow_inf=False)

    def value(self, distance_m: ArrayLike) -> NDArray[np.float64]:  # noqa: D102
        d = _distances(distance_m)
        gap = d - self.influence_m
        return np.where(gap <= 0, 0.5 * self.gain_per_m2 * gap * gap, 0.0)

    def slope(self, distance_m: ArrayLike) -> NDArray[np.float64]:  # noqa: D102
        gap = _distances(distance_m) - self.influence_m
        return np.where(gap <= 0, self.gain_per_m2 * gap, 0.0)


@dataclass(frozen=True)
class InverseDistance(Potential):
    """``P = gain / d`` without cut-off (eq. 2.10/2.12 with 1/8, eq. 9.2 with 1, 9.1 with -1).

    A positive gain repels, a negative gain attracts (eq. 9.1). Singular at ``d = 0``.

    Parameters
    ----------
    gain_m : float
        Gain in metres (the potential is dimensionless); finite, non-zero, either sign.
    """

    gain_m: float = 1.0

    def __post_init__(self) -> None:
        _check_gain("gain_m", self.gain_m, allow_negative=True)

    def value(self, distance_m: ArrayLike) -> NDArray[np.float64]:  # noqa: D102
        d = _distances(distance_m)
        with np.errstate(divide="ignore"):
            return np.asarray(self.gain_m / d, dtype=np.float64)

    def slope(self, distance_m: ArrayLike) -> NDArray[np.float64]:  # noqa: D102
        d = _distances(distance_m)
        with np.errstate(divide="ignore"):
            return np.asarray(-self.gain_m / (d * d), dtype=np.float64)


EQ_2_5 = LinearAttractive(gain_per_m=1.0 / 450.0)
"""Eq. 2.5: the attraction of the 20x20 example (fig. 2.2), distances in cells."""
EQ_2_11 = EQ_2_5
"""Eq. 2.11: the attraction of the 50x50 example maps (figs. 2.6-2.8), distances in cells."""
EQ_2_10 = InverseDistance(gain_m=1.0 / 8.0)
"""Eq. 2.10: the repulsion of the 20x20 example (fig. 2.4), distances in cells."""
EQ_2_12 = EQ_2_10
"""Eq. 2.12: the repulsion of the 50x50 example maps (figs. 2.6-2.8), distances in cells."""
EQ_9_1 = InverseDistance(gain_m=-1.0)
"""Eq. 9.1: the attraction of the blue contour in "contour and redye", distances in pixels."""
EQ_9_2 = InverseDistance(gain_m=1.0)
"""Eq. 9.2: the repulsion of the red contour in "contour and redye", distances in pixels."""
EQ_9_3_PER_PX = QuadraticAttractive(gain_per_m2=2.0 / 250.0)
"""Eq. 9.3: ``P = d^2 / 250 px`` of "redye center", distances in pixels (so gain 2/250)."""


class Turn(Enum):
    """Sense of the quarter turn of a vortex field (world frame, y up)."""

    CCW = 1
    """+90 deg, mathematically positive (the thesis's choice)."""
    CW = -1
    """-90 deg."""


def vortex(vectors: ArrayLike, turn: Turn = Turn.CCW) -> NDArray[np.float64]:
    """Rotate every vector by a quarter turn (the vortex fields of section 2.1.3, fig. 2.5).

    Parameters
    ----------
    vectors : (..., 2) array_like
        Vectors (vx, vy) in a right-handed frame with y up (the world frame).
    turn : Turn
        ``Turn.CCW`` rotates by +90 deg: ``(vx, vy) -> (-vy, vx)``; ``Turn.CW`` by -90 deg.

    Returns
    -------
    (..., 2) float64 array
        The rotated vectors; lengths are unchanged.
    """
    v = np.asarray(vectors, dtype=np.float64)
    if v.shape[-1:] != (2,):
        raise InputError(f"vectors must have shape (..., 2), got shape {v.shape}")
    if not isinstance(turn, Turn):
        raise InputError(f"turn must be Turn.CCW or Turn.CW, got {turn!r}")
    sign = float(turn.value)
    return np.stack([-sign * v[..., 1], sign * v[..., 0]], axis=-1)
