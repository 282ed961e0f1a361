"""Static obstacles of a simulated scene: boxes and cylinders, stored as arrays for the model."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from auranav.errors import InputError


def _check_finite(owner: str, **values: float) -> None:
    for key, value in values.items():
        if not np.isfinite(value):
            raise InputError(f"{owner}: {key} must be a finite number, got {value}")


@dataclass(frozen=True)
class BoxObstacle:
    """A box standing on the floor.

    Parameters
    ----------
    name : str
        Name used in collision events.
    x_m, y_m : float
        Centre in the map frame, in metres.
    length_m, width_m : float
        Extent along the box's own x and y axes, in metres (positive).
    yaw_rad : float
        Rotation of the box's x axis from the map x axis, counter-clockwise, in radians.
    """

    name: str
    x_m: float
    y_m: float
    length_m: float
    width_m: float
    yaw_rad: float = 0.0

    def __post_init__(self) -> None:
        owner = f"box obstacle {self.name!r}"
        _check_finite(owner, x_m=self.x_m, y_m=self.y_m, yaw_rad=self.yaw_rad)
        if not (self.length_m > 0 and self.width_m > 0):
            raise InputError(
                f"{owner}: length_m and width_m must be positive, "
                f"got {self.length_m}, {self.width_m}"
            )


@dataclass(frozen=True)
class CylinderObstacle:
    """A cylinder standing on the floor.

    Parameters
    ----------
    name : str
        Name used in collision events.
    x_m, y_m : float
        Centre in the map frame, in metres.
    radius_m : float
        Radius, in metres (positive).
    """

    name: str
    x_m: float
    y_m: float
    radius_m: float

    def __post_init__(self) -> None:
        owner = f"cylinder obstacle {self.name!r}"
        _check_finite(owner, x_m=self.x_m, y_m=self.y_m)
        if not self.radius_m > 0:
            raise InputError(f"{owner}: radius_m must be positive, got {self.radius_m}")


Obstacle = BoxObstacle | CylinderObstacle


@dataclass(frozen=True)
class ObstacleArrays:
    """The obstacles of a scene as arrays, split by shape.

    Attributes
    ----------
    cylinder_names, box_names : tuple of str
    cylinder_xy : (C, 2) float64, centres in metres
    cylinder_radius : (C,) float64, metres
    box_xy : (B, 2) float64, centres in metres
    box_half : (B, 2) float64, half extents along the box axes, metres
    box_cos, box_sin : (B,) float64, cosine and sine of the box yaw
    """

    cylinder_names: tuple[str, ...]
    cylinder_xy: NDArray[np.float64]
    cylinder_radius: NDArray[np.float64]
    box_names: tuple[str, ...]
    box_xy: NDArray[np.float64]
    box_half: NDArray[np.float64]
    box_cos: NDArray[np.float64]
    box_sin: NDArray[np.float64]

    @property
    def box_bounding_radius(self) -> NDArray[np.float64]:
        """Radius of the circle around each box centre that holds the box, (B,) metres."""
        return np.hypot(self.box_half[:, 0], self.box_half[:, 1])

    @classmethod
    def build(cls, obstacles: tuple[Obstacle, ...] | list[Obstacle]) -> ObstacleArrays:
        """Return the arrays of a list of obstacles.

        Parameters
        ----------
        obstacles : sequence of BoxObstacle or CylinderObstacle
            Names must be unique.

        Returns
        -------
        ObstacleArrays
        """
        names = [o.name for o in obstacles]
        duplicates = sorted({n for n in names if names.count(n) > 1})
        if duplicates:
            raise InputError(f"obstacle names must be unique, repeated: {', '.join(duplicates)}")
        cylinders = [o for o in obstacles if isinstance(o, CylinderObstacle)]
        boxes = [o for o in obstacles if isinstance(o, BoxObstacle)]
        return cls(
            cylinder_names=tuple(c.name for c in cylinders),
            cylinder_xy=np.array([[c.x_m, c.y_m] for c in cylinders], dtype=np.float64).reshape(
                -1, 2
            ),
            cylinder_radius=np.array([c.radius_m for c in cylinders], dtype=np.float64),
            box_names=tuple(b.name for b in boxes),
            box_xy=np.array([[b.x_m, b.y_m] for b in boxes], dtype=np.float64).reshape(-1, 2),
            box_half=np.array(
                [[b.length_m / 2, b.width_m / 2] for b in boxes], dtype=np.float64
            ).reshape(-1, 2),
            box_cos=np.cos(np.array([b.yaw_rad for b in boxes], dtype=np.float64)),
            box_sin=np.sin(np.array([b.yaw_rad for b in boxes], dtype=np.float64)),
        )
