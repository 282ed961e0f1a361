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
