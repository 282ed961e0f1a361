from pathlib import Path

import numpy as np
import pytest
from sim_floors import line_floor, uniform_floor

from auranav.errors import InputError
from auranav.sim.config import NoiseConfig, RateConfig, SimConfig
from auranav.sim.floor_map import TagPosition
from auranav.sim.obstacles import BoxObstacle, CylinderObstacle
from auranav.sim.robot_spec import RobotSpec
from auranav.sim.simulator import AmiroSim
from auranav.sim.tracking_log import TrackingLog

QUIET = SimConfig(noise=NoiseConfig(enabled=False), command_timeout_s=None)


def _scene(config: SimConfig = QUIET, **kwargs: object) -> AmiroSim:
    robots = [
        RobotSpec("a", 0.4, 1.0, 0.0),
        RobotSpec("b", 0.8, 1.0, np.pi),
        RobotSpec("c", 1.2, 0.4, np.pi / 2),
    ]
    return AmiroSim(
        line_floor(),
        robots,
        tags=[TagPosition(1, 1.0, 1.0)],
        obstacles=[
            CylinderObstacle("pole", 1.2, 0.8, 0.03),
            BoxObstacle("crate", 1.6, 1.6, 0.2, 0.1, 0.3),
        ],
        config=config,
        **kwargs,
    )  # type: ignore[arg-type]


def test_gym_api_shapes_and_metadata() -> None:
    sim = _scene()
    assert "rgb_array" in AmiroSim.metadata["render_modes"]
    obs, info = sim.reset(seed=1)
    assert obs["ring"].shape == (3, 8) and obs["ring"].dtype == np.uint16
    assert obs["floor"].shape == (3, 4) and obs["floor"].dtype == np.uint16
    assert obs["odom"].shape == (3, 3) and obs["pose"].shape == (3, 3)
    assert info["updated"] == {"ring", "rfid", "pose"}
    obs, reward, terminated, truncated, info = sim.step({"a": (0.1, 0.0)})
    assert reward == 0.0 and not terminated and not truncated
    assert info["updated"] == frozenset()
    assert sim.render() is None
    with pytest.raises(ValueError):
        obs["ring"][0, 0] = 1  # read-only: a caller cannot corrupt the state


def test_render_rgb_array() -> None:
    sim = _scene(render_mode="rgb_array")
    sim.reset(seed=0)
    picture = sim.render()
    assert picture is not None and picture.shape == (800, 800, 3)
    assert (picture[:, :, 2] > picture[:, :, 0]).any()  # the blue robot discs


def test_head_on_robots_collide_are_reported_and_stopped() -> None:
    sim = _scene()
    sim.reset(seed=0)
    events = []
    terminated = False
    for _ in range(400):
        _, _, terminated, _, info = sim.step({"a": (0.1, 0.0), "b": (0.1, 0.0)})
        events += info["events"]
        if terminated:
            break
    assert terminated
    (event,) = events
    assert event.kind == "robot" and event.robots == ("a", "b")
    # gap 0.4 - 0.099 closes at 0.2 m/s (lag 30 ms): about 1.5 s
    assert 1.4 < event.time_s < 1.6
    assert event.x_m == pytest.approx(0.6, abs=1e-3) and event.y_m == pytest.approx(1.0)
    gap = np.hypot(*(sim.true_pose[0, :2] - sim.true_pose[1, :2]))
    assert 0.099 - 0.003 < gap < 0.099
    before = sim.true_pose
    _, _, _, _, info = sim.step({"a": (0.1, 0.0), "b": (0.1, 0.0)})
    np.testing.assert_array_equal(sim.true_pose[:2], before[:2])  # stopped, not hidden
    assert info["stopped"].tolist() == [True, True, False]
    assert info["events"] == []  # reported once, at the start of the contact


def test_obstacle_and_wall_collisions_continue_policy() -> None:
    config = SimConfig(
        noise=NoiseConfig(enabled=False), command_timeout_s=None, on_collision="continue"
    )
    sim = _scene(config)
    sim.reset(seed=0)
    kinds = []
    for _ in range(800):
        _, _, terminated, _, info = sim.step({"c": (0.2, 0.0)})
        assert not terminated
        kinds += [(e.kind, e.robots, e.other) for e in info["events"]]
    assert ("obstacle", ("c",), "pole") in kinds
    assert ("wall", ("c",), "border") in kinds


def test_box_collision() -> None:
    sim = AmiroSim(
        uniform_floor(255),
        [RobotSpec("a", 0.3, 0.5, 0.0)],
        obstacles=[BoxObstacle("crate", 0.6, 0.5, 0.1, 0.3, 0.0)],
        config=QUIET,
    )
    sim.reset(seed=0)
    for _ in range(300):
        _, _, terminated, _, info = sim.step(np.array([[0.1, 0.0]]))
        if terminated:
            break
    (event,) = info["events"]
    assert event.other == "crate" and event.x_m == pytest.approx(0.55)
    assert sim.true_pose[0, 0] == pytest.approx(0.55 - 0.0495, abs=0.002)


def test_watchdog_stops_a_robot_without_commands() -> None:
    config = SimConfig(noise=NoiseConfig(enabled=False))
    sim = _scene(config)
    sim.reset(seed=0)
    sim.step({"c": (0.1, 0.0)})
    speeds = []
    for _ in range(60):
        obs, *_ = sim.step(None)
        speeds.append(obs["odom_twist"][2, 0])
    # the command of t = 0 holds up to 0.3 s, then the robot coasts down through the lag
    assert speeds[28] == pytest.approx(0.1, abs=1e-4)
    assert speeds[40] < 0.01 and speeds[59] < 1e-4


def test_commands_are_validated() -> None:
    sim = _scene()
    sim.reset(seed=0)
    with pytest.raises(InputError, match="unknown robot 'zz'"):
        sim.step({"zz": (0.1, 0.0)})
    with pytest.raises(InputError, match="got shape"):
        sim.step(np.zeros((2, 2)))
    with pytest.raises(InputError, match="finite"):
        sim.step({"a": (np.nan, 0.0)})


def test_bad_scene_inputs() -> None:
    floor = uniform_floor(255)
    with pytest.raises(InputError, match="off the map"):
        AmiroSim(floor, [RobotSpec("a", 3.0, 0.5)])
    with pytest.raises(InputError, match="unique"):
        AmiroSim(floor, [RobotSpec("a", 0.3, 0.5), RobotSpec("a", 0.6, 0.5)])
    with pytest.raises(InputError, match="robot name"):
        RobotSpec("a/b", 0.3, 0.5)
    with pytest.raises(InputError, match="faster than the step"):
        RateConfig(ring_hz=200.0)
    with pytest.raises(InputError, match="radius_m must be positive"):
        CylinderObstacle("p", 0.1, 0.1, 0.0)
    with pytest.raises(InputError, match="render_mode"):
        AmiroSim(floor, [RobotSpec("a", 0.3, 0.5)], render_mode="human")


def _run(seed: int, steps: int = 50) -> list[dict[str, object]]:
    sim = _scene(SimConfig())
    obs, _ = sim.reset(seed=seed)
    out = [obs]
    commands = np.array([[0.1, 0.2], [0.05, -0.3], [0.08, 0.0]])
    for _ in range(steps):
        obs, *_ = sim.step(commands)
        out.append(obs)
    return out


def test_two_simulators_same_seed_identical_observations() -> None:
    first, second = _run(11), _run(11)
    for a, b in zip(first, second, strict=True):
        assert a.keys() == b.keys()
        for key in a:
            if isinstance(a[key], np.ndarray):
                np.testing.assert_array_equal(a[key], b[key])
            else:
                assert a[key] == b[key]
    other = _run(12)
    assert not np.array_equal(first[-1]["floor"], other[-1]["floor"])


def _write_log(path: Path, seed: int) -> bytes:
    config = SimConfig(noise=NoiseConfig(tracking_log_sd_m=0.001))
    with TrackingLog(path) as log:
        sim = _scene(config, tracking_log=log)
        sim.reset(seed=seed)
        for _ in range(300):
            sim.step(np.array([[0.1, 0.2], [0.05, -0.3], [0.08, 0.0]]))
    return path.read_bytes()


def test_same_seed_same_tracking_log_byte_for_byte(tmp_path: Path) -> None:
    a = _write_log(tmp_path / "a.csv", 4)
    b = _write_log(tmp_path / "b.csv", 4)
    assert a == b
    lines = a.decode().splitlines()
    assert lines[0] == "time_s,robot,x_m,y_m,heading_rad"
    times = sorted({float(line.split(",")[0]) for line in lines[1:]})
    assert len(times) == 46  # 15 Hz over 3 s, t = 0 included
    assert np.diff(times).max() <= 0.07 + 1e-9 and np.diff(times).min() >= 0.06 - 1e-9
    assert _write_log(tmp_path / "c.csv", 5) != a


def test_tracking_log_jsonl_and_no_partial_file(tmp_path: Path) -> None:
    path = tmp_path / "log.jsonl"
    with TrackingLog(path) as log:
        log.append(0.0, ["a"], np.array([[1.0, 2.0, 0.5]]))
    assert path.read_text() == (
        '{"time_s": 0.000, "robot": "a", "x_m": 1.000000, "y_m": 2.000000, '
        '"heading_rad": 0.500000}\n'
    )
    broken = tmp_path / "broken.csv"
    with pytest.raises(RuntimeError), TrackingLog(broken) as log:
        log.append(0.0, ["a"], np.array([[1.0, 2.0, 0.5]]))
        raise RuntimeError("boom")
    assert list(tmp_path.iterdir()) == [path]
    with pytest.raises(InputError, match="csv or jsonl"):
        TrackingLog(tmp_path / "log.txt")
