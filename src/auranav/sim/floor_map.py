"""What the simulator needs of a world: a floor image in a grid frame and tag positions.

A ``auranav.world.World`` (``image``, ``frame``, ``tags``) fits these protocols as it is; tests
build a :class:`FloorMap` and :class:`TagPosition` values from small synthetic drawings.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from auranav.errors import InputError
from auranav.fields.grid_frame import GridFrame


class FloorLike(Protocol):
    """A gray floor image placed in the world: 0 black .. 255 white, row 0 at the top."""

    @property
    def image(self) -> NDArray[np.uint8]:
        """(H, W) uint8 gray image."""
        ...

    @property
    def frame(self) -> GridFrame:
        """Placement of the image in the map frame."""
        ...


class TagLike(Protocol):
    """An RFID tag on the floor."""

    @property
    def id(self) -> int:
        """Tag id as read by the RFID reader."""
        ...

    @property
    def x_m(self) -> float:
        """Position x of the tag centre in the map frame, in metres."""
        ...

    @property
    def y_m(self) -> float:
        """Position y of the tag centre in the map frame, in metres."""
        ...


@dataclass(frozen=True)
class FloorMap:
    """A gray floor image and its grid frame (validated).

    Parameters
    ----------
    image : (H, W) uint8 array
        0 black .. 255 white; row 0 is the top edge of the map.
    frame : GridFrame
        Must have the image's shape.
    """

    image: NDArray[np.uint8]
    frame: GridFrame

    def __post_init__(self) -> None:
        check_floor(self)


@dataclass(frozen=True)
class TagPosition:
    """An RFID tag: id and centre in the map frame (metres)."""

    id: int
    x_m: float
    y_m: float


def check_floor(floor: FloorLike) -> None:
    """Raise ``InputError`` unless ``floor.image`` is a 2-D uint8 image matching ``floor.frame``.

    Parameters
    ----------
    floor : FloorLike
        The floor to check.
    """
    image = floor.image
    if not isinstance(image, np.ndarray) or image.ndim != 2 or image.dtype != np.uint8:
        shape = getattr(image, "shape", None)
        dtype = getattr(image, "dtype", type(image).__name__)
        raise InputError(f"floor image must be a 2-D uint8 gray array, got shape {shape} {dtype}")
    if image.shape != floor.frame.shape:
        raise InputError(
            f"floor image shape {image.shape} does not match its frame {floor.frame.shape}"
        )


def tag_arrays(tags: Sequence[TagLike]) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """Return tag ids (T,) int64 and centres (T, 2) float64 metres, validated.

    Parameters
    ----------
    tags : sequence of TagLike
        Ids must be unique, positions finite.

    Returns
    -------
    ids, xy : arrays
    """
    ids = np.array([int(t.id) for t in tags], dtype=np.int64)
    xy = np.array([[float(t.x_m), float(t.y_m)] for t in tags], dtype=np.float64).reshape(-1, 2)
    if len(np.unique(ids)) != len(ids):
        repeated = sorted({int(i) for i in ids if (ids == i).sum() > 1})
        raise InputError(f"tag ids must be unique, repeated: {repeated}")
    if not np.all(np.isfinite(xy)):
        raise InputError("tag positions must be finite numbers of metres")
    return ids, xy
