from __future__ import annotations

import numpy as np
import pytest

from auranav.errors import InputError
from auranav.fields.example_shapes import SHAPE_NAMES, ExampleShape, draw_example_shape
from auranav.fields.grid_frame import GridFrame
from auranav.fields.path_fields import (
    PathTopologyError,
    along_path_field,
    dye_contours,
    nearest_feature,
    oriented_shape,
    toward_path_field,
    vortex_vectors,
)
from auranav.fields.path_image import line_mask
from auranav.fields.path_shape import analyse_path

RES = 0.0025
SIZE = 200
CORRIDOR_M = 0.02


def _true_tangents(shape: ExampleShape) -> np.ndarray:
    t = shape.centre_px
    d = np.roll(t, -1, 0) - np.roll(t, 1, 0) if shape.closed else np.gradient(t, axis=0)
    w = np.stack([d[:, 1], -d[:, 0]], axis=1)  # world (x, y)
    return w / np.hypot(*w.T)[:, None]


def _away_from_corners(shape: ExampleShape, margin_px: float) -> np.ndarray:
    t = shape.centre_px
    ok = np.ones(len(t), bool)
    for corner in shape.corners_px:
        ok &= np.hypot(*(t - corner).T) > margin_px
    if not shape.closed:
        s = np.concatenate([[0], np.cumsum(np.hypot(*np.diff(t, axis=0).T))])
        ok &= (s > margin_px) & (s < s[-1] - margin_px)
    return ok


def _angle_deg(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    cos = (a * b).sum(1) / np.hypot(*a.T) / np.hypot(*b.T)
    return np.degrees(np.arccos(np.clip(cos, -1, 1)))


@pytest.mark.parametrize("name", SHAPE_NAMES)
@pytest.mark.parametrize(("width", "antialias"), [(2, False), (5, True), (9, False)])
@pytest.mark.parametrize("sense", ["ccw", "cw"])
def test_along_field_is_tangent_and_runs_the_requested_way(name, width, antialias, sense):
    shape = draw_example_shape(name, size_px=SIZE, line_width_px=width, antialias=antialias)
    mask = line_mask(shape.image)
    frame = GridFrame(SIZE, SIZE, RES)
    truth = shape.centre_px
    tangent = _true_tangents(shape)
    if shape.closed:
        x, y = truth[:, 1], -truth[:, 0]
        truth_ccw = np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) > 0
        if truth_ccw != (sense == "ccw"):
            tangent = -tangent
        kwargs = {"direction": sense}
    else:
        # "ccw" here: start at the first drawn end; "cw": start at the other end.
        start_px = truth[0] if sense == "ccw" else truth[-1]
        if sense == "cw":
            tangent = -tangent
        kwargs = {"start_m": tuple(frame.to_world(*start_px))}
    field = along_path_field(mask, resolution_m=RES, corridor_m=CORRIDOR_M, **kwargs)
    points = frame.to_world(truth[:, 0], truth[:, 1])
    v = field.at(points)
    assert field.contains(points).all(), "every centre-line point has an along vector"
    ok = _away_from_corners(shape, margin_px=3 * CORRIDOR_M / RES)
    angle = _angle_deg(v[ok], tangent[ok])
    assert angle.max() < 5.0, f"max deviation from the tangent {angle.max():.1f} deg"
    lengths = np.hypot(*field.vectors[field.mask].T)
    np.testing.assert_allclose(lengths, 2.5, rtol=1e-5)
    assert not field.vectors[~field.mask].any()


def test_unsmoothed_field_is_the_thesis_field_and_jagged_on_arcs():
    shape = draw_example_shape("circle", size_px=SIZE, line_width_px=5)
    mask = line_mask(shape.image)
    raw = along_path_field(mask, resolution_m=RES, direction="ccw", smooth_m=None)
    smooth = along_path_field(mask, resolution_m=RES, direction="ccw")
    frame = GridFrame(SIZE, SIZE, RES)
    pts = frame.to_world(shape.centre_px[:, 0], shape.centre_px[:, 1])
    tangent = _true_tangents(shape)
    raw_err = _angle_deg(raw.at(pts, method="nearest"), tangent)
    smooth_err = _angle_deg(smooth.at(pts), tangent)
    assert raw_err.max() > 2 * smooth_err.max()
    assert smooth_err.max() < 3.0


@pytest.mark.parametrize("name", SHAPE_NAMES)
@pytest.mark.parametrize("width", [2, 7])
@pytest.mark.parametrize("profile", ["constant", "linear"])
def test_toward_field_points_at_nearest_centre_point(name, width, profile):
    shape = draw_example_shape(name, size_px=SIZE, line_width_px=width, antialias=width == 7)
    mask = line_mask(shape.image)
    band_m = 0.03
    field = toward_path_field(mask, resolution_m=RES, band_m=band_m, profile=profile)
    rows, cols = np.nonzero(field.mask)
    q = np.stack([rows, cols], 1).astype(float)
    truth = shape.centre_px
    # nearest true centre point (brute force over the dense true curve)
    best = np.full(len(q), np.inf)
    foot = np.zeros_like(q)
    for k in range(0, len(truth), 256):
        t = truth[k : k + 256]
        d = np.hypot(q[:, None, 0] - t[None, :, 0], q[:, None, 1] - t[None, :, 1])
        j = d.argmin(1)
        dj = d[np.arange(len(q)), j]
        better = dj < best
        best[better] = dj[better]
        foot[better] = t[j[better]]
    v = field.vectors[rows, cols].astype(float)
    length = np.hypot(*v.T)

    def regular(points: np.ndarray) -> np.ndarray:
        """Away from polygon corners (the centre line rounds them) and from open ends."""
        ok = np.ones(len(points), bool)
        specials = list(shape.corners_px) + ([] if shape.closed else [truth[0], truth[-1]])
        for c in specials:
            ok &= np.hypot(*(points - c).T) > 2 * band_m / RES
        return ok

    far = (best > 3.0) & regular(q)  # at least 3 px off the centre line
    to_foot = np.stack([foot[:, 1] - q[:, 1], q[:, 0] - foot[:, 0]], 1)
    angle = _angle_deg(v[far], to_foot[far])
    assert np.percentile(angle, 99) < 6.0 and angle.max() < 15.0
    if profile == "constant":
        np.testing.assert_allclose(length[length > 0], 3.75, rtol=1e-5)
    else:
        expected = 3.75 * np.minimum(1.0, best * RES / band_m)
        np.testing.assert_allclose(length[far], expected[far], atol=3.75 * 0.6 * RES / band_m)
    # the band is every pixel within band_m of the true centre line (to under a pixel)
    from scipy.spatial import cKDTree

    grid = np.argwhere(np.ones(mask.shape, bool)).astype(float)
    d_true = cKDTree(truth).query(grid)[0].reshape(mask.shape)
    plain = regular(grid).reshape(mask.shape)
    assert field.mask[(d_true <= band_m / RES - 0.7) & plain].all()
    assert not field.mask[(d_true > band_m / RES + 0.7) & plain].any()


def test_fast_vortex_matches_brute_force_reference():
    # tiny grid: an arc-like open stroke
    img = np.full((24, 30), 255, np.uint8)
    import cv2

    cv2.ellipse(img, (15, 20), (11, 12), 0, 200, 340, 0, 2)
    mask = line_mask(img)
    shape = oriented_shape(analyse_path(mask, resolution_m=0.01), start_m=(0.0, 0.2))
    window = (0, 0, 24, 30)
    corridor, blue, red = dye_contours(shape, corridor_px=4.0, window=window)
    fast, fast_ok = vortex_vectors(corridor, blue, red, method="edt")
    slow, slow_ok = vortex_vectors(corridor, blue, red, method="brute")
    # exhaustive reference: every corridor pixel's distance to every dyed pixel
    q = np.argwhere(corridor)
    ties = np.zeros(corridor.shape, bool)
    for colour in (blue, red):
        f = np.argwhere(colour)
        d = np.hypot(q[:, None, 0] - f[None, :, 0], q[:, None, 1] - f[None, :, 1])
        # the distance transform finds a pixel at the exhaustive minimum distance, for every query
        for method in ("edt", "brute"):
            found = nearest_feature(colour, q, method=method)
            np.testing.assert_allclose(np.hypot(*(found - q).T), d.min(axis=1), atol=1e-9)
        s = np.sort(d, axis=1)
        ties[q[:, 0], q[:, 1]] |= np.isclose(s[:, 0], s[:, 1])
    same = ~ties
    assert (fast_ok == slow_ok)[same].all()
    np.testing.assert_allclose(fast[same], slow[same], atol=1e-9)
    assert corridor.sum() > 50 and same.sum() > 0.5 * corridor.sum()


def test_direction_choice_is_validated():
    loop = line_mask(draw_example_shape("circle", size_px=120, line_width_px=3).image)
    line = line_mask(draw_example_shape("line", size_px=120, line_width_px=3).image)
    with pytest.raises(InputError, match="closed.*direction"):
        along_path_field(loop, resolution_m=RES)
    with pytest.raises(InputError, match="closed.*not a start"):
        along_path_field(loop, resolution_m=RES, direction="ccw", start_m=(0, 0))
    with pytest.raises(InputError, match="open.*start point"):
        along_path_field(line, resolution_m=RES)
    with pytest.raises(InputError, match="open.*not a direction"):
        along_path_field(line, resolution_m=RES, direction="cw")
    with pytest.raises(InputError, match="band_m must be a positive"):
        toward_path_field(line, resolution_m=RES, band_m=-0.1)


def test_cw_is_the_reverse_of_ccw():
    loop = line_mask(draw_example_shape("rectangle", size_px=120, line_width_px=4).image)
    a = along_path_field(loop, resolution_m=RES, direction="ccw")
    b = along_path_field(loop, resolution_m=RES, direction="cw")
    both = a.mask & b.mask
    assert both.sum() > 0.95 * a.mask.sum()
    np.testing.assert_allclose(a.vectors[both], -b.vectors[both], atol=1e-4)


def _figure_eight() -> np.ndarray:
    import cv2

    img = np.full((120, 200), 255, np.uint8)
    cv2.circle(img, (70, 60), 35, 0, 4)
    cv2.circle(img, (136, 60), 35, 0, 4)
    return img


def _tee() -> np.ndarray:
    import cv2

    img = np.full((120, 120), 255, np.uint8)
    cv2.line(img, (10, 30), (110, 30), 0, 4)
    cv2.line(img, (60, 30), (60, 110), 0, 4)
    return img


# The two circles of the eight cross at (row 60 -+ 11.7, col 103); the T branches at (30, 60).
@pytest.mark.parametrize(
    ("make", "places"), [(_figure_eight, [(48, 103), (72, 103)]), (_tee, [(30, 60)])]
)
def test_crossing_or_branching_is_refused_with_the_position(make, places):
    mask = line_mask(make())
    with pytest.raises(PathTopologyError, match=r"crosses or branches at pixel \(row") as info:
        along_path_field(mask, resolution_m=0.01, direction="ccw")
    r, c = info.value.pixel
    assert any(abs(r - pr) <= 6 and abs(c - pc) <= 6 for pr, pc in places), (r, c)
    frame = GridFrame(*mask.shape, 0.01)
    np.testing.assert_allclose(info.value.world_m, frame.to_world(r, c), atol=1e-3)
    with pytest.raises(PathTopologyError):
        toward_path_field(mask, resolution_m=0.01)


def test_empty_and_several_lines_are_refused():
    with pytest.raises(InputError, match="no line"):
        toward_path_field(np.zeros((20, 20), bool), resolution_m=0.01)
    two = np.zeros((40, 40), bool)
    two[5:8, 5:30] = True
    two[25:28, 5:30] = True
    with pytest.raises(InputError, match="2 separate lines"):
        toward_path_field(two, resolution_m=0.01)


@pytest.fixture(scope="module")
def transit_fields(aal_data):
    from auranav.fields.path_image import read_path_image

    mask = line_mask(read_path_image(aal_data / "aal" / "transit.png"))
    shape = analyse_path(mask, resolution_m=RES)
    along = along_path_field(mask, resolution_m=RES, direction="ccw", shape=shape)
    toward = toward_path_field(mask, resolution_m=RES, shape=shape)
    return mask, shape, along, toward


def test_transit_every_line_pixel_has_a_ccw_along_vector(transit_fields):
    mask, shape, along, toward = transit_fields
    assert shape.closed
    assert abs(shape.length_m - 9.50) < 0.02
    assert along.mask[mask].all()
    assert toward.mask[mask].all()
    rows, cols = np.nonzero(mask)
    pts = along.frame.to_world(rows, cols)
    centre = pts.mean(axis=0)
    v = along.vectors[rows, cols]
    rel = pts - centre
    # counter-clockwise: the angular momentum about the loop's centre is positive everywhere
    assert ((rel[:, 0] * v[:, 1] - rel[:, 1] * v[:, 0]) > 0).all()


def test_transit_toward_field_aims_at_the_fitted_centre(transit_fields):
    _, _, _, toward = transit_fields
    # bottom straight of the rounded rectangle at y = 1.965 m (DESIGN.md section 4)
    pts = np.array([[2.5, 1.965 + 0.03], [2.5, 1.965 - 0.03], [3.0, 1.965 + 0.01]])
    v = toward.at(pts)
    assert v[0, 1] < 0 and v[1, 1] > 0 and v[2, 1] < 0
    np.testing.assert_allclose(np.abs(v[:, 0]), 0.0, atol=0.05)
