"""Extract the line network (centre lines, forks, dead ends, crossbars) from a map image.

Works on the image alone, so a user-drawn PNG works as well as a rendered layout. Steps (the
prototype lessons of DESIGN.md section 7):

1. drop strokes that touch the image border (a frame) and pieces whose centre line is shorter
   than ``min_piece_m`` (text labels);
2. thin the strokes to one-pixel centre lines and trace them into a graph of junctions, ends and
   pixel chains; collapse junction-to-junction chains shorter than two line widths;
3. turn crossbars (two opposite short perpendicular spurs) into station markers, deleting the
   stub a "+" end leaves past its bar; prune other spurs shorter than two line widths; dissolve
   nodes with two branches;
4. move every Y fork's junction from where the strokes part back to the true tangent point
   (fitting a line or circle to each arm) and re-join the arms with tangent curves;
5. smooth the centre lines (the skeleton of an even-width stroke sits half a pixel off centre)
   and measure lengths on the smoothed curves.

All geometry is traced in pixel indices and converted to world metres with the map's
:class:`~auranav.fields.grid_frame.GridFrame` at the end.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import cv2
import numpy as np
from numpy.typing import NDArray
from scipy.ndimage import gaussian_filter1d

from auranav.errors import InputError
from auranav.fields import polyline
from auranav.fields.grid_frame import GridFrame
from auranav.fields.thinning import skeletonize
from auranav.types import BoolGrid, Points
from auranav.world.fork_fit import fix_forks
from auranav.world.line_cleanup import (
    collapse_short_links,
    dissolve_pass_nodes,
    drop_small_pieces,
    find_crossbars,
    prune_spurs,
)
from auranav.world.line_trace import keep_network_pieces, trace_skeleton

NodeKind = Literal["junction", "end", "point"]


@dataclass(frozen=True)
class NetworkNode:
    """A junction (three or more branches), a dead end, or a point on a closed line.

    Parameters
    ----------
    id : int
        Index in :attr:`LineNetwork.nodes`.
    position_m : tuple of float
        World (x, y) in metres.
    kind : {"junction", "end", "point"}
        ``"point"`` marks the arbitrary node of a closed line without junctions.
    """

    id: int
    position_m: tuple[float, float]
    kind: NodeKind


@dataclass(frozen=True)
class NetworkEdge:
    """A centre line between two nodes.

    Parameters
    ----------
    id : int
        Index in :attr:`LineNetwork.edges`.
    a, b : int
        End node ids; ``points`` runs from ``a`` to ``b`` (equal for a closed line).
    points : (N, 2) float64 array
        Smoothed centre line, world (x, y) in metres, about one pixel apart.
    length_m : float
        Length of the smoothed curve in metres.
    """

    id: int
    a: int
    b: int
    points: Points
    length_m: float


@dataclass(frozen=True)
class LineNetwork:
    """The line network of a map.

    Parameters
    ----------
    nodes, edges : tuples
        The graph; every edge's ends are nodes.
    markers_m : (M, 2) float64 array
        Positions of the crossbars found (station markers), world metres.
    line_width_m : float
        Stroke width estimated from the image, metres.
    frame : GridFrame
        The map's placement.
    """

    nodes: tuple[NetworkNode, ...]
    edges: tuple[NetworkEdge, ...]
    markers_m: Points
    line_width_m: float
    frame: GridFrame

    def degree(self, node: int) -> int:
        """Return the number of edge ends at ``node`` (a closed edge counts twice)."""
        return sum((e.a == node) + (e.b == node) for e in self.edges)


def _smooth(pts: NDArray[np.float64], sigma_px: float, closed: bool) -> NDArray[np.float64]:
    """Resample to 1 px spacing and smooth with a Gaussian along the curve; ends stay put."""
    total = polyline.length(pts)
    if total == 0:
        return pts[:1].copy()
    n = max(2, int(math.ceil(total)) + 1)
    res = polyline.resample(pts, n)
    if closed:
        body = res[:-1]
        out = np.column_stack(
            [gaussian_filter1d(body[:, d], sigma_px, mode="wrap") for d in (0, 1)]
        )
        return np.vstack([out, out[:1]])
    pad = min(int(4 * sigma_px) + 1, n - 1)
    head = 2 * res[0] - res[1 : pad + 1][::-1]  # point reflection keeps end point and tangent
    tail = 2 * res[-1] - res[-pad - 1 : -1][::-1]
    ext = np.vstack([head, res, tail])
    out = np.column_stack([gaussian_filter1d(ext[:, d], sigma_px, mode="nearest") for d in (0, 1)])
    out = out[pad : pad + n]
    out[0], out[-1] = res[0], res[-1]
    return out


def extract_network(
    mask: BoolGrid,
    frame: GridFrame,
    *,
    min_piece_m: float = 0.25,
    crossbar_max_m: float = 0.10,
) -> LineNetwork:
    """Extract the line network of a drawing.

    Parameters
    ----------
    mask : (H, W) bool array
        True on the drawn lines (row 0 at the top).
    frame : GridFrame
        Placement of the mask in the world.
    min_piece_m : float
        Pieces of the drawing whose centre lines are shorter than this are dropped (labels).
    crossbar_max_m : float
        Longest half-bar of a crossbar (from the line's centre to the bar's end), metres.

    Returns
    -------
    LineNetwork

    Raises
    ------
    InputError
        The drawing holds no line network.
    """
    mask = np.asarray(mask, dtype=np.bool_)
    if mask.shape != frame.shape:
        raise InputError(f"mask shape {mask.shape} does not match the map frame {frame.shape}")
    res = frame.resolution_m
    lines = keep_network_pieces(mask)
    skel = skeletonize(lines)
    graph = trace_skeleton(skel)
    drop_small_pieces(graph, min_piece_m / res)
    if not graph.edges:
        raise InputError(
            "the map holds no line network (no stroke away from the border with a centre line "
            f"of at least {min_piece_m} m)"
        )
    dist = cv2.distanceTransform(lines.astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    on = np.vstack([e.pts[1:-1] for e in graph.edges.values() if len(e.pts) > 2]).astype(np.intp)
    width_px = max(2.0 * float(np.median(dist[on[:, 0], on[:, 1]])) - 0.5, 1.0)
    reach = 2 * width_px
    collapse_short_links(graph, 2 * width_px)
    markers = find_crossbars(graph, crossbar_max_m / res, reach)
    prune_spurs(graph, 2 * width_px)
    collapse_short_links(graph, 2 * width_px)
    dissolve_pass_nodes(graph, keep=set())
    fix_forks(graph, width_px)

    node_ids = sorted(
        graph.pos, key=lambda n: (round(float(graph.pos[n][1])), round(float(-graph.pos[n][0])))
    )
    index = {n: i for i, n in enumerate(node_ids)}
    nodes = []
    for n in node_ids:
        deg = graph.degree(n)
        kind: NodeKind = "end" if deg == 1 else "junction" if deg >= 3 else "point"
        xy = frame.to_world(graph.pos[n][0], graph.pos[n][1])
        nodes.append(NetworkNode(index[n], (float(xy[0]), float(xy[1])), kind))
    edges: list[NetworkEdge] = []
    for edge in sorted(graph.edges.values(), key=lambda e: (index[e.a], index[e.b], len(e.pts))):
        pts = _smooth(edge.pts, max(width_px / 2, 1.0), closed=edge.a == edge.b)
        world = frame.to_world(pts[:, 0], pts[:, 1])
        edges.append(
            NetworkEdge(len(edges), index[edge.a], index[edge.b], world, polyline.length(world))
        )
    marker_xy = (
        frame.to_world(np.array([m[0] for m in markers]), np.array([m[1] for m in markers]))
        if markers
        else np.zeros((0, 2))
    )
    return LineNetwork(tuple(nodes), tuple(edges), marker_xy.reshape(-1, 2), width_px * res, frame)
