"""Where a robot is along a leg: arc length and distance of its nearest centre-line point."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from auranav.errors import InputError
from auranav.types import Points


@dataclass(frozen=True)
class LegStation:
    """A point's place along a leg.

    Parameters
    ----------
    s_m : float
        Arc length of the nearest centre-line point from the leg's start, metres.
    distance_m : float
        Distance from the point to the centre line, metres.
    length_m : float
        The leg's length, metres.
    """

    s_m: float
    distance_m: float
    length_m: float

    @property
    def fraction(self) -> float:
        """``s_m / length_m`` in [0, 1]."""
        return self.s_m / self.length_m if self.length_m > 0 else 0.0


class LegLine:
    """A leg's centre line, prepared for many nearest-point queries.

    Parameters
    ----------
    centre_m : (N, 2) float64 array
        Centre line in travel direction, world metres, N >= 2.
    """

    def __init__(self, centre_m: Points) -> None:
        line = np.asarray(centre_m, dtype=np.float64)
        if line.ndim != 2 or line.shape[0] < 2 or line.shape[1] != 2:
            raise InputError(f"a leg's centre line must be (N >= 2, 2), got shape {line.shape}")
        self._a = line[:-1]
        self._ab = np.diff(line, axis=0)
        self._ab2 = np.maximum(np.einsum("ij,ij->i", self._ab, self._ab), 1e-18)
        seg = np.sqrt(self._ab2)
        self._s0: NDArray[np.float64] = np.concatenate([[0.0], np.cumsum(seg)[:-1]])
        self._seg = seg
        self.length_m = float(seg.sum())

    def locate(self, x_m: float, y_m: float) -> LegStation:
        """Return the nearest centre-line point's arc length and the distance to it.

        Parameters
        ----------
        x_m, y_m : float
            World point, metres.

        Returns
        -------
        LegStation
        """
        ap = np.array([x_m, y_m]) - self._a
        t = np.clip(np.einsum("ij,ij->i", ap, self._ab) / self._ab2, 0.0, 1.0)
        off = ap - t[:, None] * self._ab
        d2 = np.einsum("ij,ij->i", off, off)
        i = int(np.argmin(d2))
        return LegStation(
            float(self._s0[i] + t[i] * self._seg[i]), float(np.sqrt(d2[i])), self.length_m
        )
