"""Leg keys: the frozen identity of a leg's fields, with a stable string form for the bus.

A key names everything the fields of a leg depend on: the world's content hash (so an edited
map never gets stale fields), the leg's node path in the route graph with the arclengths where
the leg starts and ends on it (overlaps included), the band half-width and the field
parameters. ``str(key)`` is stable across runs and processes; :meth:`LegKey.parse` reads it back.
"""

from __future__ import annotations

import hashlib
import math
import re
from dataclasses import dataclass, field
from typing import Literal

from auranav.errors import InputError

_VERSION = "leg/1"


@dataclass(frozen=True)
class LegFieldParams:
    """Parameters of the two fields of a leg.

    Parameters
    ----------
    along_length : float
        Length of the along-path vectors (the thesis's direction length, 2.5).
    toward_length : float
        Clamp length of the toward-path vectors (3.75 as in the thesis).
    toward_profile : {"linear", "constant"}
        Toward-field profile: linear in the distance to the centre line, or constant (thesis).
    margin_px : int
        Cells kept around each field's band when it is cropped.
    """

    along_length: float = 2.5
    toward_length: float = 3.75
    toward_profile: Literal["linear", "constant"] = "linear"
    margin_px: int = 2

    def __post_init__(self) -> None:
        for name in ("along_length", "toward_length"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise InputError(f"{name} must be a positive number, got {value!r}")
        if self.toward_profile not in ("linear", "constant"):
            raise InputError(
                f"toward_profile must be 'linear' or 'constant', got {self.toward_profile!r}"
            )
        if not isinstance(self.margin_px, int) or self.margin_px < 0:
            raise InputError(f"margin_px must be a non-negative integer, got {self.margin_px!r}")


def _mm(value: float) -> float:
    return round(float(value), 4)


@dataclass(frozen=True)
class LegKey:
    """The identity of a leg's fields.

    Parameters
    ----------
    world_hash : str
        :attr:`World.content_hash` of the world (hex).
    path : tuple of str
        Route-graph nodes the leg runs over, in travel order (whole edges).
    start_m, end_m : float
        Arclengths along the path's polyline where the leg begins and ends (rounded to 0.1 mm).
    band_m : float
        Half-width of the leg's tolerance band, metres.
    fields : LegFieldParams
        Field parameters.
    """

    world_hash: str
    path: tuple[str, ...]
    start_m: float
    end_m: float
    band_m: float
    fields: LegFieldParams = field(default_factory=LegFieldParams)

    def __post_init__(self) -> None:
        if not re.fullmatch(r"[0-9a-f]{16,64}", self.world_hash):
            raise InputError(f"world_hash must be hex, got {self.world_hash!r}")
        if len(self.path) < 2 or not all(re.fullmatch(r"[a-z][0-9]+", n) for n in self.path):
            raise InputError(f"a leg path needs two or more node names, got {self.path!r}")
        object.__setattr__(self, "path", tuple(self.path))
        object.__setattr__(self, "start_m", _mm(self.start_m))
        object.__setattr__(self, "end_m", _mm(self.end_m))
        object.__setattr__(self, "band_m", _mm(self.band_m))
        if not 0 <= self.start_m < self.end_m:
            raise InputError(f"a leg needs 0 <= start_m < end_m, got {self.start_m}, {self.end_m}")
        if not self.band_m > 0:
            raise InputError(f"band_m must be positive, got {self.band_m}")

    def __str__(self) -> str:
        f = self.fields
        return (
            f"{_VERSION} world={self.world_hash} path={'>'.join(self.path)} "
            f"at={self.start_m:.4f}:{self.end_m:.4f} band={self.band_m:.4f} "
            f"along={f.along_length!r} toward={f.toward_length!r} profile={f.toward_profile} "
            f"margin={f.margin_px}"
        )

    @property
    def digest(self) -> str:
        """First 24 hex digits of the SHA-256 of ``str(self)`` (file names, short ids)."""
        return hashlib.sha256(str(self).encode()).hexdigest()[:24]

    @classmethod
    def parse(cls, text: str) -> LegKey:
        """Read a key back from its string form.

        Parameters
        ----------
        text : str
            ``str(key)`` of some key.

        Returns
        -------
        LegKey
        """
        pattern = (
            rf"{re.escape(_VERSION)} world=(?P<world>[0-9a-f]+) path=(?P<path>[a-z0-9>]+) "
            r"at=(?P<s0>[0-9.]+):(?P<s1>[0-9.]+) band=(?P<band>[0-9.]+) "
            r"along=(?P<along>[0-9.e+-]+) "
            r"toward=(?P<toward>[0-9.e+-]+) profile=(?P<profile>linear|constant) "
            r"margin=(?P<margin>[0-9]+)"
        )
        m = re.fullmatch(pattern, text.strip())
        if m is None:
            raise InputError(f"not a leg key: {text!r}")
        return cls(
            world_hash=m["world"],
            path=tuple(m["path"].split(">")),
            start_m=float(m["s0"]),
            end_m=float(m["s1"]),
            band_m=float(m["band"]),
            fields=LegFieldParams(
                along_length=float(m["along"]),
                toward_length=float(m["toward"]),
                toward_profile=m["profile"],  # type: ignore[arg-type]
                margin_px=int(m["margin"]),
            ),
        )
