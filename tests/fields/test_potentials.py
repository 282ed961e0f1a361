import numpy as np
import pytest

from auranav.errors import InputError
from auranav.fields.potentials import (
    EQ_2_5,
    EQ_2_10,
    EQ_2_11,
    EQ_2_12,
    EQ_9_1,
    EQ_9_2,
    EQ_9_3_PER_PX,
    ConicParabolicAttractive,
    HyperbolicRepulsive,
    InverseDistance,
    LinearAttractive,
    Potential,
    QuadraticAttractive,
    QuadraticRepulsive,
    Turn,
    vortex,
)

ALL = [
    LinearAttractive(0.7),
    QuadraticAttractive(1.3),
    ConicParabolicAttractive(2.0, switch_m=0.6),
    HyperbolicRepulsive(0.4, influence_m=1.1),
    HyperbolicRepulsive(0.4, influence_m=np.inf),
    QuadraticRepulsive(3.0, influence_m=0.9),
    InverseDistance(0.125),
    InverseDistance(-1.0),
]


def test_thesis_formulas_at_sample_points() -> None:
    d = np.array([0.25, 0.5, 1.0, 2.0])
    eta, d0 = 1.0, 0.5
    assert LinearAttractive(eta).value(d) == pytest.approx(eta * d)  # 2.1
    assert LinearAttractive(eta).slope(d) == pytest.approx([eta] * 4)  # 2.2
    assert QuadraticAttractive(eta).value(d) == pytest.approx(eta / 2 * d**2)  # 2.3
    assert QuadraticAttractive(eta).slope(d) == pytest.approx(eta * d)  # 2.4
    hyp = HyperbolicRepulsive(eta, influence_m=d0)
    inside = d <= d0
    assert hyp.value(d) == pytest.approx(np.where(inside, eta / 2 * (1 / d - 1 / d0) ** 2, 0))
    assert hyp.slope(d) == pytest.approx(np.where(inside, eta * (d - d0) / (d0 * d**3), 0))
    quad = QuadraticRepulsive(eta, influence_m=d0)
    assert quad.value(d) == pytest.approx(np.where(inside, eta / 2 * (d - d0) ** 2, 0))
    assert quad.slope(d) == pytest.approx(np.where(inside, eta * (d - d0), 0))
    assert EQ_2_5.value(d) == pytest.approx(d / 450) and EQ_2_11 is EQ_2_5
    assert EQ_2_10.value(d) == pytest.approx(1 / (8 * d)) and EQ_2_12 is EQ_2_10
    assert EQ_9_1.value(d) == pytest.approx(-1 / d)
    assert EQ_9_2.value(d) == pytest.approx(1 / d)
    assert EQ_9_3_PER_PX.value(d) == pytest.approx(d**2 / 250)


def test_repulsion_vanishes_beyond_the_influence_distance() -> None:
    d = np.array([0.9, 0.9000001, 5.0, np.inf])
    for pot in (HyperbolicRepulsive(1.0, influence_m=0.9), QuadraticRepulsive(1.0, 0.9)):
        assert pot.value(d)[1:].tolist() == [0.0, 0.0, 0.0]
        assert pot.slope(d)[1:].tolist() == [0.0, 0.0, 0.0]
        assert pot.value(d)[0] == pytest.approx(0.0, abs=1e-12)  # continuous at d0


def test_singularities_are_infinite_not_nan() -> None:
    assert HyperbolicRepulsive().value(0.0) == np.inf
    assert HyperbolicRepulsive().slope(0.0) == -np.inf
    assert InverseDistance(0.125).value(0.0) == np.inf
    assert InverseDistance(-1.0).value(0.0) == -np.inf


def test_conic_parabolic_is_continuous_in_value_and_slope() -> None:
    pot = ConicParabolicAttractive(2.0, switch_m=0.6)
    eps = 1e-9
    below, above = pot.value([0.6 - eps, 0.6 + eps])
    assert below == pytest.approx(above, abs=1e-8)
    assert pot.slope([0.6 - eps, 0.6 + eps]) == pytest.approx([1.2, 1.2], abs=1e-8)
    assert pot.slope([0.1, 3.0]) == pytest.approx([0.2, 1.2])


@pytest.mark.parametrize("pot", ALL, ids=lambda p: repr(p))
def test_slope_matches_finite_differences_of_value(pot: Potential) -> None:
    d = np.linspace(0.05, 2.0, 40)
    d = d[np.abs(d - getattr(pot, "influence_m", -1)) > 1e-3]
    d = d[np.abs(d - getattr(pot, "switch_m", -1)) > 1e-3]
    h = 1e-6
    numeric = (pot.value(d + h) - pot.value(d - h)) / (2 * h)
    assert pot.slope(d) == pytest.approx(numeric, rel=1e-5, abs=1e-7)


@pytest.mark.parametrize("pot", ALL, ids=lambda p: repr(p))
def test_gradient_vector_matches_finite_differences_in_the_plane(pot: Potential) -> None:
    rng = np.random.default_rng(3)
    feature = np.array([0.2, -0.4])
    points = rng.uniform(-1.5, 1.5, size=(30, 2))
    points = points[np.linalg.norm(points - feature, axis=1) > 0.05]
    h = 1e-6

    def field(p: np.ndarray) -> np.ndarray:
        return pot.value(np.linalg.norm(p - feature, axis=-1))

    numeric = np.stack(
        [
            (field(points + [h, 0]) - field(points - [h, 0])) / (2 * h),
            (field(points + [0, h]) - field(points - [0, h])) / (2 * h),
        ],
        axis=-1,
    )
    d = np.linalg.norm(points - feature, axis=1)
    keep = np.abs(d - getattr(pot, "influence_m", -1)) > 1e-3
    grad = pot.gradient(points - feature)
    assert grad.shape == points.shape
    assert grad[keep] == pytest.approx(numeric[keep], rel=1e-5, abs=1e-7)


def test_gradient_is_zero_on_the_feature_and_has_the_slope_as_length() -> None:
    for pot in ALL:
        assert pot.gradient([0.0, 0.0]).tolist() == [0.0, 0.0]
    offsets = np.array([[3.0, 4.0], [0.0, -0.5]])
    grad = QuadraticAttractive(2.0).gradient(offsets)
    assert np.linalg.norm(grad, axis=1) == pytest.approx([10.0, 1.0])
    assert grad[0] == pytest.approx([6.0, 8.0])  # points away from the goal: force is -grad
    rep = HyperbolicRepulsive(1.0, influence_m=6.0).gradient(offsets)
    assert np.all(np.sum(rep * offsets, axis=1) < 0)  # rises towards the obstacle


def test_vortex_rotates_a_quarter_turn_either_way() -> None:
    v = np.array([[1.0, 0.0], [0.0, 2.0], [3.0, -1.0]])
    ccw = vortex(v)
    assert ccw.tolist() == [[0.0, 1.0], [-2.0, 0.0], [1.0, 3.0]]
    assert vortex(v, Turn.CW).tolist() == [[0.0, -1.0], [2.0, 0.0], [-1.0, -3.0]]
    cross = v[:, 0] * ccw[:, 1] - v[:, 1] * ccw[:, 0]
    assert np.allclose(cross, np.sum(v * v, axis=1))  # +90 deg: positive cross
    assert np.allclose(vortex(vortex(v), Turn.CW), v)


@pytest.mark.parametrize(
    ("build", "match"),
    [
        (lambda: LinearAttractive(0.0), "gain_per_m must be a positive finite number, got 0.0"),
        (lambda: QuadraticAttractive(-1.0), "gain_per_m2 .* got -1.0"),
        (lambda: HyperbolicRepulsive(1.0, influence_m=-0.5), "influence_m .* got -0.5"),
        (lambda: QuadraticRepulsive(1.0, influence_m=np.inf), "influence_m .* got inf"),
        (lambda: HyperbolicRepulsive(np.nan), "gain_m2 .* got nan"),
        (lambda: InverseDistance(0.0), "gain_m must be a finite non-zero number, got 0.0"),
        (lambda: ConicParabolicAttractive(1.0, switch_m=0.0), "switch_m .* got 0.0"),
    ],
)
def test_bad_parameters_are_refused_with_the_value(build, match) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(InputError, match=match):
        build()


def test_bad_arguments_are_refused_with_the_value() -> None:
    with pytest.raises(InputError, match="non-negative metres, got -0.1"):
        LinearAttractive().value([1.0, -0.1])
    with pytest.raises(InputError, match="got nan"):
        QuadraticRepulsive().slope(np.nan)
    with pytest.raises(InputError, match=r"got shape \(4, 3\)"):
        LinearAttractive().gradient(np.zeros((4, 3)))
    with pytest.raises(InputError, match=r"got shape \(2,\)|got shape \(5,\)"):
        vortex(np.zeros(5))
    with pytest.raises(InputError, match="turn must be"):
        vortex(np.zeros((1, 2)), 1)  # type: ignore[arg-type]
