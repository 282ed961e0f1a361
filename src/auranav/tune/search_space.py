"""The gains ``auranav tune`` searches, as preset override paths with their ranges.

Each parameter is one field of one part of :class:`~auranav.schemas.config.SchemaConfig`
(the ``{part: {field: value}}`` of a preset file). The default space holds the gains that
shape path following under the HEADING drive law: the heading gain of move-robot, the pull of
stay-on-path, how far ahead move-to-target estimates the path's curvature, how strongly a
tracking fix corrects the odometry, move-robot's window and turn-rate limit, and how often
move-to-target looks up the along field. Speeds are not searched: they are
the task (``--speed``), not a gain.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from typing import Any

from auranav.errors import InputError
from auranav.schemas.config import SchemaConfig


@dataclass(frozen=True)
class TunedParameter:
    """One preset field searched over a range.

    Parameters
    ----------
    part : str
        Part of the schema config (``move_robot``, ``stay_on_path``, ...).
    field : str
        Field of that part; a float.
    low, high : float
        Search range (in the field's unit), low < high.
    log : bool
        Sample on a log scale (both ends > 0).
    """

    part: str
    field: str
    low: float
    high: float
    log: bool = False

    def __post_init__(self) -> None:
        if not (math.isfinite(self.low) and math.isfinite(self.high) and self.low < self.high):
            raise InputError(
                f"{self.name}: range must be finite with low < high, got {self.low}..{self.high}"
            )
        if self.log and self.low <= 0:
            raise InputError(f"{self.name}: a log range needs low > 0, got {self.low}")

    @property
    def name(self) -> str:
        """``part.field``: the parameter's name in the study."""
        return f"{self.part}.{self.field}"

    def check(self, config: SchemaConfig) -> float:
        """Return the field's value in ``config``; raise if it is not a float field.

        Parameters
        ----------
        config : SchemaConfig
            A preset.

        Returns
        -------
        float
        """
        part = getattr(config, self.part, None)
        names = (
            {f.name for f in fields(part)}
            if part is not None and hasattr(part, "__dataclass_fields__")
            else set()
        )
        if self.field not in names:
            raise InputError(f"unknown preset field {self.name!r}")
        value = getattr(part, self.field)
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise InputError(f"preset field {self.name!r} is not a number ({value!r})")
        return float(value)


DEFAULT_SPACE: tuple[TunedParameter, ...] = (
    TunedParameter("move_robot", "heading_gain_per_s", 1.0, 16.0, log=True),
    TunedParameter("stay_on_path", "gain_mps", 0.01, 0.25, log=True),
    TunedParameter("move_to_target", "lookahead_m", 0.005, 0.08, log=True),
    TunedParameter("perception", "fix_weight", 0.05, 1.0, log=True),
    TunedParameter("move_robot", "window_s", 0.02, 0.1),
    TunedParameter("move_robot", "max_turn_radps", 2.0, 8.0),
    TunedParameter("move_to_target", "period_s", 0.01, 0.04),
)
"""The gains searched by default (ranges around the ``default`` preset's values)."""


def parse_parameter(text: str) -> TunedParameter:
    """Parse ``part.field=LOW:HIGH`` or ``part.field=LOW:HIGH:log`` (a ``--param`` option).

    Parameters
    ----------
    text : str
        The option's value.

    Returns
    -------
    TunedParameter
    """
    name, sep, rng = text.partition("=")
    part, dot, field = name.strip().partition(".")
    pieces = rng.split(":")
    if (
        not sep
        or not dot
        or len(pieces) not in (2, 3)
        or (len(pieces) == 3 and pieces[2].strip() != "log")
    ):
        raise InputError(
            f"parameter {text!r}: expected part.field=LOW:HIGH or part.field=LOW:HIGH:log"
        )
    try:
        low, high = float(pieces[0]), float(pieces[1])
    except ValueError:
        raise InputError(f"parameter {text!r}: LOW and HIGH must be numbers") from None
    return TunedParameter(part, field.strip(), low, high, log=len(pieces) == 3)


def overrides_of(
    values: Mapping[str, float], base: Mapping[str, Mapping[str, Any]] | None = None
) -> dict[str, dict[str, Any]]:
    """Return ``{part: {field: value}}`` of study parameters ``part.field -> value``.

    Parameters
    ----------
    values : mapping
        Parameter name (``part.field``) to value.
    base : mapping or None
        Overrides to start from (the task's fixed ones, e.g. the speed); ``values`` win.

    Returns
    -------
    dict
    """
    out: dict[str, dict[str, Any]] = {p: dict(v) for p, v in (base or {}).items()}
    for name, value in values.items():
        part, _, field = name.partition(".")
        out.setdefault(part, {})[field] = float(value)
    return out


def check_space(space: Sequence[TunedParameter], config: SchemaConfig) -> dict[str, float]:
    """Check every parameter against a preset; return the preset's values by name.

    Parameters
    ----------
    space : sequence of TunedParameter
        The parameters, unique names.
    config : SchemaConfig
        The preset the study starts from.

    Returns
    -------
    dict
        ``part.field`` -> the preset's value, clipped into the range (the first trial).
    """
    names = [p.name for p in space]
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:
        raise InputError(f"parameters searched twice: {', '.join(repeated)}")
    if not space:
        raise InputError("nothing to search: the parameter space is empty")
    return {p.name: min(max(p.check(config), p.low), p.high) for p in space}
