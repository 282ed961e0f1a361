from pathlib import Path

import numpy as np
import pytest
from sim_floors import uniform_floor

from auranav.amiro.ring_sensor import RING_RANGE_M, ring_response_ticks
from auranav.sim.config import NoiseConfig, SimConfig
from auranav.sim.floor_map import TagPosition
from auranav.sim.floor_response import FLOOR_BLACK_TICKS, FLOOR_WHITE_TICKS, floor_shape
from auranav.sim.obstacles import BoxObstacle
from auranav.sim.robot_spec import RobotSpec
from auranav.sim.simulator import AmiroSim

QUIET = SimConfig(noise=NoiseConfig(enabled=False), command_timeout_s=None)
R = 0.0495
CSV = "amiro_robot/sensor_mockup/model_regression/floor_prox_sense_amiro38.csv"
# csv columns WHEEL_LEFT, FRONT_LEFT, FRONT_RIGHT, WHEEL_RIGHT -> our sensors 0..3
CSV_COLUMN_OF_SENSOR = (3, 4, 1, 2)


def test_ring_response_matches_the_fitted_numbers() -> None:
    np.testing.assert_allclose(
        ring_response_ticks([0.01, 0.05, 0.10]), [9410.75, 360.83, 78.02], atol=0.01
    )
    assert ring_response_ticks(0.05, np.deg2rad(30.0)) == pytest.approx(
        (0.9427 / 0.05**2 - 16.25) * abs(np.cos(1.2365 * np.deg2rad(30.0)))
    )
    assert ring_response_ticks(0.05, np.deg2rad(80.0)) == 0.0
    assert ring_response_ticks(RING_RANGE_M + 1e-3) == 0.0
    assert ring_response_ticks(0.001) == 65535.0


def _ring_with_wall(gap_m: float, config: SimConfig = QUIET, seed: int = 0) -> AmiroSim:
    """Robot whose sensor 3 axis points along +x at a box face ``gap_m`` ahead."""
    heading = -np.deg2rad(22.5)
    face_x = 0.5 + R + gap_m
    box = BoxObstacle("wall", face_x + 0.1, 0.5, 0.2, 0.6)
    sim = AmiroSim(
        uniform_floor(255), [RobotSpec("a", 0.5, 0.5, heading)], obstacles=[box], config=config
    )
    sim.reset(seed=seed)
    return sim


@pytest.mark.parametrize("gap_m", [0.01, 0.03, 0.05, 0.10, 0.2])
def test_ring_reads_a_box_face_on_axis_as_the_formula(gap_m: float) -> None:
    sim = _ring_with_wall(gap_m)
    obs, _ = sim.reset(seed=0)
    assert obs["ring"][0, 3] == round(float(ring_response_ticks(gap_m)))


def test_ring_sees_another_robot_as_a_cylinder() -> None:
    gap = 0.04
    axis = np.deg2rad(67.5)  # sensor 2 of robot a (heading 0)
    origin = np.array([0.5 + R * np.cos(axis), 0.5 + R * np.sin(axis)])
    other = origin + (gap + R) * np.array([np.cos(axis), np.sin(axis)])
    sim = AmiroSim(
        uniform_floor(255),
        [RobotSpec("a", 0.5, 0.5, 0.0), RobotSpec("b", other[0], other[1], 0.0)],
        config=QUIET,
    )
    obs, info = sim.reset(seed=0)
    assert info["events"] == []
    assert obs["ring"][0, 2] == round(float(ring_response_ticks(gap)))
    assert obs["ring"][0, 6] == 0  # facing away, nothing in range


def test_ring_noise_has_the_measured_sd() -> None:
    config = SimConfig(command_timeout_s=None)
    sim = _ring_with_wall(0.05, config, seed=1)
    values = []
    for _ in range(2000):
        obs, *_ = sim.step(np.zeros((1, 2)))
        values.append(int(obs["ring"][0, 3]))
    values_arr = np.unique(np.asarray(values), return_counts=False)
    assert values_arr.size > 5
    samples = np.asarray(values[::4], dtype=float)  # one per ring update (25 Hz of 100 Hz)
    assert samples.mean() == pytest.approx(360.83, abs=0.6)
    assert samples.std() == pytest.approx(4.6, rel=0.12)


def test_ring_reads_the_map_border_as_a_wall() -> None:
    heading = -np.deg2rad(22.5)
    sim = AmiroSim(uniform_floor(255), [RobotSpec("a", 1.0 - R - 0.06, 0.5, heading)], config=QUIET)
    obs, _ = sim.reset(seed=0)
    assert obs["ring"][0, 3] == round(float(ring_response_ticks(0.06)))


@pytest.mark.parametrize("gray", [0, 64, 128, 140, 200, 255])
def test_floor_noise_free_values_follow_the_fitted_response(gray: int) -> None:
    sim = AmiroSim(uniform_floor(gray), [RobotSpec("a", 0.5, 0.5, 1.0)], config=QUIET)
    obs, _ = sim.reset(seed=0)
    b = np.asarray(FLOOR_BLACK_TICKS)
    w = np.asarray(FLOOR_WHITE_TICKS)
    np.testing.assert_array_equal(obs["floor"][0], np.rint(b + (w - b) * floor_shape(gray)))


def test_floor_shape_saturates_above_gray_150() -> None:
    assert floor_shape(0) == 0.0
    assert floor_shape(160) == 1.0
    assert floor_shape(255) == 1.0
    assert 0.3 < floor_shape(128) < 0.6
    assert np.all(np.diff(floor_shape(np.arange(256))) >= 0)


def _simulated_means(gray: int, seed: int = 5) -> np.ndarray:
    config = SimConfig(noise=NoiseConfig(floor_gain_spread_sd=0.0), command_timeout_s=None)
    sim = AmiroSim(uniform_floor(gray), [RobotSpec("a", 0.5, 0.5, 0.0)], config=config)
    sim.reset(seed=seed)
    rows = [sim.step(None)[0]["floor"][0] for _ in range(400)]
    return np.mean(rows, axis=0)


def test_floor_matches_the_measured_data(aal_data: Path) -> None:
    data = np.loadtxt(aal_data / CSV, delimiter=",", skiprows=1)
    gray = data[:, 0]
    black = _simulated_means(0)
    white = _simulated_means(255)
    mid = _simulated_means(128)
    all_mid = data[gray == 128, 1:]
    for sensor, column in enumerate(CSV_COLUMN_OF_SENSOR):
        measured_black = data[gray == 0, column]
        measured_white = data[gray >= 160, column]  # the saturated plateau
        assert measured_black.min() <= black[sensor] <= measured_black.max()
        assert measured_white.min() <= white[sensor] <= measured_white.max()
        # mid gray: within the spread of the robot's four sensors
        assert all_mid.min() <= mid[sensor] <= all_mid.max()
        # and near this sensor's own mean: one shape is shared by all four sensors, whose
        # measured curves differ by up to 0.06 of the black-white span at gray 128 (WHEEL_RIGHT)
        assert mid[sensor] == pytest.approx(data[gray == 128, column].mean(), rel=0.12)
    assert 4500 < black.min() and black.max() < 5400
    assert 31000 < white.min() and white.max() < 43000


def test_floor_reads_the_line_under_the_front_sensors() -> None:
    from sim_floors import line_floor

    sim = AmiroSim(line_floor(), [RobotSpec("a", 1.0, 1.0, 0.0)], config=QUIET)
    obs, _ = sim.reset(seed=0)
    front_right, wheel_right, wheel_left, front_left = obs["floor"][0]
    assert front_right < 8000 and front_left < 8000  # 3.5 mm off the centre of a 2 cm line
    assert wheel_right > 30000 and wheel_left > 30000


def test_rfid_reads_at_009_not_at_011() -> None:
    tags = [TagPosition(7, 0.59, 0.5), TagPosition(8, 0.5, 0.61), TagPosition(9, 0.5, 0.45)]
    sim = AmiroSim(uniform_floor(255), [RobotSpec("a", 0.5, 0.5, 0.0)], tags=tags, config=QUIET)
    obs, _ = sim.reset(seed=0)
    assert obs["rfid"] == ((9, 7),)  # nearest first; tag 8 at 0.11 m is out of range
