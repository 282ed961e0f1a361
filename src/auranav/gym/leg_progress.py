"""Where a robot is along a leg: arc length and distance of its nearest centre-line point."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from auranav.errors import InputError
from auranav.fields.polyline import Polyline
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
        self._line = Polyline(line)
        self.length_m = self._line.length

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
        s_m, offset_m = self._line.locate(x_m, y_m)
        return LegStation(s_m, abs(offset_m), self.length_m)
