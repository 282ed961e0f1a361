"""A robot of a simulated scene: name and start pose."""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from auranav.errors import InputError

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


@dataclass(frozen=True)
class RobotSpec:
    """Name and start pose of one robot.

    Parameters
    ----------
    name : str
        Topic prefix ``/name/...``: a letter or ``_`` then letters, digits or ``_``.
    x_m, y_m : float
        Start position of the body centre in the map frame, metres.
    heading_rad : float
        Start heading, counter-clockwise from the map x axis, radians.
    """

    name: str
    x_m: float
    y_m: float
    heading_rad: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not _NAME.match(self.name):
            raise InputError(
                f"robot name must be a letter or _ followed by letters, digits or _, "
                f"got {self.name!r}"
            )
        for key in ("x_m", "y_m", "heading_rad"):
            if not np.isfinite(getattr(self, key)):
                raise InputError(
                    f"robot {self.name!r}: {key} must be finite, got {getattr(self, key)}"
                )
