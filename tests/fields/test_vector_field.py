from __future__ import annotations

import numpy as np
import pytest

from auranav.errors import InputError
from auranav.fields.grid_frame import GridFrame
from auranav.fields.vector_field import VectorField


def _field() -> VectorField:
    frame = GridFrame(6, 8, 0.5, (1.0, 2.0))
    v = np.zeros((6, 8, 2), np.float32)
    mask = np.zeros((6, 8), bool)
    mask[2:5, 1:6] = True
    rows, cols = np.nonzero(mask)
    v[rows, cols, 0] = cols  # vx grows with x
    v[rows, cols, 1] = 1.0
    return VectorField(v, mask, frame)


def test_nearest_and_bilinear_sampling_at_cell_centres_and_between():
    f = _field()
    centre = f.frame.to_world(3, 2)
    np.testing.assert_allclose(f.at(centre), [2.0, 1.0])
    np.testing.assert_allclose(f.at(centre, method="nearest"), [2.0, 1.0])
    between = (f.frame.to_world(3, 2) + f.frame.to_world(3, 3)) / 2
    np.testing.assert_allclose(f.at(between), [2.5, 1.0])
    np.testing.assert_allclose(f.at(between + [0.01, 0], method="nearest"), [3.0, 1.0])


def test_bilinear_renormalises_at_the_mask_edge_and_is_zero_outside():
    f = _field()
    # between the masked cell (3, 1) and the unmasked (3, 0): keeps the masked value
    p = f.frame.to_world(3, 1) * 0.6 + f.frame.to_world(3, 0) * 0.4
    np.testing.assert_allclose(f.at(p), [1.0, 1.0])
    outside = np.array([[0.0, 0.0], [100.0, 3.0], f.frame.to_world(0, 0)])
    np.testing.assert_array_equal(f.at(outside), 0.0)
    assert not f.contains(outside).any()
    assert f.contains(f.frame.to_world(3, 3))


def test_cropped_field_samples_identically():
    f = _field()
    c = f.cropped(margin_px=1)
    assert c.vectors.shape == (5, 7, 2)
    rng = np.random.default_rng(3)
    pts = rng.uniform([1.0, 2.0], [5.0, 5.0], size=(200, 2))
    np.testing.assert_allclose(c.at(pts), f.at(pts))
    np.testing.assert_array_equal(c.contains(pts), f.contains(pts))
    assert c.nbytes < f.nbytes


def test_bad_shapes_are_refused():
    f = _field()
    with pytest.raises(InputError, match="points must have shape"):
        f.at(np.zeros((3, 3)))
    with pytest.raises(InputError, match="does not match"):
        VectorField(np.zeros((2, 2, 2)), np.zeros((3, 2), bool), GridFrame(2, 2, 1.0))
    with pytest.raises(InputError, match="empty field"):
        VectorField(np.zeros((2, 2, 2)), np.zeros((2, 2), bool), GridFrame(2, 2, 1.0)).cropped()


def test_single_point_fast_path_matches_the_vectorised_path() -> None:
    from auranav.fields.grid_frame import GridFrame
    from auranav.fields.vector_field import VectorField

    rng = np.random.default_rng(7)
    vectors = rng.normal(size=(12, 9, 2)).astype(np.float32)
    mask = rng.random((12, 9)) > 0.3
    vectors[~mask] = 0.0
    field = VectorField(vectors, mask, GridFrame(12, 9, 0.01, (0.2, -0.1)))
    points = rng.uniform([0.18, -0.12], [0.31, 0.03], size=(400, 2))
    for method in ("bilinear", "nearest"):
        many = field.at(points, method=method)
        one = np.array([field.at(p, method=method) for p in points])
        assert np.allclose(many, one, atol=1e-6), method
        assert np.any(np.abs(one) > 0)


def test_plain_float_samplers_match_the_array_paths() -> None:
    rng = np.random.default_rng(11)
    vectors = rng.normal(size=(12, 9, 2)).astype(np.float32)
    mask = rng.random((12, 9)) > 0.3
    vectors[~mask] = 0.0
    field = VectorField(vectors, mask, GridFrame(12, 9, 0.01, (0.2, -0.1)))
    points = rng.uniform([0.18, -0.12], [0.31, 0.03], size=(400, 2))
    many = field.at(points)
    inside = field.contains(points)
    for p, expected, on in zip(points, many, inside, strict=True):
        x, y = float(p[0]), float(p[1])
        got = field.at_xy(x, y)
        assert isinstance(got, tuple) and all(isinstance(v, float) for v in got)
        assert np.allclose(got, expected, atol=1e-6)
        assert np.array_equal(field.at((x, y)), np.array(got))
        assert field.contains_xy(x, y) is bool(on)
    assert field.at_xy(float("nan"), 0.0) == (0.0, 0.0)
    assert field.contains_xy(0.0, float("nan")) is False
    assert 0 < inside.sum() < len(points)
