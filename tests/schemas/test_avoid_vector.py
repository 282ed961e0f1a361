import math

import pytest

from auranav.schemas.avoid_vector import (
    PassingSide,
    avoid_vector_robot,
    avoid_vector_world,
    ring_activation,
)
from auranav.schemas.config import AvoidObstacleConfig, SchemaConfig

PRESETS = [
    SchemaConfig.preset("thesis").avoid_obstacle,
    SchemaConfig.preset("default").avoid_obstacle,
]


def ring(**by_index):
    values = [0.0] * 8
    for key, ticks in by_index.items():
        values[int(key[1:])] = ticks
    return values


def strong(cfg, share=0.6):
    return cfg.offset_ticks + share * (cfg.full_scale_ticks - cfg.offset_ticks)


@pytest.mark.parametrize("cfg", PRESETS)
def test_front_left_obstacle_steers_right_front_right_steers_left(cfg):
    fx, fy = avoid_vector_robot(ring(s3=strong(cfg)), cfg)
    assert fy < 0 and fx > 0
    fx, fy = avoid_vector_robot(ring(s2=strong(cfg), s3=strong(cfg)), cfg)
    assert fy < 0 and fx >= 0
    fx, fy = avoid_vector_robot(ring(s4=strong(cfg)), cfg)
    assert fy > 0 and fx > 0
    fx, fy = avoid_vector_robot(ring(s4=strong(cfg), s5=strong(cfg)), cfg)
    assert fy > 0 and fx >= 0


@pytest.mark.parametrize("cfg", PRESETS)
def test_never_backwards(cfg):
    for s2 in (0.0, strong(cfg, 0.3), cfg.full_scale_ticks):
        for s5 in (0.0, strong(cfg, 0.7), cfg.full_scale_ticks):
            for s3 in (0.0, cfg.full_scale_ticks):
                fx, _ = avoid_vector_robot(ring(s2=s2, s3=s3, s5=s5), cfg)
                assert fx >= 0.0


@pytest.mark.parametrize("cfg", PRESETS)
def test_dead_ahead_prefers_the_left(cfg):
    fx, fy = avoid_vector_robot(ring(s3=strong(cfg), s4=strong(cfg)), cfg)
    assert fy > 0 and fx > 0
    a3 = 1.5 * cfg.alpha_2_mps
    act = ring_activation(strong(cfg), cfg)
    assert fy == pytest.approx((1.5 * a3 - a3) * act * math.sin(cfg.phi_inner_rad))
    assert fx == pytest.approx(cfg.forward_mps + 2.5 * a3 * act * math.cos(cfg.phi_inner_rad))


def test_eq_6_1_lengths_and_ratios_of_the_thesis_preset():
    cfg = SchemaConfig.preset("thesis").avoid_obstacle
    assert cfg.alphas_mps == pytest.approx({2: 0.75, 3: 1.125, 4: 1.6875, 5: 0.75})
    assert cfg.phi_outer_rad == pytest.approx(math.radians(112.5))
    # one sensor at full scale: forward vector plus alpha_4 at +phi_inner
    fx, fy = avoid_vector_robot(ring(s4=65535), cfg)
    assert fx == pytest.approx(0.0025 + 1.6875 * math.cos(math.radians(45)))
    assert fy == pytest.approx(1.6875 * math.sin(math.radians(45)))


def test_readings_below_offset_count_zero_never_negative():
    cfg = SchemaConfig.preset("thesis").avoid_obstacle
    assert ring_activation(5000, cfg) == 0.0
    assert ring_activation(14000, cfg) == 0.0
    assert avoid_vector_robot(ring(s2=5000, s3=5000, s4=5000, s5=5000), cfg) == (
        pytest.approx(cfg.forward_mps),
        0.0,
    )
    assert ring_activation(70000, cfg) == 1.0


def test_world_frame_rotation_with_heading():
    cfg = AvoidObstacleConfig()
    fx, fy = avoid_vector_robot(ring(s3=strong(cfg)), cfg)
    wx, wy = avoid_vector_world(ring(s3=strong(cfg)), math.pi / 2, cfg)
    assert (wx, wy) == pytest.approx((-fy, fx))


def test_default_activation_is_linear_in_distance_thesis_in_ticks():
    from auranav.amiro.ring_sensor import ring_ticks_at

    cfg = SchemaConfig.preset("default").avoid_obstacle
    assert cfg.linear_in_distance
    far, near = cfg.offset_distance_m, cfg.full_scale_distance_m
    assert far > near > 0
    for d in (far - 0.01, 0.5 * (far + near), near + 0.005):
        expected = (far - d) / (far - near)
        assert ring_activation(ring_ticks_at(d), cfg) == pytest.approx(expected, abs=0.02)
    assert ring_activation(ring_ticks_at(far + 0.02), cfg) == 0.0
    assert ring_activation(ring_ticks_at(near - 0.005), cfg) == 1.0
    thesis = SchemaConfig.preset("thesis").avoid_obstacle
    assert not thesis.linear_in_distance
    assert ring_activation(14000 + 0.25 * (65535 - 14000), thesis) == pytest.approx(0.25)


@pytest.mark.parametrize(
    ("values", "match"),
    [
        ({"linear_in_distance": 1}, "linear_in_distance must be true or false"),
        ({"path_yield": 1.0}, r"path_yield must be in \[0, 1\)"),
        ({"path_yield": -0.1}, "path_yield must be a number >= 0"),
        ({"stop_distance_m": 0.03, "release_distance_m": 0.03}, "must exceed stop_distance_m"),
        ({"guard_sensors": (3, 9)}, "guard_sensors must be ring indices 0..7"),
        ({"guard_sensors": ()}, "guard_sensors must be ring indices 0..7"),
        (
            {"side_stop_distance_m": 0.02, "side_release_distance_m": 0.01},
            "side_release_distance_m must exceed side_stop_distance_m",
        ),
        ({"blocked_timeout_s": 0}, "blocked_timeout_s must be a positive number"),
        ({"commit_side": 1}, "commit_side must be true or false"),
        ({"commit_activation": 0.0}, "commit_activation must be a positive number"),
        ({"commit_activation": 1.5}, r"commit_activation must be in \(0, 1\]"),
        ({"commit_release_s": -1.0}, "commit_release_s must be a positive number"),
    ],
)
def test_bad_avoid_settings_fail_with_the_field_name(values, match):
    from auranav.errors import InputError

    with pytest.raises(InputError, match=match):
        AvoidObstacleConfig(**values)


def test_guard_thresholds_from_distances_and_off_switch():
    from auranav.amiro.ring_sensor import ring_ticks_at

    cfg = AvoidObstacleConfig(
        stop_distance_m=0.02,
        release_distance_m=0.03,
        side_stop_distance_m=0.012,
        side_release_distance_m=0.02,
    )
    front, side = cfg.guards
    assert front.sensors == cfg.guard_sensors == (3, 4) and side.sensors == (2, 5)
    assert front.stop_ticks == pytest.approx(ring_ticks_at(0.02))
    assert front.release_ticks == pytest.approx(ring_ticks_at(0.03))
    assert side.stop_ticks == pytest.approx(ring_ticks_at(0.012))
    assert side.release_ticks == pytest.approx(ring_ticks_at(0.02))
    assert front.min_hold_s == side.min_hold_s == 0.0
    assert AvoidObstacleConfig(stop_distance_m=0.0).guards == (side,)
    assert AvoidObstacleConfig(stop_distance_m=0.0, side_stop_distance_m=0.0).guards == ()


def ticks_for(cfg, activation):
    from auranav.amiro.ring_sensor import ring_ticks_at

    far, near = cfg.offset_distance_m, cfg.full_scale_distance_m
    return ring_ticks_at(far - activation * (far - near))


def test_a_committed_side_turns_both_front_vectors_to_it():
    cfg = AvoidObstacleConfig()
    a3, a4 = cfg.alphas_mps[3], cfg.alphas_mps[4]
    # the balance: sensor 3 reads the obstacle nearer, alpha_3 a_3 = alpha_4 a_4, no sideways push
    readings = ring(s3=ticks_for(cfg, 0.6), s4=ticks_for(cfg, 0.4))
    act3, act4 = ring_activation(readings[3], cfg), ring_activation(readings[4], cfg)
    assert act3 == pytest.approx(0.6, abs=0.01) and act4 == pytest.approx(0.4, abs=0.01)
    free_x, free_y = avoid_vector_robot(readings, cfg)
    assert abs(free_y) < 0.1 * (a3 * act3 + a4 * act4) * math.sin(cfg.phi_inner_rad)
    for side in (1.0, -1.0):
        x, y = avoid_vector_robot(readings, cfg, side)
        assert x == pytest.approx(free_x)  # forward part unchanged
        assert y == pytest.approx(side * (a3 * act3 + a4 * act4) * math.sin(cfg.phi_inner_rad))
    # the outer vectors keep their directions
    outer = ring(s2=strong(cfg), s5=strong(cfg, 0.3))
    assert avoid_vector_robot(outer, cfg, 1.0) == avoid_vector_robot(outer, cfg)
    x, y = avoid_vector_robot(readings, cfg, -1.0)
    assert avoid_vector_world(readings, math.pi / 2, cfg, -1.0) == pytest.approx((-y, x))


def test_passing_side_commits_once_clearly_seen_and_frees_after_a_clear_front():
    cfg = AvoidObstacleConfig()
    side = PassingSide(cfg)
    weak = ticks_for(cfg, 0.5 * cfg.commit_activation)
    clear_s = cfg.commit_release_s
    script = [  # time, readings, side after it
        (0.0, ring(s4=weak), 0.0),  # seen, not yet clearly: free (eq. 6.1 as it is)
        (0.1, ring(s3=ticks_for(cfg, cfg.commit_activation + 0.05)), -1.0),  # front-left: right
        (0.2, ring(s4=strong(cfg, 0.9)), -1.0),  # kept, whatever the readings say now
        (0.3, ring(), -1.0),  # clear ...
        (0.3 + 0.5 * clear_s, ring(), -1.0),  # ... not long enough
        (0.3 + 0.6 * clear_s, ring(s5=weak), -1.0),  # seen again: the clear time starts anew
        (0.4 + 0.6 * clear_s, ring(), -1.0),
        (0.4 + 1.5 * clear_s, ring(), -1.0),
        (0.4 + 1.7 * clear_s, ring(), 0.0),  # clear for commit_release_s: free
        (5.0, ring(s3=strong(cfg), s4=strong(cfg)), 1.0),  # dead ahead: the thesis's left
    ]
    for t, readings, expected in script:
        assert side.update(readings, t) == expected, t
    side.reset()
    assert side.side == 0.0
    assert side.update(ring(s4=strong(cfg)), 6.0) == 1.0  # front-right: left


def test_the_thesis_preset_never_commits():
    cfg = SchemaConfig.preset("thesis").avoid_obstacle
    assert not cfg.commit_side
    side = PassingSide(cfg)
    for t in range(5):
        assert side.update(ring(s3=cfg.full_scale_ticks, s4=cfg.full_scale_ticks), float(t)) == 0.0
