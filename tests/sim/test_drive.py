import numpy as np
import pytest
from sim_floors import uniform_floor

from auranav.sim.config import DriveConfig, NoiseConfig, SimConfig
from auranav.sim.drive import advance_wheels, integrate_arc, wheel_targets
from auranav.sim.robot_spec import RobotSpec
from auranav.sim.simulator import AmiroSim

QUIET = SimConfig(
    noise=NoiseConfig(enabled=False),
    drive=DriveConfig(wheel_lag_s=0.0, max_wheel_accel_mps2=1e6),
    command_timeout_s=None,
)


def test_integrate_arc_straight_line_is_exact() -> None:
    pose = np.array([[1.0, 2.0, 0.3]])
    out = integrate_arc(pose, np.array([0.1]), np.array([0.0]), 0.5)
    np.testing.assert_allclose(out[0], [1.0 + 0.05 * np.cos(0.3), 2.0 + 0.05 * np.sin(0.3), 0.3])


def test_integrate_arc_matches_circle_over_many_steps() -> None:
    v, w, dt = 0.1, 0.8, 0.01
    pose = np.array([[0.0, 0.0, 0.0]])
    for _ in range(300):
        pose = integrate_arc(pose, np.array([v]), np.array([w]), dt)
    t = 300 * dt
    r = v / w
    expected = [r * np.sin(w * t), r * (1 - np.cos(w * t))]
    np.testing.assert_allclose(pose[0, :2], expected, atol=1e-12)


def test_wheel_targets_keep_curvature_when_limited() -> None:
    wheels = wheel_targets(np.array([1.0]), np.array([2.0]), wheel_base_m=0.069, max_wheel_mps=0.8)
    assert np.abs(wheels).max() == pytest.approx(0.8)
    v = wheels.mean()
    w = (wheels[0, 1] - wheels[0, 0]) / 0.069
    assert w / v == pytest.approx(2.0)


def test_first_order_lag_mean_is_exact_integral() -> None:
    drive = DriveConfig(wheel_lag_s=0.05, max_wheel_accel_mps2=100.0)
    end, mean = advance_wheels(np.zeros((1, 2)), np.full((1, 2), 0.1), 0.01, drive)
    np.testing.assert_allclose(end, 0.1 * (1 - np.exp(-0.2)))
    np.testing.assert_allclose(mean, 0.1 * (1 - 0.05 / 0.01 * (1 - np.exp(-0.2))))


def test_acceleration_limit_ramps_linearly() -> None:
    drive = DriveConfig(wheel_lag_s=0.0, max_wheel_accel_mps2=1.0)
    end, mean = advance_wheels(np.zeros((1, 2)), np.full((1, 2), 0.5), 0.01, drive)
    np.testing.assert_allclose(end, 0.01)
    np.testing.assert_allclose(mean, 0.005)


def _drive(command: tuple[float, float], seconds: float) -> np.ndarray:
    sim = AmiroSim(
        uniform_floor(255, size_m=4.0, resolution_m=0.02),
        [RobotSpec("a", 2.0, 2.0, 0.0)],
        config=QUIET,
    )
    sim.reset(seed=0)
    for _ in range(int(round(seconds / sim.step_s))):
        sim.step(np.array([command]))
    return sim.true_pose[0]


def test_simulator_straight_line() -> None:
    pose = _drive((0.1, 0.0), 2.0)
    np.testing.assert_allclose(pose, [2.2, 2.0, 0.0], atol=1e-12)


def test_simulator_arc_radius() -> None:
    v, w, t = 0.1, 0.5, 3.0
    pose = _drive((v, w), t)
    r = v / w
    np.testing.assert_allclose(
        pose[:2], [2.0 + r * np.sin(w * t), 2.0 + r * (1 - np.cos(w * t))], atol=1e-12
    )
    np.testing.assert_allclose(pose[2], w * t)


def test_simulator_turn_on_the_spot() -> None:
    pose = _drive((0.0, 1.0), 1.5)
    np.testing.assert_allclose(pose, [2.0, 2.0, 1.5], atol=1e-12)


def test_odometry_drifts_with_scale_error_and_slip() -> None:
    config = SimConfig(command_timeout_s=None)  # default noise: slip sd 1 %, scale sd 0.5 %
    sim = AmiroSim(
        uniform_floor(255, size_m=4.0, resolution_m=0.02),
        [RobotSpec("a", 1.0, 2.0, 0.0)],
        config=config,
    )
    sim.reset(seed=3)
    for _ in range(500):
        obs, *_ = sim.step(np.array([[0.1, 0.0]]))
    drift = np.hypot(*(obs["odom"][0, :2] - sim.true_pose[0, :2]))
    assert 1e-4 < drift < 0.05
    # odometry itself is the nominal integral: 0.5 m straight, lag included
    assert obs["odom"][0, 0] == pytest.approx(1.5, abs=0.005)
