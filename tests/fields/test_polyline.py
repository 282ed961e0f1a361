"""The one polyline module: checked against obvious references (every segment, dense sampling)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auranav.errors import InputError
from auranav.fields import polyline
from auranav.fields.polyline import Polyline


def _brute(points: np.ndarray, q: np.ndarray, closed: bool) -> tuple[float, float, float]:
    """(s, signed offset, distance) of the nearest point, one segment at a time in pure Python."""
    pts = [tuple(p) for p in points]
    if closed:
        pts.append(pts[0])
    best = (math.inf, 0.0, 0.0)
    s0 = 0.0
    for (ax, ay), (bx, by) in zip(pts[:-1], pts[1:], strict=True):
        dx, dy = bx - ax, by - ay
        seg = math.hypot(dx, dy)
        t = 0.0 if seg == 0 else min(max(((q[0] - ax) * dx + (q[1] - ay) * dy) / seg**2, 0.0), 1.0)
        fx, fy = ax + t * dx, ay + t * dy
        d = math.hypot(q[0] - fx, q[1] - fy)
        side = dx * (q[1] - ay) - dy * (q[0] - ax)
        if d < best[0] - 1e-12:
            best = (d, s0 + t * seg, d if side >= 0 else -d)
        s0 += seg
    return best[1], best[2], best[0]


def _wavy_loop(n: int) -> np.ndarray:
    a = np.linspace(0.0, 2 * math.pi, n, endpoint=False)
    r = 1.0 + 0.2 * np.sin(3 * a)
    return np.column_stack([r * np.cos(a), 0.6 * r * np.sin(a)])


@pytest.mark.parametrize("closed", [False, True])
@pytest.mark.parametrize("n", [12, 400])
def test_locate_many_matches_every_segment(closed: bool, n: int) -> None:
    rng = np.random.default_rng(n)
    pts = _wavy_loop(n)
    line = Polyline(pts, closed=closed)
    queries = rng.uniform(-1.6, 1.6, size=(300, 2))
    s, off = line.locate_many(queries)
    for k, q in enumerate(queries):
        bs, boff, bd = _brute(pts, q, closed)
        assert abs(off[k]) == pytest.approx(bd, abs=1e-12)
        assert off[k] == pytest.approx(boff, abs=1e-12)
        assert s[k] == pytest.approx(bs % line.length if closed else bs, abs=1e-9)
        one = line.locate(float(q[0]), float(q[1]))
        assert one[0] == pytest.approx(s[k], abs=1e-12) and one[1] == pytest.approx(
            off[k], abs=1e-12
        )


def test_locate_many_is_exact_far_from_a_dense_line() -> None:
    # far points: the 8 nearest vertices do not bound the answer; the fallbacks must find it
    pts = _wavy_loop(5000)
    line = Polyline(pts, closed=True)
    queries = np.array([[0.0, 0.0], [0.05, -0.02], [3.0, 2.0], [-0.9, 0.01]])
    _, off = line.locate_many(queries)
    for k, q in enumerate(queries):
        assert abs(off[k]) == pytest.approx(_brute(pts, q, True)[2], abs=1e-12)


def test_signed_offset_is_positive_to_the_left() -> None:
    line = Polyline(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]), closed=True)
    assert line.locate(0.5, 0.1) == pytest.approx((0.5, 0.1))  # inside a ccw loop: left
    assert line.locate(0.5, -0.1) == pytest.approx((0.5, -0.1))
    assert line.locate(0.0, -0.0001)[0] == pytest.approx(0.0)  # wraps to [0, length)
    assert line.length == pytest.approx(4.0)


def test_point_at_wraps_when_closed_and_clamps_when_open() -> None:
    sq = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    loop = Polyline(sq, closed=True)
    assert loop.point_at(4.5) == pytest.approx([0.5, 0.0])
    assert loop.point_at(-0.25) == pytest.approx([0.0, 0.25])
    open_line = Polyline(sq)
    assert open_line.point_at(7.0) == pytest.approx([0.0, 1.0])
    assert open_line.point_at(-1.0) == pytest.approx([0.0, 0.0])
    assert polyline.point_at(sq, 1.5) == pytest.approx(open_line.point_at(1.5))


def test_project_cut_split_and_resample_agree() -> None:
    pts = _wavy_loop(300)[:200]
    d, s, foot = polyline.project(pts, (0.3, 0.9))
    assert np.linalg.norm(foot - np.array([0.3, 0.9])) == pytest.approx(d)
    assert polyline.point_at(pts, s) == pytest.approx(foot)
    before, after = polyline.split(pts, s)
    assert polyline.length(before) + polyline.length(after) == pytest.approx(polyline.length(pts))
    part = polyline.cut(pts, 0.2, s)
    assert polyline.length(part) == pytest.approx(s - 0.2)
    even = polyline.resample(pts, 50)
    steps = np.linalg.norm(np.diff(even, axis=0), axis=1)
    assert even[0] == pytest.approx(pts[0]) and even[-1] == pytest.approx(pts[-1])
    assert steps.max() - steps.min() < 0.02 * steps.mean()
    ring = polyline.resample(pts, 64, closed=True)
    assert polyline.closed_length(ring) == pytest.approx(polyline.closed_length(pts), rel=0.01)


def test_a_degenerate_polyline_is_refused() -> None:
    with pytest.raises(InputError, match="N >= 3"):
        Polyline(np.zeros((2, 2)), closed=True)
    with pytest.raises(InputError, match="got shape"):
        Polyline(np.zeros((5, 3)))


@pytest.mark.parametrize("closed", [False, True])
@pytest.mark.parametrize("n", [600, 2049])
def test_issue_13_block_search_finds_the_segment_the_search_over_every_segment_finds(
    closed: bool, n: int
) -> None:
    # nearest_segment of a long polyline checks only the segments near the point: the same
    # index, foot point, distance and side as the search over every segment (ties included)
    rng = np.random.default_rng(n + closed)
    pts = _wavy_loop(n) + 1e-4 * rng.standard_normal((n, 2))
    line = Polyline(pts, closed=closed)
    assert line.segment_count > polyline.BLOCK_SEARCH_SEGMENTS
    queries = list(rng.uniform(-1.6, 1.6, size=(200, 2)))
    queries += list(pts[rng.integers(0, n, 60)])  # on vertices: two segments tie
    queries += list(pts[rng.integers(0, n, 200)] + 0.002 * rng.standard_normal((200, 2)))
    queries += [pts[0], pts[-1], 0.5 * (pts[0] + pts[-1])]  # the ends (the seam when closed)
    a, ab = line.segment_start, line.segment_vector
    for x, y in queries:
        rel = np.array([x, y]) - a
        t = np.clip(
            np.einsum("ij,ij->i", rel, ab) / np.maximum(line.segment_length**2, 1e-18), 0, 1
        )
        dist = np.hypot(*(np.array([x, y]) - (a + t[:, None] * ab)).T)
        i = int(np.argmin(dist))
        side = float(ab[i, 0] * rel[i, 1] - ab[i, 1] * rel[i, 0])
        assert line.nearest_segment(float(x), float(y)) == (i, float(t[i]), float(dist[i]), side)
