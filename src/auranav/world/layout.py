"""Vector descriptions of track layouts: lines, arcs and crossbars in metres.

A layout is the drawing of a line network as geometry rather than pixels, so it can be rendered
to a map at any resolution (:mod:`auranav.world.render`). In a world file it is the ``layout``
mapping::

    layout:
      size: [5.0, 5.0]          # width, height of the map in metres
      line_width: 0.02          # stroke width in metres
      elements:
        - rounded_rectangle: {min: [0.55, 1.96], max: [4.45, 3.04], corner_radius: 0.26}
        - line: {from: [1.2, 1.2], to: [1.2, 1.8]}
        - arc: {centre: [1.0, 1.8], radius: 0.19, start_deg: 270, end_deg: 360}
        - arc: {centre: [2.9, 1.6], radius: [0.27, 0.18], start_deg: 180, end_deg: 270}
        - crossbar: {centre: [1.2, 1.2], length: 0.15, angle_deg: 0}

Angles are in degrees in the world frame (x right, y up); an arc runs counter-clockwise from
``start_deg`` to ``end_deg`` (``end_deg`` may exceed 360); a two-element radius ``[rx, ry]`` makes
an axis-aligned elliptical arc. A crossbar is a bar of ``length`` across a line, centred at
``centre``, at ``angle_deg`` (the direction of the bar itself); its ends are square.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from auranav.errors import InputError
from auranav.types import Points


@dataclass(frozen=True)
class Line:
    """A straight stroke from ``start_m`` to ``end_m`` (world (x, y), metres)."""

    start_m: tuple[float, float]
    end_m: tuple[float, float]

    def sample(self, step_m: float) -> Points:
        """Return (N, 2) points along the stroke, at most ``step_m`` apart, ends included."""
        a = np.asarray(self.start_m, dtype=np.float64)
        b = np.asarray(self.end_m, dtype=np.float64)
        n = max(2, math.ceil(float(np.linalg.norm(b - a)) / step_m) + 1)
        t = np.linspace(0.0, 1.0, n)[:, None]
        return a + t * (b - a)


@dataclass(frozen=True)
class Arc:
    """A circular or axis-aligned elliptical arc, counter-clockwise from start to end angle.

    Parameters
    ----------
    centre_m : tuple of float
        Centre (x, y) in metres.
    radius_m : tuple of float
        Radii (rx, ry) in metres (equal for a circle).
    start_deg, end_deg : float
        Parameter angles in degrees; ``end_deg > start_deg``.
    """

    centre_m: tuple[float, float]
    radius_m: tuple[float, float]
    start_deg: float
    end_deg: float

    def sample(self, step_m: float) -> Points:
        """Return (N, 2) points along the arc, at most about ``step_m`` apart, ends included."""
        span = math.radians(self.end_deg - self.start_deg)
        n = max(2, math.ceil(span * max(self.radius_m) / step_m) + 1)
        t = np.linspace(math.radians(self.start_deg), math.radians(self.end_deg), n)
        x = self.centre_m[0] + self.radius_m[0] * np.cos(t)
        y = self.centre_m[1] + self.radius_m[1] * np.sin(t)
        return np.stack([x, y], axis=1)


@dataclass(frozen=True)
class RoundedRectangle:
    """A closed rectangle with circular corners; the stroke runs on the given outline."""

    min_m: tuple[float, float]
    max_m: tuple[float, float]
    corner_radius_m: float

    def sample(self, step_m: float) -> Points:
        """Return (N, 2) points around the outline, counter-clockwise, closed (first == last)."""
        (x0, y0), (x1, y1), r = self.min_m, self.max_m, self.corner_radius_m
        pieces: list[Line | Arc] = [
            Line((x0 + r, y0), (x1 - r, y0)),
            Arc((x1 - r, y0 + r), (r, r), 270.0, 360.0),
            Line((x1, y0 + r), (x1, y1 - r)),
            Arc((x1 - r, y1 - r), (r, r), 0.0, 90.0),
            Line((x1 - r, y1), (x0 + r, y1)),
            Arc((x0 + r, y1 - r), (r, r), 90.0, 180.0),
            Line((x0, y1 - r), (x0, y0 + r)),
            Arc((x0 + r, y0 + r), (r, r), 180.0, 270.0),
        ]
        points = [p.sample(step_m) for p in pieces if not _degenerate(p)]
        out = np.concatenate([p[:-1] for p in points] + [points[0][:1]])
        return out


@dataclass(frozen=True)
class Crossbar:
    """A station marker: a bar of ``length_m`` centred at ``centre_m`` at ``angle_deg``."""

    centre_m: tuple[float, float]
    length_m: float
    angle_deg: float

    def sample(self, step_m: float, *, line_width_m: float = 0.0) -> Points:
        """Return (N, 2) points of the bar's centre line, shortened so round caps end square.

        Parameters
        ----------
        step_m : float
            Largest spacing of the points, in metres.
        line_width_m : float
            Stroke width; the centre line is shortened by half of it at each end, so a stroke
            with round caps reaches exactly ``length_m``.
        """
        half = max(self.length_m / 2 - line_width_m / 2, 0.0)
        u = np.array(
            [math.cos(math.radians(self.angle_deg)), math.sin(math.radians(self.angle_deg))]
        )
        c = np.asarray(self.centre_m, dtype=np.float64)
        a, b = c - half * u, c + half * u
        return Line((float(a[0]), float(a[1])), (float(b[0]), float(b[1]))).sample(step_m)


Element = Line | Arc | RoundedRectangle | Crossbar


def _degenerate(piece: Line | Arc) -> bool:
    if isinstance(piece, Line):
        return bool(np.allclose(piece.start_m, piece.end_m))
    return max(piece.radius_m) <= 0.0


@dataclass(frozen=True)
class Layout:
    """A vector description of a line network.

    Parameters
    ----------
    size_m : tuple of float
        (width, height) of the map in metres; the drawing's lower-left corner is (0, 0).
    line_width_m : float
        Stroke width of every element, in metres.
    elements : tuple of Element
        The strokes.
    """

    size_m: tuple[float, float]
    line_width_m: float
    elements: tuple[Element, ...]

    def polylines(self, step_m: float) -> list[Points]:
        """Return the centre line of every element as (N, 2) points at most ``step_m`` apart.

        Parameters
        ----------
        step_m : float
            Largest spacing of the points, in metres.

        Returns
        -------
        list of (N, 2) float64 arrays
            World (x, y) in metres, one array per element, in the order of ``elements``.
        """
        out: list[Points] = []
        for element in self.elements:
            if isinstance(element, Crossbar):
                out.append(element.sample(step_m, line_width_m=self.line_width_m))
            else:
                out.append(element.sample(step_m))
        return out


def _pair(value: Any, what: str) -> tuple[float, float]:
    if (
        not isinstance(value, Sequence)
        or isinstance(value, str)
        or len(value) != 2
        or not all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)
    ):
        raise InputError(f"{what} must be two numbers [x, y] in metres, got {value!r}")
    pair = (float(value[0]), float(value[1]))
    if not all(math.isfinite(v) for v in pair):
        raise InputError(f"{what} must be finite, got {value!r}")
    return pair


def _number(value: Any, what: str, *, positive: bool = False) -> float:
    if not isinstance(value, int | float) or isinstance(value, bool) or not math.isfinite(value):
        raise InputError(f"{what} must be a finite number, got {value!r}")
    if positive and value <= 0:
        raise InputError(f"{what} must be positive, got {value!r}")
    return float(value)


def _keys(spec: Mapping[str, Any], required: set[str], optional: set[str], what: str) -> None:
    missing = required - spec.keys()
    extra = spec.keys() - required - optional
    if missing:
        raise InputError(f"{what} needs {', '.join(sorted(missing))}; got {dict(spec)!r}")
    if extra:
        raise InputError(f"{what} has unknown key(s) {', '.join(sorted(extra))}")


def _element(item: Any, index: int) -> Element:
    where = f"layout element {index}"
    if not isinstance(item, Mapping) or len(item) != 1:
        raise InputError(
            f"{where} must be a mapping with one key (line, arc, rounded_rectangle, crossbar), "
            f"got {item!r}"
        )
    ((kind, spec),) = item.items()
    if not isinstance(spec, Mapping):
        raise InputError(f"{where} ({kind}) must map to a mapping of its parameters, got {spec!r}")
    where = f"{where} ({kind})"
    if kind == "line":
        _keys(spec, {"from", "to"}, set(), where)
        return Line(_pair(spec["from"], f"{where} from"), _pair(spec["to"], f"{where} to"))
    if kind == "arc":
        _keys(spec, {"centre", "radius", "start_deg", "end_deg"}, set(), where)
        radius = spec["radius"]
        if isinstance(radius, Sequence) and not isinstance(radius, str):
            rx, ry = _pair(radius, f"{where} radius")
        else:
            rx = ry = _number(radius, f"{where} radius")
        if rx <= 0 or ry <= 0:
            raise InputError(f"{where} radius must be positive, got {radius!r}")
        start = _number(spec["start_deg"], f"{where} start_deg")
        end = _number(spec["end_deg"], f"{where} end_deg")
        if not start < end <= start + 360.0:
            raise InputError(
                f"{where} needs start_deg < end_deg <= start_deg + 360 (counter-clockwise), "
                f"got {start} and {end}"
            )
        return Arc(_pair(spec["centre"], f"{where} centre"), (rx, ry), start, end)
    if kind == "rounded_rectangle":
        _keys(spec, {"min", "max", "corner_radius"}, set(), where)
        lo, hi = _pair(spec["min"], f"{where} min"), _pair(spec["max"], f"{where} max")
        r = _number(spec["corner_radius"], f"{where} corner_radius")
        if not (hi[0] > lo[0] and hi[1] > lo[1]):
            raise InputError(f"{where} needs max > min in x and y, got {lo} and {hi}")
        if not 0 <= r <= min(hi[0] - lo[0], hi[1] - lo[1]) / 2:
            raise InputError(
                f"{where} corner_radius must be in [0, half the shorter side], got {r}"
            )
        return RoundedRectangle(lo, hi, r)
    if kind == "crossbar":
        _keys(spec, {"centre", "length"}, {"angle_deg"}, where)
        return Crossbar(
            _pair(spec["centre"], f"{where} centre"),
            _number(spec["length"], f"{where} length", positive=True),
            _number(spec.get("angle_deg", 0.0), f"{where} angle_deg"),
        )
    raise InputError(
        f"{where}: unknown element {kind!r} (expected line, arc, rounded_rectangle or crossbar)"
    )


def parse_layout(spec: Any, *, source: str = "layout") -> Layout:
    """Return the :class:`Layout` described by the ``layout`` mapping of a world file.

    Parameters
    ----------
    spec : mapping
        ``{size: [w, h], line_width: m, elements: [...]}`` as read from YAML.
    source : str
        Name used in error messages (the file).

    Returns
    -------
    Layout

    Raises
    ------
    InputError
        Naming the offending key or element.
    """
    if not isinstance(spec, Mapping):
        raise InputError(f"{source}: layout must be a mapping, got {spec!r}")
    try:
        _keys(spec, {"size", "line_width", "elements"}, set(), "layout")
        size = _pair(spec["size"], "layout size")
        if size[0] <= 0 or size[1] <= 0:
            raise InputError(f"layout size must be positive, got {size}")
        width = _number(spec["line_width"], "layout line_width", positive=True)
        items = spec["elements"]
        if not isinstance(items, Sequence) or isinstance(items, str) or not items:
            raise InputError("layout elements must be a non-empty list")
        elements = tuple(_element(item, i) for i, item in enumerate(items))
    except InputError as error:
        raise InputError(f"{source}: {error}") from None
    return Layout(size, width, elements)
