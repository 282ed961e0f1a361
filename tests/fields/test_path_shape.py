from __future__ import annotations

import numpy as np
import pytest

from auranav.fields.example_shapes import SHAPE_NAMES, draw_example_shape
from auranav.fields.path_image import line_mask
from auranav.fields.path_shape import analyse_path


@pytest.mark.parametrize("name", SHAPE_NAMES)
@pytest.mark.parametrize(("width", "antialias"), [(1, False), (4, True), (8, False), (15, True)])
def test_centre_line_is_sub_pixel(name, width, antialias):
    shape = draw_example_shape(name, size_px=240, line_width_px=width, antialias=antialias)
    result = analyse_path(line_mask(shape.image), resolution_m=0.01)
    assert result.closed == shape.closed
    p, t = result.centre_px, shape.centre_px
    from scipy.spatial import cKDTree

    d = cKDTree(t).query(p)[0]
    keep = np.ones(len(p), bool)
    for c in shape.corners_px:
        keep &= np.hypot(*(p - c).T) > 2.5 * width + 4
    assert np.median(d[keep]) < 0.25, "centre line within a quarter pixel"
    assert np.percentile(d[keep], 95) < 0.6
    mask = line_mask(shape.image)
    area, length_px = mask.sum(), result.length_m / 0.01
    # area = length * width (+ two round caps, pi width^2 / 4, for an open line)
    caps = 0.0 if shape.closed else np.pi / 4
    drawn_width = (
        area / length_px
        if not caps
        else ((-length_px + np.sqrt(length_px**2 + 4 * caps * area)) / (2 * caps))
    )
    assert abs(2 * result.half_width_px - drawn_width) < 1.0
    if not shape.closed:
        # the ends are those of the drawn segment (round caps), to about a pixel
        ends = np.sort(np.hypot(*(p[[0, -1]] - t[0]).T))
        assert ends[0] < 1.5


def test_orientation_and_reversal():
    shape = draw_example_shape("circle", size_px=100, line_width_px=3)
    s = analyse_path(line_mask(shape.image), resolution_m=0.01)
    assert s.reversed().orientation != s.orientation
    assert abs(s.length_m - 2 * np.pi * 0.35) < 0.02


def _brute_projection(points: np.ndarray, closed: bool, q: np.ndarray):
    """Nearest point of the polyline to each query: every segment tried (the slow reference)."""
    a = points
    b = np.roll(points, -1, axis=0) if closed else np.vstack([points[1:], points[-1:]])
    d = b - a
    length2 = np.maximum((d**2).sum(axis=1), 1e-12)
    best = np.full(len(q), np.inf)
    foot = np.zeros_like(q)
    for k in range(0, len(q), 512):
        qq = q[k : k + 512]
        t = ((qq[:, None, :] - a[None]) * d[None]).sum(-1) / length2[None]
        t = np.clip(t, 0.0, 1.0)
        f = a[None] + t[..., None] * d[None]
        d2 = ((qq[:, None, :] - f) ** 2).sum(-1)
        j = d2.argmin(axis=1)
        best[k : k + 512] = np.sqrt(d2[np.arange(len(qq)), j])
        foot[k : k + 512] = f[np.arange(len(qq)), j]
    return best, foot


@pytest.mark.parametrize("name", SHAPE_NAMES)
def test_projection_matches_every_segment_brute_force(name):
    from auranav.fields.path_shape import project_to_centre_line

    drawn = draw_example_shape(name, size_px=160, line_width_px=3)
    shape = analyse_path(line_mask(drawn.image), resolution_m=0.01)
    max_px = 25.0
    window = (5, 3, 150, 152)
    proj = project_to_centre_line(shape, window, max_px)
    r0, c0, h, w = window
    rows, cols = np.mgrid[r0 : r0 + h, c0 : c0 + w]
    q = np.stack([rows.ravel(), cols.ravel()], axis=1).astype(float)
    best, foot = _brute_projection(shape.centre_px, shape.closed, q)
    inside = best <= max_px
    got = np.zeros(len(q), bool)
    flat = (proj.rows - r0) * w + (proj.cols - c0)
    got[flat] = True
    # every pixel within reach is projected, and none beyond it
    assert (got == inside).all()
    np.testing.assert_allclose(proj.distance_px, best[flat], atol=1e-6)
    # the foot is the nearest point (ties aside: compare the distance it gives)
    d_foot = np.hypot(proj.rows - proj.foot[:, 0], proj.cols - proj.foot[:, 1])
    np.testing.assert_allclose(d_foot, best[flat], atol=1e-6)
    np.testing.assert_allclose(np.hypot(*proj.tangent.T), 1.0, atol=1e-9)


def test_projection_of_a_window_away_from_the_path_is_empty():
    from auranav.fields.path_shape import project_to_centre_line

    drawn = draw_example_shape("circle", size_px=160, line_width_px=3)
    shape = analyse_path(line_mask(drawn.image), resolution_m=0.01)
    proj = project_to_centre_line(shape, (0, 0, 10, 10), 5.0)
    assert proj.rows.size == 0 and proj.foot.shape == (0, 2)
