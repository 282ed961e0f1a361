import numpy as np
import pytest

from auranav.errors import InputError
from auranav.fields.descent import Outcome, descend
from auranav.fields.example_maps import figure_2_6_map, figure_2_8_map
from auranav.fields.grid_frame import GridFrame
from auranav.fields.grid_potential import PotentialMap, local_minima, potential_map
from auranav.fields.navigation_function import navigation_function
from auranav.fields.potentials import (
    EQ_2_11,
    EQ_2_12,
    InverseDistance,
    LinearAttractive,
    QuadraticAttractive,
)


def _thesis_map(example):  # type: ignore[no-untyped-def]
    return potential_map(
        example.obstacles,
        example.goal,
        resolution_m=example.resolution_m,
        attractive=EQ_2_11,
        repulsive=EQ_2_12,
    )


def test_figure_2_6_has_one_global_minimum_and_the_descent_reaches_the_target() -> None:
    example = figure_2_6_map()
    pmap = _thesis_map(example)
    minima = local_minima(pmap.value, free=~example.obstacles)
    assert len(minima) == 1 and example.goal[tuple(minima.cells[0])]
    result = descend(pmap, step_m=0.5, start_cell=example.start_cell)
    assert result.outcome is Outcome.REACHED, result.message
    assert result.minimum_cell is None
    end = np.rint(pmap.frame.to_grid(result.end_m)).astype(int)
    assert example.goal[end[0], end[1]]
    # the route bends round the block beside the direct line and never touches an obstacle
    cells = np.rint(pmap.frame.to_grid(result.path_m)).astype(int)
    assert not example.obstacles[cells[:, 0], cells[:, 1]].any()
    assert np.all(np.hypot(*np.diff(result.path_m, axis=0).T) == pytest.approx(0.5))
    assert "reached the goal" in result.message


def test_figure_2_8_ends_in_a_local_minimum_that_local_minima_lists() -> None:
    example = figure_2_8_map()
    pmap = _thesis_map(example)
    minima = local_minima(pmap.value, free=~example.obstacles)
    spurious = [tuple(c) for c in minima.cells if not example.goal[tuple(c)]]
    assert len(spurious) >= 2  # "verschiedene lokale Minima"
    result = descend(pmap, step_m=0.5, start_cell=example.start_cell)
    assert result.outcome is Outcome.LOCAL_MINIMUM, result.message
    assert result.minimum_cell in spurious
    end = pmap.frame.to_grid(result.end_m)
    assert np.hypot(*(end - result.minimum_cell)) < 1.5
    assert f"cell {result.minimum_cell}" in result.message
    # the minimum lies in the pocket of the L-shaped wall, below its bar and left of its side
    row, col = result.minimum_cell
    assert 24 <= row <= 33 and 16 <= col <= 27


@pytest.mark.parametrize("step_m", [0.5, 0.2])
def test_outcomes_from_many_starts_agree_with_the_minima_of_the_map(step_m: float) -> None:
    # regression: a slow zig-zag down a narrow valley (e.g. from cell (31, 21) of fig. 2.6) is
    # progress, not an oscillation
    for example in (figure_2_6_map(), figure_2_8_map()):
        pmap = _thesis_map(example)
        listed = {tuple(c) for c in local_minima(pmap.value, free=~example.obstacles).cells}
        starts = np.argwhere(~example.obstacles)[::17].tolist() + [[31, 21], [43, 11]]
        for r, c in starts:
            result = descend(pmap, step_m=step_m, start_cell=(r, c))
            if result.outcome is Outcome.LOCAL_MINIMUM:
                assert result.minimum_cell in listed
            else:
                assert result.outcome in (Outcome.REACHED, Outcome.LEFT_MAP), result.message
        if example.start_cell == (44, 6) and len(listed) == 1:
            assert descend(pmap, step_m=step_m, start_cell=(31, 21)).outcome is Outcome.REACHED


def test_the_same_descent_reaches_the_goal_with_a_smaller_step() -> None:
    example = figure_2_6_map()
    result = descend(_thesis_map(example), step_m=0.1, start_cell=example.start_cell)
    assert result.outcome is Outcome.REACHED, result.message


def test_overshooting_the_goal_for_ever_is_an_oscillation() -> None:
    # the thesis (2.1.1): a constant gradient overshoots the goal; a 1.5 m step over 1 m cells
    # jumps from 0.8 m right of the goal cell centre to 0.7 m left of it and back
    goal = np.zeros((9, 9), dtype=bool)
    goal[4, 4] = True
    pmap = potential_map(
        np.zeros_like(goal), goal, resolution_m=1.0, attractive=LinearAttractive(), repulsive=None
    )
    centre = pmap.frame.to_world(4, 4)
    result = descend(pmap, step_m=1.5, start_m=centre + [0.8, 0.0])
    assert result.outcome is Outcome.OSCILLATION, result.message
    assert result.minimum_cell is None
    assert np.unique(np.round(result.path_m[:, 0] - centre[0], 6)).tolist() == [-0.7, 0.8]
    # the same with a step that lands inside the goal cell
    assert descend(pmap, step_m=1.0, start_m=centre + [0.8, 0.0]).outcome is Outcome.REACHED


def test_a_limit_cycle_is_an_oscillation() -> None:
    # a field that circles the centre at radius 6 cells (tangent plus a pull to the circle)
    frame = GridFrame(21, 21, 0.1)
    rows, cols = np.indices(frame.shape)
    xy = frame.to_world(rows, cols) - frame.to_world(10, 10)
    r = np.hypot(xy[..., 0], xy[..., 1])
    radial = xy / np.where(r > 0, r, 1)[..., None]
    tangent = np.stack([-radial[..., 1], radial[..., 0]], axis=-1)
    force = (tangent + 2.0 * (0.6 - r)[..., None] * radial).astype(np.float32)
    goal = np.zeros(frame.shape, dtype=bool)
    goal[10, 10] = True
    pmap = PotentialMap(frame, r, force, goal, np.zeros_like(goal))
    result = descend(pmap, step_m=0.05, start_m=frame.to_world(10, 4), max_steps=5000)
    assert result.outcome is Outcome.OSCILLATION, result.message
    assert "no new low" in result.message
    radius = np.hypot(*(result.path_m - frame.to_world(10, 10)).T)
    assert radius[50:] == pytest.approx(0.6, abs=0.06)


def test_pushed_off_the_edge_is_left_map() -> None:
    obst = np.zeros((9, 20), dtype=bool)
    obst[:, 15] = True
    goal = np.zeros_like(obst)
    goal[4, 0] = True
    pmap = potential_map(
        obst, goal, resolution_m=0.1, attractive=EQ_2_11, repulsive=InverseDistance(10.0)
    )
    result = descend(pmap, step_m=0.05, start_cell=(4, 17))
    assert result.outcome is Outcome.LEFT_MAP, result.message
    assert not pmap.frame.contains(result.path_m[-1])
    assert pmap.frame.contains(result.path_m[:-1]).all()
    assert result.path_m[-1, 0] >= 2.0  # off the right edge


def test_without_repulsion_the_attraction_pulls_into_the_wall() -> None:
    obst = np.zeros((9, 9), dtype=bool)
    obst[:, 4] = True
    goal = np.zeros_like(obst)
    goal[4, 1] = True
    pmap = potential_map(obst, goal, resolution_m=0.1, attractive=EQ_2_11, repulsive=None)
    result = descend(pmap, step_m=0.05, start_cell=(4, 7))
    assert result.outcome is Outcome.HIT_OBSTACLE, result.message
    end = np.rint(pmap.frame.to_grid(result.end_m)).astype(int)
    assert end.tolist() == [4, 4]


def test_step_limit() -> None:
    example = figure_2_6_map()
    result = descend(_thesis_map(example), step_m=0.5, start_cell=example.start_cell, max_steps=10)
    assert result.outcome is Outcome.STEP_LIMIT and result.steps == 10
    zero = descend(_thesis_map(example), step_m=0.5, start_cell=example.start_cell, max_steps=0)
    assert zero.outcome is Outcome.STEP_LIMIT and zero.steps == 0


def test_a_region_the_navigation_function_cannot_reach_stalls() -> None:
    obst = np.zeros((12, 12), dtype=bool)
    obst[6:11, 6] = obst[6:11, 10] = obst[6, 6:11] = obst[10, 6:11] = True  # a closed box
    goal = np.zeros_like(obst)
    goal[1, 1] = True
    pmap = navigation_function(obst, goal, resolution_m=0.25)
    result = descend(pmap, step_m=0.1, start_cell=(8, 8))
    assert result.outcome is Outcome.STALLED and result.steps == 0, result.message


def test_zero_force_at_a_minimum_is_a_local_minimum() -> None:
    frame = GridFrame(9, 9, 1.0)
    rows, cols = np.indices(frame.shape)
    value = np.hypot(rows - 4.0, cols - 4.0)
    goal = np.zeros(frame.shape, dtype=bool)
    goal[0, 0] = True
    force = np.zeros((9, 9, 2), dtype=np.float32)
    force[0, :] = [-1.0, 0.0]  # somewhere the field is alive, so "zero" has a scale
    pmap = PotentialMap(frame, value, force, goal, np.zeros_like(goal))
    result = descend(pmap, step_m=0.5, start_cell=(4, 5))
    assert result.outcome is Outcome.LOCAL_MINIMUM and result.minimum_cell == (4, 4)


def test_start_on_the_goal_or_on_an_obstacle_ends_at_once() -> None:
    example = figure_2_6_map()
    pmap = _thesis_map(example)
    assert descend(pmap, step_m=0.5, start_cell=(6, 42)).outcome is Outcome.REACHED
    hit = descend(pmap, step_m=0.5, start_cell=(15, 13))
    assert hit.outcome is Outcome.HIT_OBSTACLE and hit.steps == 0


def test_path_is_in_world_coordinates_with_y_up() -> None:
    goal = np.zeros((10, 10), dtype=bool)
    goal[0, 9] = True  # top right
    pmap = potential_map(
        np.zeros_like(goal),
        goal,
        resolution_m=0.2,
        attractive=QuadraticAttractive(),
        repulsive=None,
        origin_m=(5.0, -3.0),
    )
    result = descend(pmap, step_m=0.05, start_m=(5.1, -2.9))  # bottom-left corner
    assert result.outcome is Outcome.REACHED
    assert np.all(np.diff(result.path_m, axis=0) > 0)  # both x and y grow
    assert result.end_m == pytest.approx(pmap.frame.to_world(0, 9), abs=0.15)


def test_bad_arguments_are_refused_with_the_value() -> None:
    example = figure_2_6_map()
    pmap = _thesis_map(example)
    with pytest.raises(InputError, match="step_m must be a positive number of metres, got 0.0"):
        descend(pmap, step_m=0.0, start_cell=(1, 1))
    with pytest.raises(InputError, match="exactly one of start_m"):
        descend(pmap, step_m=0.5)
    with pytest.raises(InputError, match="exactly one of start_m"):
        descend(pmap, step_m=0.5, start_cell=(1, 1), start_m=(1.0, 1.0))
    with pytest.raises(InputError, match=r"start_cell .* 50x50 grid, got \(50, 3\)"):
        descend(pmap, step_m=0.5, start_cell=(50, 3))
    with pytest.raises(InputError, match=r"start_m \(60.0, 1.0\) lies off the map"):
        descend(pmap, step_m=0.5, start_m=(60.0, 1.0))
    with pytest.raises(InputError, match="start_m must be a finite"):
        descend(pmap, step_m=0.5, start_m=(np.nan, 1.0))
    with pytest.raises(InputError, match="max_steps must be a non-negative integer, got -1"):
        descend(pmap, step_m=0.5, start_cell=(1, 1), max_steps=-1)
    with pytest.raises(InputError, match="patience_steps must be an integer >= 1, got 0"):
        descend(pmap, step_m=0.5, start_cell=(1, 1), patience_steps=0)
