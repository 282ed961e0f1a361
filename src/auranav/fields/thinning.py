"""Thinning of binary drawings to one-pixel centre lines (Zhang-Suen), and 3x3 neighbour codes.

The one thinning of the project: :func:`~auranav.fields.path_shape.analyse_path` (one path) and
the world's line-network extraction (a whole track map) both use it. OpenCV's contrib
``ximgproc.thinning`` is not in the headless wheel and scikit-image is no dependency (it would
be one large package for this one function), so it is done here with 3x3 lookup tables: every
pixel's eight neighbours are coded as a byte (bit k set for neighbour k, clockwise from north:
N, NE, E, SE, S, SW, W, NW) and each sub-iteration removes, at once, the foreground pixels whose
code its table marks. Only the foreground pixels are coded, so the cost follows the drawing, not
the image.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from auranav.types import BoolGrid

NEIGHBOUR_OFFSETS: tuple[tuple[int, int], ...] = (
    (-1, 0),
    (-1, 1),
    (0, 1),
    (1, 1),
    (1, 0),
    (1, -1),
    (0, -1),
    (-1, -1),
)
"""(row, col) offset of neighbour k (bit k of a code): N, NE, E, SE, S, SW, W, NW."""


def _tables() -> tuple[NDArray[np.uint8], NDArray[np.uint8], NDArray[np.bool_], NDArray[np.bool_]]:
    """Return per-code neighbour count, run count and the two Zhang-Suen deletion tables."""
    codes = np.arange(256)
    bits = (codes[:, None] >> np.arange(8)) & 1  # (256, 8): N, NE, ..., NW
    count = bits.sum(axis=1).astype(np.uint8)
    runs = ((bits == 0) & (np.roll(bits, -1, axis=1) == 1)).sum(axis=1).astype(np.uint8)
    n, e, s, w = bits[:, 0], bits[:, 2], bits[:, 4], bits[:, 6]
    base = (count >= 2) & (count <= 6) & (runs == 1)
    first = base & (n * e * s == 0) & (e * s * w == 0)
    second = base & (n * e * w == 0) & (n * s * w == 0)
    return count, runs, first, second


NEIGHBOUR_COUNT, NEIGHBOUR_RUNS, _DELETE_FIRST, _DELETE_SECOND = _tables()
"""Per code: how many neighbours are set; how many separate runs of set neighbours it has."""


def _staircase_table() -> NDArray[np.bool_]:
    """Codes of pixels whose removal keeps their neighbours 8-connected and that are no end.

    Only diagonal staircase corners: two 4-neighbours at a right angle, so the pixel is a
    redundant corner of a 4-connected step.
    """
    table = np.zeros(256, dtype=np.bool_)
    for code in range(256):
        p = [(code >> k) & 1 for k in range(8)]
        on = [k for k in range(8) if p[k]]
        if len(on) < 2 or all(p[k] for k in (0, 2, 4, 6)):
            continue  # an end, or an interior point
        parent = {k: k for k in on}

        def find(k: int, parent: dict[int, int] = parent) -> int:
            while parent[k] != k:
                k = parent[k]
            return k

        for i in on:
            for j in on:
                di = abs(NEIGHBOUR_OFFSETS[i][0] - NEIGHBOUR_OFFSETS[j][0])
                dj = abs(NEIGHBOUR_OFFSETS[i][1] - NEIGHBOUR_OFFSETS[j][1])
                if i < j and di <= 1 and dj <= 1:
                    parent[find(i)] = find(j)
        components = len({find(k) for k in on})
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
    for k, (dr, dc) in enumerate(NEIGHBOUR_OFFSETS):
        code |= padded[1 + dr : 1 + dr + h, 1 + dc : 1 + dc + w] << k
    return code


def codes_at(
    image: NDArray[np.uint8], rows: NDArray[np.intp], cols: NDArray[np.intp]
) -> NDArray[np.uint8]:
    """Return the neighbour codes of the pixels ``(rows, cols)`` only.

    Parameters
    ----------
    image : (H, W) uint8 array
        0/1 image with a background border of at least one pixel (the pixels' neighbours are
        read without bounds checks).
    rows, cols : (N,) int arrays
        The pixels, none on the border.

    Returns
    -------
    (N,) uint8 array
    """
    code = np.zeros(rows.shape, dtype=np.uint8)
    for k, (dr, dc) in enumerate(NEIGHBOUR_OFFSETS):
        code |= image[rows + dr, cols + dc] << np.uint8(k)
    return code


def zhang_suen(image: NDArray[np.uint8]) -> NDArray[np.uint8]:
    """Zhang-Suen thinning of a 0/1 image with a background border of at least one pixel.

    Parameters
    ----------
    image : (H, W) uint8 array
        1 on the strokes.

    Returns
    -------
    (H, W) uint8 array
        1 on the thinned strokes (connectivity kept; diagonal staircases may remain, see
        :func:`remove_staircases`).
    """
    img = image.copy()
    rows, cols = np.nonzero(img)
    while True:
        changed = False
        for table in (_DELETE_FIRST, _DELETE_SECOND):
            delete = table[codes_at(img, rows, cols)]
            if delete.any():
                changed = True
                img[rows[delete], cols[delete]] = 0
                rows, cols = rows[~delete], cols[~delete]
        if not changed:
            return img


def remove_staircases(skeleton: BoolGrid) -> BoolGrid:
    """Remove the staircase pixels thinning leaves on diagonals.

    Four phases (by row and column parity), so no two pixels removed together are neighbours;
    afterwards every pixel inside a line has exactly two 8-neighbours.

    Parameters
    ----------
    skeleton : (H, W) bool array
        A thinned drawing.

    Returns
    -------
    (H, W) bool array
    """
    work = np.asarray(skeleton, dtype=np.bool_).copy()
    stair = _staircase_table()
    rr, cc = np.indices(work.shape)
    for phase in range(4):
        sel = ((rr % 2) * 2 + (cc % 2)) == phase
        work &= ~(work & sel & stair[neighbour_codes(work)])
    return work


def skeletonize(mask: BoolGrid) -> BoolGrid:
    """Thin a binary drawing to one-pixel-wide, 8-connected centre lines.

    Parameters
    ----------
    mask : (H, W) bool array
        True on the drawn strokes.

    Returns
    -------
    (H, W) bool array
        True on the skeleton; topology (connected pieces, holes) is kept, and every pixel inside
        a line has exactly two 8-neighbours.
    """
    image = np.asarray(mask, dtype=np.bool_)
    rows = np.flatnonzero(image.any(axis=1))
    cols = np.flatnonzero(image.any(axis=0))
    out = np.zeros_like(image)
    if rows.size == 0:
        return out
    r0, r1, c0, c1 = rows[0], rows[-1] + 1, cols[0], cols[-1] + 1
    work = np.pad(image[r0:r1, c0:c1].astype(np.uint8), 1)
    thin = zhang_suen(work)[1:-1, 1:-1].astype(np.bool_)
    out[r0:r1, c0:c1] = remove_staircases(thin)
    return out
