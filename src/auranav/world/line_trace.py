"""Tracing a skeleton into a graph of junctions, ends and pixel chains (line-network step 2).

:class:`PixelGraph` is the mutable working graph of the extraction in pixel (row, col)
coordinates; :mod:`auranav.world.line_cleanup` and :mod:`auranav.world.fork_fit` edit it, and
:func:`auranav.world.line_network.extract_network` turns it into a world-frame
:class:`~auranav.world.line_network.LineNetwork`.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from auranav.fields.thinning import NEIGHBOUR_COUNT, NEIGHBOUR_OFFSETS, neighbour_codes
from auranav.types import BoolGrid


@dataclass
class PixelEdge:
    """A pixel chain from node ``a`` to node ``b`` (equal for a closed line)."""

    a: int
    b: int
    pts: NDArray[np.float64]  # (N, 2) (row, col) pixel indices, from a to b


@dataclass
class PixelGraph:
    """Mutable working graph in pixel coordinates."""

    pos: dict[int, NDArray[np.float64]]
    edges: dict[int, PixelEdge]
    next_node: int = 0
    next_edge: int = 0

    def add_node(self, p: NDArray[np.float64]) -> int:
        """Add a node at pixel position ``p``; return its id."""
        n = self.next_node
        self.pos[n] = np.asarray(p, dtype=np.float64)
        self.next_node += 1
        return n

    def add_edge(self, a: int, b: int, pts: NDArray[np.float64]) -> int:
        """Add an edge from ``a`` to ``b`` along ``pts``; return its id."""
        e = self.next_edge
        self.edges[e] = PixelEdge(a, b, np.asarray(pts, dtype=np.float64))
        self.next_edge += 1
        return e

    def incident(self, n: int) -> list[tuple[int, bool]]:
        """(edge id, True if the edge starts at n) for every edge end at n."""
        out = []
        for e, edge in self.edges.items():
            if edge.a == n:
                out.append((e, True))
            if edge.b == n:
                out.append((e, False))
        return out

    def degree(self, n: int) -> int:
        """Return the number of edge ends at ``n`` (a closed edge counts twice)."""
        return len(self.incident(n))

    def branch(self, e: int, from_start: bool) -> NDArray[np.float64]:
        """Return the edge's points as seen leaving the node at that end."""
        pts = self.edges[e].pts
        return pts if from_start else pts[::-1]

    def set_branch(self, e: int, from_start: bool, pts: NDArray[np.float64]) -> None:
        """Replace the edge's points, given as seen leaving the node at that end."""
        self.edges[e].pts = pts if from_start else pts[::-1]

    def other(self, e: int, n: int) -> int:
        """Return the node at the other end of edge ``e`` from ``n``."""
        edge = self.edges[e]
        return edge.b if edge.a == n else edge.a


def keep_network_pieces(mask: BoolGrid) -> BoolGrid:
    """Drop the pieces of the drawing that touch the image border (a frame)."""
    count, labels, stats, _ = cv2.connectedComponentsWithStats(
        mask.astype(np.uint8), connectivity=8
    )
    h, w = mask.shape
    keep = np.zeros(count, dtype=np.bool_)
    for i in range(1, count):
        x, y, bw, bh = stats[i, :4]
        keep[i] = x > 0 and y > 0 and x + bw < w and y + bh < h
    out: BoolGrid = keep[labels]
    return out


def trace_skeleton(skel: BoolGrid) -> PixelGraph:
    """Trace a skeleton into junction / end nodes and pixel chains."""
    codes = neighbour_codes(skel)
    count = NEIGHBOUR_COUNT[codes]
    node_px = skel & (count != 2)
    n_clusters, cluster = cv2.connectedComponents(node_px.astype(np.uint8), connectivity=8)
    graph = PixelGraph({}, {})
    cluster_node: dict[int, int] = {}
    rr, cc = np.nonzero(node_px)
    labels = cluster[rr, cc]
    sizes = np.bincount(labels, minlength=n_clusters)
    mean_r = np.bincount(labels, weights=rr, minlength=n_clusters) / np.maximum(sizes, 1)
    mean_c = np.bincount(labels, weights=cc, minlength=n_clusters) / np.maximum(sizes, 1)
    for k in range(1, n_clusters):
        cluster_node[k] = graph.add_node(np.array([mean_r[k], mean_c[k]]))
    visited = np.zeros_like(skel)

    def neighbours(r: int, c: int) -> list[tuple[int, int]]:
        code = int(codes[r, c])
        return [(r + dr, c + dc) for k, (dr, dc) in enumerate(NEIGHBOUR_OFFSETS) if (code >> k) & 1]

    def follow(start_node: int, r: int, c: int, pr: int, pc: int) -> None:
        # Every chain pixel has exactly two neighbours: the one we came from and the next.
        chain = [(r, c)]
        visited[r, c] = True
        while True:
            nxt = [(a, b) for a, b in neighbours(r, c) if (a, b) != (pr, pc)]
            if not nxt:
                return
            a, b = nxt[0]
            if node_px[a, b]:
                end_node = cluster_node[int(cluster[a, b])]
                pts = np.vstack(
                    [graph.pos[start_node], np.array(chain, dtype=np.float64), graph.pos[end_node]]
                )
                graph.add_edge(start_node, end_node, pts)
                return
            if visited[a, b]:
                return
            pr, pc, r, c = r, c, a, b
            visited[r, c] = True
            chain.append((r, c))

    rows, cols = np.nonzero(node_px)
    for r, c in zip(rows.tolist(), cols.tolist(), strict=True):
        start = cluster_node[int(cluster[r, c])]
        for a, b in neighbours(r, c):
            if node_px[a, b]:
                continue
            if not visited[a, b]:
                follow(start, a, b, r, c)
    # Direct links between two node clusters that touch only diagonally do not occur: touching
    # node pixels are one cluster. Closed lines without any node remain: give each one a node.
    rest = skel & ~visited & ~node_px
    while rest.any():
        r, c = (int(v) for v in np.argwhere(rest)[0])
        node = graph.add_node(np.array([r, c], dtype=np.float64))
        chain = [(r, c)]
        visited[r, c] = True
        pr, pc = r, c
        while True:
            free = [(a, b) for a, b in neighbours(r, c) if not visited[a, b]]
            if not free:
                break
            pr, pc = r, c
            r, c = free[0]
            visited[r, c] = True
            chain.append((r, c))
        del pr, pc
        pts = np.vstack([np.array(chain, dtype=np.float64), graph.pos[node][None]])
        graph.add_edge(node, node, pts)
        rest = skel & ~visited & ~node_px
    return graph
