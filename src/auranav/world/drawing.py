"""Draw a route graph over its map, or the map with the problems ``world check`` found.

The route graph: edges by role, forks, dead ends, every tag labelled. The problems: each one
marked where it is, with a short label.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from auranav.errors import InputError, PlacedInputError
from auranav.world.route_graph import RouteGraph
from auranav.world.world import World


def draw_route_graph(graph: RouteGraph, out: str | os.PathLike[str], *, dpi: int = 150) -> Path:
    """Write a PNG of the route graph drawn over the world's map.

    Loop edges are blue, one-way side edges green, two-way edges orange, unusable arcs dashed
    red; arrows show the travel direction; forks are black dots, dead ends squares; every tag
    is a red dot with its id (and station name).

    Parameters
    ----------
    graph : RouteGraph
        The graph to draw.
    out : path-like
        The PNG to write (written atomically; its folder is created).
    dpi : int
        Resolution of the figure.

    Returns
    -------
    Path
        The file written.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    world = graph.world
    frame = world.frame
    x0, y0 = frame.origin_m
    w_m, h_m = frame.size_m
    fig = Figure(figsize=(10, 10 * h_m / w_m + 0.4))
    ax = fig.add_subplot()
    _show_map(ax, world)
    for u, v, data in graph.graph.edges(data=True):
        pts = data["points"]
        if not data["usable"]:
            style: dict[str, Any] = {"color": "tab:red", "linestyle": "--", "linewidth": 1.2}
        elif data["loop"]:
            style = {"color": "tab:blue", "linewidth": 2.0}
        elif data["two_way"]:
            style = {"color": "tab:orange", "linewidth": 2.0}
        else:
            style = {"color": "tab:green", "linewidth": 2.0}
        ax.plot(pts[:, 0], pts[:, 1], **style)
        if data["usable"] and len(pts) >= 3:
            i = len(pts) // 2
            d = pts[min(i + 1, len(pts) - 1)] - pts[i - 1]
            d = d / max(float(np.linalg.norm(d)), 1e-9) * 0.03
            if data["two_way"]:
                d = d * (1 if u < v else -1)
                if u > v:
                    continue
            ax.annotate(
                "",
                xy=(pts[i, 0] + d[0], pts[i, 1] + d[1]),
                xytext=(pts[i, 0], pts[i, 1]),
                arrowprops={"arrowstyle": "-|>", "color": style["color"], "lw": 1.5},
            )
    for _, data in graph.graph.nodes(data=True):
        x, y = data["position_m"]
        if data["kind"] == "junction":
            ax.plot(x, y, "o", color="black", markersize=4)
        elif data["kind"] == "end":
            ax.plot(x, y, "s", color="black", markersize=5)
    for tag in world.tags:
        ax.plot(tag.x_m, tag.y_m, "o", color="red", markersize=3.5)
        text = f"{tag.id}\n{tag.station}" if tag.station else str(tag.id)
        ax.annotate(
            text,
            (tag.x_m, tag.y_m),
            xytext=(3, 4),
            textcoords="offset points",
            fontsize=6.5,
            color="darkred" if tag.station else "red",
        )
    for m in graph.network.markers_m:
        ax.plot(m[0], m[1], "x", color="purple", markersize=6)
    xs = np.concatenate([d["points"][:, 0] for _, _, d in graph.graph.edges(data=True)])
    ys = np.concatenate([d["points"][:, 1] for _, _, d in graph.graph.edges(data=True)])
    pad = 0.25
    ax.set_xlim(max(x0, xs.min() - pad), min(x0 + w_m, xs.max() + pad))
    ax.set_ylim(max(y0, ys.min() - pad), min(y0 + h_m, ys.max() + pad))
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(
        f"{world.name}: transit loop {graph.loop_length_m:.2f} m, {world.direction}; "
        "blue loop, green one-way, orange two-way, red dashed unusable"
    )
    return _save(fig, out, dpi=dpi, tight=True)


PROBLEM_RGB = (1.0, 0.0, 1.0)
"""Colour of a problem's marker and label (magenta: on no map, tag or route-graph drawing)."""
PROBLEM_MAX_PX = 2000
"""Longest side of a problem picture, pixels (larger maps are drawn smaller)."""


def draw_world_problems(
    world: World, problems: Sequence[PlacedInputError], out: str | os.PathLike[str]
) -> Path:
    """Write a PNG of the map with each problem marked where it is, with a short label.

    The picture is the map itself, pixel for pixel (scaled down to :data:`PROBLEM_MAX_PX` on its
    longest side): pixel ``(row, col)`` of the PNG is the map's, times the scale, so a place in
    metres is found in it through the world's frame. Tags are red dots with their ids; each
    problem is a magenta dot inside a magenta ring, its label beside it (on the side of the map
    with more room).

    Parameters
    ----------
    world : World
        The world the check failed on (map and tags).
    problems : sequence of PlacedInputError
        What to mark (position in the world frame, metres, and label).
    out : path-like
        The PNG to write (written atomically; its folder is created).

    Returns
    -------
    Path
        The file written.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    frame = world.frame
    x0, y0 = frame.origin_m
    w_m, h_m = frame.size_m
    scale = min(1.0, PROBLEM_MAX_PX / max(frame.width, frame.height))
    dpi = 100
    fig = Figure(figsize=(frame.width * scale / dpi, frame.height * scale / dpi), dpi=dpi)
    ax = fig.add_axes((0.0, 0.0, 1.0, 1.0))
    _show_map(ax, world)
    ax.set_xlim(x0, x0 + w_m)
    ax.set_ylim(y0, y0 + h_m)
    ax.set_axis_off()
    for tag in world.tags:
        ax.plot(tag.x_m, tag.y_m, "o", color="red", markersize=3.5)
        ax.annotate(
            str(tag.id),
            (tag.x_m, tag.y_m),
            xytext=(3, 4),
            textcoords="offset points",
            fontsize=7,
            color="red",
        )
    for problem in problems:
        x, y = problem.position_m
        ax.plot(x, y, "o", color=PROBLEM_RGB, markersize=7)
        ax.plot(
            x,
            y,
            "o",
            markerfacecolor="none",
            markeredgecolor=PROBLEM_RGB,
            markersize=26,
            markeredgewidth=2.5,
        )
        left = x > x0 + w_m / 2  # the label on the side with more room
        ax.annotate(
            problem.label,
            (x, y),
            xytext=(-15 if left else 15, -4),
            textcoords="offset points",
            horizontalalignment="right" if left else "left",
            fontsize=10,
            fontweight="bold",
            color=PROBLEM_RGB,
            bbox={"boxstyle": "round,pad=0.2", "facecolor": "white", "edgecolor": PROBLEM_RGB},
        )
    return _save(fig, out, dpi=dpi, tight=False)


def _show_map(ax: Any, world: World) -> None:
    """Draw the world's map image (lightened gray) on ``ax`` in world metres."""
    x0, y0 = world.frame.origin_m
    w_m, h_m = world.frame.size_m
    ax.imshow(
        world.image,
        cmap="gray",
        vmin=-300,
        vmax=255,
        extent=(x0, x0 + w_m, y0, y0 + h_m),
        interpolation="antialiased",
    )


def _save(fig: Any, out: str | os.PathLike[str], *, dpi: int, tight: bool) -> Path:
    """Write a matplotlib figure as a PNG through a temporary file in the target's folder."""
    path = Path(out)
    if path.suffix.lower() != ".png":
        raise InputError(f"--png needs a .png file name, got {path}")
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".png.tmp")
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=dpi, bbox_inches="tight" if tight else None, format="png")
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path
