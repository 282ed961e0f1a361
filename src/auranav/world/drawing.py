"""Draw a route graph over its map: edges by role, forks, dead ends, every tag labelled."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from auranav.errors import InputError
from auranav.world.route_graph import RouteGraph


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
    ax.imshow(
        world.image,
        cmap="gray",
        vmin=-300,
        vmax=255,
        extent=(x0, x0 + w_m, y0, y0 + h_m),
        interpolation="antialiased",
    )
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
    path = Path(out)
    if path.suffix.lower() != ".png":
        raise InputError(f"--png needs a .png file name, got {path}")
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".png.tmp")
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=dpi, bbox_inches="tight", format="png")
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path
