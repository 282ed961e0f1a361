"""Render an SVG drawing of a track to a map image (``map: {svg: track.svg, resolution: R}``).

The renderer is resvg (PyPI ``resvg-py``): a complete, well-kept SVG renderer (Inkscape paths,
strokes, arcs, transforms, clip paths) shipped as a self-contained wheel, with no system
library to install (cairosvg needs the Cairo C library). Text in ``flowRoot`` elements
(Inkscape's flowed text, not SVG 1.1) is skipped by the renderer, so labels drawn that way
vanish from the map.

How SVG units become metres
---------------------------
- With ``scale`` (metres per SVG user unit): the drawing's size is its ``viewBox`` (or its
  ``width`` / ``height`` in user units) times ``scale``. Use it when the document's own size
  is not the floor's (the AAL's SVG is 2000 x 2000 px for a 5 m x 5 m floor: ``scale: 0.0025``).
- Without it: the document's ``width`` and ``height`` with their CSS units (``mm``, ``cm``,
  ``in``, ``pt``, ``pc``, ``px`` = 1/96 in, no unit = px), as Inkscape writes them.

The map then has ``round(size / resolution)`` pixels per side; the drawing's lower-left corner
sits at the map origin.
"""

from __future__ import annotations

import io
import re
from pathlib import Path

import numpy as np

from auranav.errors import InputError
from auranav.types import Image

_UNITS_M = {
    "": 0.0254 / 96,
    "px": 0.0254 / 96,
    "in": 0.0254,
    "mm": 0.001,
    "cm": 0.01,
    "m": 1.0,
    "pt": 0.0254 / 72,
    "pc": 0.0254 / 6,
}
MAX_PIXELS = 64_000_000


def _root_attributes(text: str, where: str) -> dict[str, str]:
    match = re.search(r"<svg\b([^>]*)>", text)
    if match is None:
        raise InputError(f"{where}: no <svg> element (not an SVG file)")
    return dict(re.findall(r'([A-Za-z_:][-\w:.]*)\s*=\s*"([^"]*)"', match.group(1)))


def svg_size_m(text: str, *, scale_m: float | None, where: str) -> tuple[float, float]:
    """Return the (width, height) in metres of an SVG document (see the module docstring).

    Parameters
    ----------
    text : str
        The SVG markup.
    scale_m : float or None
        Metres per user unit, or None to use the document's own units.
    where : str
        Name for error messages (the file).
    """
    attrs = _root_attributes(text, where)
    if scale_m is not None:
        box = attrs.get("viewBox")
        if box:
            values = [float(v) for v in re.split(r"[\s,]+", box.strip())]
            if len(values) != 4:
                raise InputError(f"{where}: viewBox must be four numbers, got {box!r}")
            return values[2] * scale_m, values[3] * scale_m
        sizes = []
        for name in ("width", "height"):
            value = re.fullmatch(r"\s*([0-9.eE+-]+)\s*(px)?\s*", attrs.get(name, ""))
            if value is None:
                raise InputError(f"{where}: needs a viewBox or {name} in user units for a scale")
            sizes.append(float(value.group(1)) * scale_m)
        return sizes[0], sizes[1]
    out = []
    for name in ("width", "height"):
        raw = attrs.get(name)
        value = re.fullmatch(r"\s*([0-9.eE+-]+)\s*([a-z]*)\s*", raw or "")
        if value is None or value.group(2) not in _UNITS_M:
            raise InputError(
                f"{where}: the document's {name} is {raw!r}, not a length in mm, cm, in, pt, pc "
                "or px: give map.scale (metres per SVG user unit)"
            )
        out.append(float(value.group(1)) * _UNITS_M[value.group(2)])
    return out[0], out[1]


def read_svg_map(path: Path, resolution_m: float, *, scale_m: float | None = None) -> Image:
    """Render an SVG track drawing to a gray map at ``resolution_m`` metres per pixel.

    Parameters
    ----------
    path : Path
        The SVG file.
    resolution_m : float
        Metres per pixel of the map.
    scale_m : float, optional
        Metres per SVG user unit (default: the document's own units).

    Returns
    -------
    (H, W) uint8 array
        0 black (line) to 255 white, row 0 at the top.
    """
    from PIL import Image as PILImage

    if not path.is_file():
        raise InputError(f"map svg {path} does not exist")
    if scale_m is not None and not scale_m > 0:
        raise InputError(f"{path}: map scale must be positive metres per user unit, got {scale_m}")
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(f"map svg {path} cannot be read: {error}") from None
    width_m, height_m = svg_size_m(text, scale_m=scale_m, where=str(path))
    width, height = round(width_m / resolution_m), round(height_m / resolution_m)
    if width < 1 or height < 1 or width * height > MAX_PIXELS:
        raise InputError(
            f"{path}: a {width_m:g} m x {height_m:g} m drawing at {resolution_m} m/px gives a "
            f"{width}x{height} px map (expected 1 px to 64 Mpx)"
        )
    try:
        import resvg_py
    except ImportError:  # pragma: no cover - a runtime dependency
        raise InputError("SVG maps need the resvg-py package (pip install resvg-py)") from None
    try:
        png = resvg_py.svg_to_bytes(
            svg_path=str(path),
            width=width,
            height=height,
            background="#ffffff",
            skip_system_fonts=True,
            dpi=96.0,  # CSS: 96 px per inch (0, the default here, makes mm and in 0 px)
        )
    except ValueError as error:
        raise InputError(f"{path}: the SVG cannot be rendered ({error})") from None
    with PILImage.open(io.BytesIO(bytes(png))) as img:
        gray = img.convert("L")
        if gray.size != (width, height):
            gray = gray.resize((width, height))
        return np.asarray(gray, dtype=np.uint8).copy()
