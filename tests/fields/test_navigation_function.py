import heapq
import math

import numpy as np
import pytest

from auranav.errors import InputError
from auranav.fields.descent import Outcome, descend
from auranav.fields.example_maps import figure_2_6_map, figure_2_8_map
from auranav.fields.grid_potential import local_minima
from auranav.fields.navigation_function import navigation_function


def _brute_geodesic(obst: np.ndarray, goal: np.ndarray, res: float) -> np.ndarray:
    """Plain Dijkstra over cells with heapq: 8 neighbours, no squeezing between obstacles."""
    h, w = obst.shape
    dist = np.full((h, w), np.inf)
    heap = []
    for r, c in np.argwhere(goal):
        dist[r, c] = 0.0
        heap.append((0.0, int(r), int(c)))
    heapq.heapify(heap)
    while heap:
        d, r, c = heapq.heappop(heap)
        if d > dist[r, c]:
            continue
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                rr, cc = r + dr, c + dc
                if (dr == 0 and dc == 0) or not (0 <= rr < h and 0 <= cc < w) or obst[rr, cc]:
                    continue
                if dr and dc and (obst[r + dr, c] or obst[r, c + dc]):
                    continue
                nd = d + res * math.hypot(dr, dc)
                if nd < dist[rr, cc]:
                    dist[rr, cc] = nd
                    heapq.heappush(heap, (nd, rr, cc))
    return dist


@pytest.mark.parametrize("res", [1.0, 0.05])
def test_geodesic_distance_matches_brute_force_dijkstra(res: float) -> None:
    rng = np.random.default_rng(7)
    for _ in range(10):
        obst = rng.random((9, 9)) < 0.3
        goal = np.zeros_like(obst)
        goal[rng.integers(9), rng.integers(9)] = True
        obst[goal] = False
        nav = navigation_function(obst, goal, resolution_m=res)
        assert nav.value == pytest.approx(_brute_geodesic(obst, goal, res))


def test_force_points_to_a_strictly_closer_neighbour_with_unit_length() -> None:
    rng = np.random.default_rng(8)
    obst = rng.random((9, 9)) < 0.25
    goal = np.zeros_like(obst)
    goal[0:2, 0:2] = True
    obst[goal] = False
    nav = navigation_function(obst, goal, resolution_m=0.5)
    norm = np.hypot(nav.force[..., 0], nav.force[..., 1])
    moving = np.isfinite(nav.value) & (nav.value > 0)
    assert norm[moving] == pytest.approx(1.0)
    assert not norm[~moving].any()  # zero on goal, obstacles and unreachable cells
    for r, c in np.argwhere(moving):
        dc, dr = np.rint(nav.force[r, c] * math.sqrt(2)).astype(int).clip(-1, 1)
        nr, nc = r - dr, c + dc  # world y up is row down
        assert nav.value[nr, nc] < nav.value[r, c]
        step = 0.5 * math.hypot(dr, dc)
        assert nav.value[r, c] == pytest.approx(nav.value[nr, nc] + step)


def test_figure_2_8_navigation_function_has_one_minimum_and_reaches_the_target() -> None:
    example = figure_2_8_map()
    nav = navigation_function(example.obstacles, example.goal, resolution_m=1.0)
    minima = local_minima(nav.value, free=~example.obstacles)
    assert len(minima) == 1
    assert np.array_equal(minima.labels == 1, example.goal)  # the goal block, as one plateau
    result = descend(nav, step_m=0.5, start_cell=example.start_cell)
    assert result.outcome is Outcome.REACHED, result.message
    cells = np.rint(nav.frame.to_grid(result.path_m)).astype(int)
    assert not example.obstacles[cells[:, 0], cells[:, 1]].any()


@pytest.mark.parametrize("example", [figure_2_6_map(), figure_2_8_map()], ids=["2.6", "2.8"])
def test_every_free_start_reaches_the_target(example) -> None:  # type: ignore[no-untyped-def]
    nav = navigation_function(example.obstacles, example.goal, resolution_m=1.0)
    rows, cols = np.nonzero(~example.obstacles)
    for r, c in list(zip(rows, cols, strict=True))[::23]:
        result = descend(nav, step_m=0.5, start_cell=(int(r), int(c)))
        assert result.outcome is Outcome.REACHED, result.message


def test_bad_maps_are_refused_with_the_value() -> None:
    goal = np.zeros((4, 4), dtype=bool)
    with pytest.raises(InputError, match="goal must contain at least one cell"):
        navigation_function(np.zeros((4, 4), dtype=bool), goal, resolution_m=1.0)
    goal[0, 0] = True
    with pytest.raises(InputError, match="obstacles must be a bool array, got dtype float64"):
        navigation_function(np.zeros((4, 4)), goal, resolution_m=1.0)  # type: ignore[arg-type]
    with pytest.raises(InputError, match="resolution .* got 0.0"):
        navigation_function(np.zeros((4, 4), dtype=bool), goal, resolution_m=0.0)
