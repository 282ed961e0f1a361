import math

import pytest

from auranav.schemas.config import DriveLaw, MoveRobotConfig, SchemaConfig
from auranav.schemas.drive_law import split_drive

THESIS = SchemaConfig.preset("thesis").move_robot
DEFAULT = SchemaConfig.preset("default").move_robot


def test_thesis_law_straight_ahead_clamps_length_at_1_5():
    v, w = split_drive(0.1, 0.0, 0.0, THESIS)  # 2 units, clamped to 1.5
    assert v == pytest.approx(0.05 * 1.5 * 1.5)
    assert w == pytest.approx(0.0)


def test_thesis_law_45_degrees():
    s = 0.05 / math.sqrt(2)
    v, w = split_drive(s, s, 0.0, THESIS)  # 1 unit at +45 deg
    assert v == pytest.approx(0.05 * 1.0 * (1.5 - 0.5))
    assert w == pytest.approx(1.0 * (math.pi / 4) * (1.75 - 0.5))


def test_thesis_law_sideways_and_backwards_clamp_dphi_at_half_pi():
    v, w = split_drive(0.0, 0.05, 0.0, THESIS)
    assert v == pytest.approx(0.05 * 1.0 * 0.5)
    assert w == pytest.approx((math.pi / 2) * 0.75)
    # facing away: the original still drives forward at half speed (kept in the thesis preset)
    v, w = split_drive(-0.05, -1e-9, 0.0, THESIS)
    assert v == pytest.approx(0.025)
    assert w == pytest.approx(-(math.pi / 2) * 0.75)


def test_thesis_law_uses_heading_and_speed_scale():
    cfg = MoveRobotConfig(law=DriveLaw.THESIS, speed_scale=2.0, period_s=0.04)
    v, w = split_drive(0.0, 0.05, math.pi / 2, cfg)  # heading north, action north
    assert v == pytest.approx(2.0 * 0.05 * 1.0 * 1.5)
    assert w == pytest.approx(0.0, abs=1e-12)


def test_heading_law_saturates_at_nominal_and_adds_curvature():
    v, w = split_drive(0.2, 0.0, 0.0, DEFAULT, curvature_per_m=2.0)
    assert v == pytest.approx(0.1)
    assert w == pytest.approx(0.1 * 2.0)


def test_heading_law_45_degrees():
    v, w = split_drive(0.05, 0.05, 0.0, DEFAULT)
    assert v == pytest.approx(math.hypot(0.05, 0.05) * math.cos(math.pi / 4))
    assert w == pytest.approx(4.0 * math.pi / 4)


def test_heading_law_turns_on_the_spot_when_facing_away():
    for sx, sy in ((0.0, 0.1), (-0.1, 0.0), (-0.1, -0.05)):
        v, w = split_drive(sx, sy, 0.0, DEFAULT)
        assert v == pytest.approx(0.0, abs=1e-15)
        assert abs(w) == pytest.approx(DEFAULT.max_turn_radps)


def test_zero_sum_stops_both_laws():
    assert split_drive(0.0, 0.0, 1.0, THESIS) == (0.0, 0.0)
    assert split_drive(0.0, 0.0, 1.0, DEFAULT) == (0.0, 0.0)


def test_limits_apply():
    cfg = MoveRobotConfig(nominal_speed_mps=1.0, max_speed_mps=0.3, max_turn_radps=0.5)
    v, w = split_drive(0.9, 0.3, 0.0, cfg)
    assert v == pytest.approx(0.3)
    assert w == pytest.approx(0.5)
