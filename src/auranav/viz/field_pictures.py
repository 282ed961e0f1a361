"""Pictures of vector fields: HSV panels like the thesis's figures, and quiver plots (PNG).

Matplotlib runs on its Agg backend (no window, works headless). Every file is written to a
temporary name in the target folder and renamed, so a failure never leaves a partial file.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from auranav.errors import InputError
from auranav.fields.hsv import colour_wheel, field_to_rgb
from auranav.fields.vector_field import VectorField
from auranav.files import atomic_write


def _extent(field: VectorField) -> tuple[float, float, float, float]:
    x0, y0 = field.frame.origin_m
    w, h = field.frame.size_m
    return (x0, x0 + w, y0, y0 + h)


def write_field_panels(
    target: str | os.PathLike[str],
    fields: Sequence[tuple[str, VectorField]],
    *,
    title: str | None = None,
    dpi: int = 100,
) -> Path:
    """Write HSV pictures of fields side by side (hue = direction, value = length) to a PNG.

    Parameters
    ----------
    target : str or path-like
        PNG file to write.
    fields : sequence of (str, VectorField)
        Panel titles and fields, left to right.
    title : str, optional
        Title over the panels.
    dpi : int
        Resolution of the PNG.

    Returns
    -------
    Path
        ``target``.
    """
    if not fields:
        raise InputError("no field to draw")
    from matplotlib.figure import Figure

    n = len(fields)
    fig = Figure(figsize=(4.2 * n + 1.4, 4.4), dpi=dpi)
    grid = fig.add_gridspec(1, n + 1, width_ratios=[4.0] * n + [1.0])
    for k, (name, field) in enumerate(fields):
        ax = fig.add_subplot(grid[0, k])
        ax.imshow(
            field_to_rgb(field.vectors, field.mask), extent=_extent(field), interpolation="nearest"
        )
        ax.set_title(name)
        ax.set_xlabel("x [m]")
        if k == 0:
            ax.set_ylabel("y [m]")
    legend = fig.add_subplot(grid[0, n])
    legend.imshow(colour_wheel(129), extent=(-1, 1, -1, 1))
    legend.set_title("direction", fontsize=9)
    legend.set_xticks([-1, 0, 1], ["180°", "", "0°"])
    legend.set_yticks([-1, 0, 1], ["270°", "", "90°"])
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return atomic_write(target, lambda tmp: fig.savefig(tmp, format="png"))


def write_quiver(
    target: str | os.PathLike[str],
    field: VectorField,
    *,
    arrows: int = 32,
    title: str | None = None,
    dpi: int = 100,
) -> Path:
    """Write a quiver plot of a field (arrows on a regular grid of world points) to a PNG.

    Parameters
    ----------
    target : str or path-like
        PNG file to write.
    field : VectorField
        The field; arrows are drawn only inside its mask.
    arrows : int
        Arrows across the longer side of the grid.
    title : str, optional
        Title of the plot.
    dpi : int
        Resolution of the PNG.

    Returns
    -------
    Path
        ``target``.
    """
    if arrows < 2:
        raise InputError(f"arrows must be at least 2, got {arrows}")
    from matplotlib.figure import Figure

    x0, x1, y0, y1 = _extent(field)
    step = max(x1 - x0, y1 - y0) / arrows
    xs = np.arange(x0 + step / 2, x1, step)
    ys = np.arange(y0 + step / 2, y1, step)
    gx, gy = np.meshgrid(xs, ys)
    pts = np.stack([gx.ravel(), gy.ravel()], axis=1)
    v = field.at(pts)
    on = field.contains(pts) & (np.hypot(v[:, 0], v[:, 1]) > 0)
    fig = Figure(figsize=(6, 6 * (y1 - y0) / max(x1 - x0, 1e-9) + 0.6), dpi=dpi)
    ax = fig.add_subplot()
    ax.imshow(
        field.mask, extent=(x0, x1, y0, y1), cmap="Greys", alpha=0.25, interpolation="nearest"
    )
    ax.quiver(pts[on, 0], pts[on, 1], v[on, 0], v[on, 1], angles="xy", pivot="middle")
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    if title:
        ax.set_title(title)
    fig.tight_layout()
    return atomic_write(target, lambda tmp: fig.savefig(tmp, format="png"))
