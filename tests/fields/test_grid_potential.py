import numpy as np
import pytest

from auranav.errors import InputError
from auranav.fields.grid_frame import GridFrame
from auranav.fields.grid_potential import (
    PotentialMap,
    local_minima,
    nearest_feature,
    potential_map,
)
from auranav.fields.potentials import (
    EQ_2_11,
    EQ_2_12,
    HyperbolicRepulsive,
    QuadraticAttractive,
    QuadraticRepulsive,
)


def _random_grid(rng: np.random.Generator, p: float, shape: tuple[int, int] = (9, 9)) -> np.ndarray:
    return rng.random(shape) < p


def _brute_nearest(features: np.ndarray, dy: float, dx: float) -> np.ndarray:
    h, w = features.shape
    out = np.full((h, w), np.inf)
    for r in range(h):
        for c in range(w):
            for fr, fc in np.argwhere(features):
                out[r, c] = min(out[r, c], np.hypot((r - fr) * dy, (c - fc) * dx))
    return out


@pytest.mark.parametrize("spacing", [1.0, 0.05, (0.03, 0.07), (2.0, 0.5)])
def test_nearest_feature_matches_brute_force(spacing: float | tuple[float, float]) -> None:
    rng = np.random.default_rng(11)
    dy, dx = spacing if isinstance(spacing, tuple) else (spacing, spacing)
    for _ in range(3):
        feats = _random_grid(rng, 0.12)
        feats[rng.integers(9), rng.integers(9)] = True
        near = nearest_feature(feats, spacing_m=spacing)
        assert near.distance_m == pytest.approx(_brute_nearest(feats, dy, dx))
        # the offset has the distance as its norm and points from a feature cell to the cell
        assert np.hypot(near.offset_m[..., 0], near.offset_m[..., 1]) == pytest.approx(
            near.distance_m
        )
        assert feats[near.index[0], near.index[1]].all()
        rows, cols = np.indices(feats.shape)
        assert near.offset_m[..., 0] == pytest.approx((cols - near.index[1]) * dx)
        assert near.offset_m[..., 1] == pytest.approx((near.index[0] - rows) * dy)


def test_nearest_feature_offset_is_world_frame_y_up() -> None:
    feats = np.zeros((5, 5), dtype=bool)
    feats[4, 2] = True  # bottom row
    near = nearest_feature(feats, spacing_m=0.1)
    frame = GridFrame(5, 5, 0.1)
    expected = frame.to_world(0, 0) - frame.to_world(4, 2)
    assert near.offset_m[0, 0] == pytest.approx(expected)
    assert near.offset_m[0, 0, 1] > 0  # the top-left cell lies above the feature


def test_nearest_feature_without_features_is_infinitely_far() -> None:
    near = nearest_feature(np.zeros((3, 4), dtype=bool), spacing_m=1.0)
    assert np.isinf(near.distance_m).all() and not near.offset_m.any()
    assert (near.index == -1).all()


def _continuous_potential(points, goal, obst, frame, att, rep):  # type: ignore[no-untyped-def]
    """Brute force: the potential at world points from every feature cell centre."""
    g = frame.to_world(*np.nonzero(goal))
    o = frame.to_world(*np.nonzero(obst))
    dg = np.min(np.linalg.norm(points[:, None, :] - g[None], axis=2), axis=1)
    do = np.min(np.linalg.norm(points[:, None, :] - o[None], axis=2), axis=1)
    return att.value(dg) + rep.value(do), dg, do, g, o


@pytest.mark.parametrize(
    ("att", "rep", "res"),
    [
        (EQ_2_11, EQ_2_12, 1.0),
        (QuadraticAttractive(3.0), HyperbolicRepulsive(0.01, influence_m=0.3), 0.05),
        (QuadraticAttractive(1.0), QuadraticRepulsive(2.0, influence_m=0.25), 0.1),
    ],
)
def test_potential_map_matches_brute_force_values_and_finite_differences(att, rep, res) -> None:  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(5)
    obst = _random_grid(rng, 0.15)
    goal = np.zeros_like(obst)
    goal[2, 6] = goal[2, 7] = True
    obst[goal] = False
    pmap = potential_map(obst, goal, resolution_m=res, attractive=att, repulsive=rep)
    assert pmap.value.dtype == np.float64 and pmap.force.dtype == np.float32
    rows, cols = np.indices(obst.shape)
    centres = pmap.frame.to_world(rows.ravel(), cols.ravel())
    brute, dg, do, g, o = _continuous_potential(centres, goal, obst, pmap.frame, att, rep)
    assert pmap.value.ravel() == pytest.approx(brute)
    # finite differences where both nearest features are unique and the point is off them
    h = 1e-4 * res

    def unique(d: np.ndarray, feats: np.ndarray) -> np.ndarray:
        all_d = np.linalg.norm(centres[:, None, :] - feats[None], axis=2)
        return np.sum(all_d < d[:, None] + 1e-6 * res, axis=1) == 1

    ok = unique(dg, g) & unique(do, o) & (dg > 0) & (do > 0)
    ok &= np.abs(do - getattr(rep, "influence_m", -1)) > 1e-3 * res
    assert ok.sum() > 20
    p = centres[ok]
    dx = _continuous_potential(p + [h, 0], goal, obst, pmap.frame, att, rep)[0]
    dx -= _continuous_potential(p - [h, 0], goal, obst, pmap.frame, att, rep)[0]
    dy = _continuous_potential(p + [0, h], goal, obst, pmap.frame, att, rep)[0]
    dy -= _continuous_potential(p - [0, h], goal, obst, pmap.frame, att, rep)[0]
    numeric = -np.stack([dx, dy], axis=1) / (2 * h)
    force = pmap.force.reshape(-1, 2)[ok]
    scale = np.abs(numeric).max()
    assert force == pytest.approx(numeric, rel=1e-3, abs=1e-5 * scale)


def test_each_term_is_silent_where_it_has_no_direction_and_singular_values_are_infinite() -> None:
    obst = np.zeros((9, 9), dtype=bool)
    obst[4, 4] = True
    goal = np.zeros_like(obst)
    goal[0, 0] = True
    pmap = potential_map(obst, goal, resolution_m=1.0, attractive=EQ_2_11, repulsive=EQ_2_12)
    assert pmap.value[4, 4] == np.inf
    # on the obstacle cell only the attraction acts (the repulsion has no direction there)
    pull = -EQ_2_11.gradient(pmap.frame.to_world(4, 4) - pmap.frame.to_world(0, 0))
    assert pmap.force[4, 4] == pytest.approx(pull)
    # on the goal cell only the repulsion acts: away from the obstacle, i.e. up-left
    push = -EQ_2_12.gradient(pmap.frame.to_world(0, 0) - pmap.frame.to_world(4, 4))
    assert pmap.force[0, 0] == pytest.approx(push)
    # next to the obstacle the force pushes away from it: the cell right of it gets +x
    assert pmap.force[4, 5, 0] > 0 and abs(pmap.force[4, 5, 1]) < 1 / 450
    # elsewhere both terms add up
    frame = pmap.frame
    both = -EQ_2_11.gradient(frame.to_world(8, 8) - frame.to_world(0, 0))
    both -= EQ_2_12.gradient(frame.to_world(8, 8) - frame.to_world(4, 4))
    assert pmap.force[8, 8] == pytest.approx(both)


def test_no_obstacles_or_no_repulsion_leaves_pure_attraction() -> None:
    goal = np.zeros((6, 7), dtype=bool)
    goal[3, 3] = True
    obst = np.zeros_like(goal)
    a = potential_map(obst, goal, resolution_m=0.5, attractive=EQ_2_11, repulsive=EQ_2_12)
    obst[0, 0] = True
    b = potential_map(obst, goal, resolution_m=0.5, attractive=EQ_2_11, repulsive=None)
    assert np.array_equal(a.value, b.value) and np.array_equal(a.force, b.force)
    assert a.value[3, 5] == pytest.approx(1.0 / 450)  # two cells of 0.5 m


def _brute_minima(value: np.ndarray, free: np.ndarray) -> set[frozenset[tuple[int, int]]]:
    h, w = value.shape
    found: set[frozenset[tuple[int, int]]] = set()
    ok = free & ~np.isnan(value)

    def neighbours(r: int, c: int):  # type: ignore[no-untyped-def]
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                rr, cc = r + dr, c + dc
                if (dr or dc) and 0 <= rr < h and 0 <= cc < w and ok[rr, cc]:
                    yield rr, cc

    for r in range(h):
        for c in range(w):
            if not ok[r, c] or not np.isfinite(value[r, c]) or value[r, c] == np.inf:
                continue
            region = {(r, c)}
            todo = [(r, c)]
            while todo:
                cell = todo.pop()
                for n in neighbours(*cell):
                    if n not in region and value[n] == value[r, c]:
                        region.add(n)
                        todo.append(n)
            rim = {n for cell in region for n in neighbours(*cell)} - region
            if all(value[n] > value[r, c] for n in rim):
                found.add(frozenset(region))
    return found


def test_local_minima_match_brute_force_with_plateaus_masks_and_infinities() -> None:
    rng = np.random.default_rng(2)
    for trial in range(40):
        value = rng.integers(0, 4, size=(9, 9)).astype(float)  # many plateaus
        if trial % 3 == 0:
            value[rng.random((9, 9)) < 0.1] = np.inf
        if trial % 4 == 0:
            value[rng.random((9, 9)) < 0.05] = np.nan
        free = rng.random((9, 9)) > 0.15 if trial % 2 else np.ones((9, 9), dtype=bool)
        minima = local_minima(value, free=free)
        fast = {
            frozenset(map(tuple, np.argwhere(minima.labels == k + 1))) for k in range(len(minima))
        }
        assert fast == _brute_minima(value, free), trial
        for k, (r, c) in enumerate(minima.cells):
            assert minima.labels[r, c] == k + 1
            assert minima.values[k] == value[r, c]
        assert np.all(np.diff(minima.values) >= 0)


def test_local_minima_single_cells_and_a_plateau() -> None:
    value = np.full((7, 7), 5.0)
    value[1, 1] = 1.0
    value[4:6, 3:6] = 2.0  # a flat 2x3 basin counts once, represented by its middle
    value[3, 3] = 4.0
    minima = local_minima(value)
    assert minima.cells.tolist() == [[1, 1], [4, 4]]
    assert minima.values.tolist() == [1.0, 2.0]
    assert (minima.labels == 2).sum() == 6
    none = local_minima(np.zeros((3, 3)))  # one big plateau, the whole map, is one minimum
    assert len(none) == 1
    empty = local_minima(np.arange(9.0).reshape(3, 3), free=np.zeros((3, 3), dtype=bool))
    assert len(empty) == 0 and empty.cells.shape == (0, 2)


def test_bad_grids_are_refused_with_the_value() -> None:
    ok = np.zeros((4, 4), dtype=bool)
    goal = ok.copy()
    goal[1, 1] = True
    kwargs = {"resolution_m": 1.0, "attractive": EQ_2_11, "repulsive": EQ_2_12}
    with pytest.raises(InputError, match="obstacles must be a bool array, got dtype int64"):
        potential_map(np.zeros((4, 4), dtype=np.int64), goal, **kwargs)  # type: ignore[arg-type]
    with pytest.raises(InputError, match=r"goal must have the map's shape \(4, 4\), got shape"):
        potential_map(ok, np.ones((4, 5), dtype=bool), **kwargs)  # type: ignore[arg-type]
    with pytest.raises(InputError, match=r"2-D \(H, W\) grid, got shape \(4,\)"):
        potential_map(np.zeros(4, dtype=bool), goal, **kwargs)  # type: ignore[arg-type]
    with pytest.raises(InputError, match="goal must contain at least one cell"):
        potential_map(ok, ok, **kwargs)  # type: ignore[arg-type]
    with pytest.raises(InputError, match=r"overlap in 1 cells, first \(row, col\) \(1, 1\)"):
        potential_map(goal, goal, **kwargs)  # type: ignore[arg-type]
    with pytest.raises(InputError, match="resolution must be .* got -0.5"):
        potential_map(ok, goal, resolution_m=-0.5, attractive=EQ_2_11, repulsive=None)
    with pytest.raises(InputError, match=r"spacing .* got \(0.1, 0.0\)"):
        nearest_feature(ok, spacing_m=(0.1, 0.0))
    with pytest.raises(InputError, match=r"value must be a non-empty 2-D .* got shape \(3, 3, 2\)"):
        local_minima(np.zeros((3, 3, 2)))
    with pytest.raises(InputError, match=r"force \(4, 4, 2\), got shapes"):
        PotentialMap(GridFrame(4, 4, 1.0), np.zeros((4, 4)), np.zeros((4, 4), np.float32), ok, ok)
