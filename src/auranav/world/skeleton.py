"""One-pixel-wide centre lines of a binary drawing (Zhang-Suen thinning, vectorised with numpy).

OpenCV's contrib ``ximgproc.thinning`` is not in the headless wheel, so the thinning is done here
with 3x3 lookup tables: each pass codes every pixel's eight neighbours as a byte and removes the
pixels whose code the table marks. A final pass removes the staircase pixels Zhang-Suen leaves on
diagonals, so every skeleton pixel on a line has exactly two 8-neighbours.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from auranav.types import BoolGrid

# Neighbour order (clockwise from north): P2 N, P3 NE, P4 E, P5 SE, P6 S, P7 SW, P8 W, P9 NW.
_OFFSETS: tuple[tuple[int, int], ...] = (
    (-1, 0),
    (-1, 1),
    (0, 1),
    (1, 1),
    (1, 0),
    (1, -1),
    (0, -1),
    (-1, -1),
)


def _bits(code: int) -> list[int]:
    return [(code >> k) & 1 for k in range(8)]


def _zhang_suen_tables() -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
    first = np.zeros(256, dtype=np.bool_)
    second = np.zeros(256, dtype=np.bool_)
    for code in range(256):
        p = _bits(code)
        n, ne, e, se, s, sw, w, nw = p
        count = sum(p)
        transitions = sum(1 for k in range(8) if p[k] == 0 and p[(k + 1) % 8] == 1)
        if 2 <= count <= 6 and transitions == 1:
            first[code] = n * e * s == 0 and e * s * w == 0
            second[code] = n * e * w == 0 and n * s * w == 0
    return first, second


def _simple_staircase_table() -> NDArray[np.bool_]:
    """Pixels whose removal keeps their neighbours 8-connected and that are no line end."""
    table = np.zeros(256, dtype=np.bool_)
    for code in range(256):
        p = _bits(code)
        on = [k for k in range(8) if p[k]]
        if len(on) < 2:
            continue
        if all(p[k] for k in (0, 2, 4, 6)):
            continue  # interior point
        parent = {k: k for k in on}

        def find(k: int, parent: dict[int, int] = parent) -> int:
            while parent[k] != k:
                k = parent[k]
            return k

        for i in on:
            for j in on:
                di = abs(_OFFSETS[i][0] - _OFFSETS[j][0])
                dj = abs(_OFFSETS[i][1] - _OFFSETS[j][1])
                if i < j and di <= 1 and dj <= 1:
                    parent[find(i)] = find(j)
        components = len({find(k) for k in on})
        # Only diagonal staircase corners: two 4-neighbours at a right angle, so the pixel is a
        # redundant corner of a 4-connected step.
        corner = any(p[a] and p[b] for a, b in ((0, 2), (2, 4), (4, 6), (6, 0)))
        table[code] = components == 1 and corner
    return table


def neighbour_codes(image: BoolGrid) -> NDArray[np.uint8]:
    """Return each pixel's 8-neighbourhood as a byte (bit k set for neighbour k, N clockwise).

    Parameters
    ----------
    image : (H, W) bool array
        The binary image; pixels outside it count as background.

    Returns
    -------
    (H, W) uint8 array
    """
    padded = np.pad(image.astype(np.uint8), 1)
    h, w = image.shape
    code = np.zeros((h, w), dtype=np.uint8)
    for k, (dr, dc) in enumerate(_OFFSETS):
        code |= padded[1 + dr : 1 + dr + h, 1 + dc : 1 + dc + w] << k
    return code


def skeletonize(mask: BoolGrid) -> BoolGrid:
    """Thin a binary drawing to one-pixel-wide, 8-connected centre lines.

    Parameters
    ----------
    mask : (H, W) bool array
        True on the drawn strokes.

    Returns
    -------
    (H, W) bool array
        True on the skeleton; topology (connected pieces, holes) is kept.
    """
    first, second = _zhang_suen_tables()
    image = np.asarray(mask, dtype=np.bool_).copy()
    rows = np.flatnonzero(image.any(axis=1))
    cols = np.flatnonzero(image.any(axis=0))
    if rows.size == 0:
        return image
    r0, r1, c0, c1 = rows[0], rows[-1] + 1, cols[0], cols[-1] + 1
    work = image[r0:r1, c0:c1]
    changed = True
    while changed:
        changed = False
        for table in (first, second):
            remove = work & table[neighbour_codes(work)]
            if remove.any():
                work &= ~remove
                changed = True
    # Staircase clean-up in four phases, so no two pixels removed together are neighbours.
    stair = _simple_staircase_table()
    rr, cc = np.indices(work.shape)
    for phase in range(4):
        sel = ((rr % 2) * 2 + (cc % 2)) == phase
        remove = work & sel & stair[neighbour_codes(work)]
        work &= ~remove
    out = np.zeros_like(image)
    out[r0:r1, c0:c1] = work
    return out
