import pytest

from auranav.errors import InputError
from auranav.schemas.config import DriveLaw, MoveRobotConfig, SchemaConfig


def test_presets():
    thesis = SchemaConfig.preset("Thesis")
    assert thesis.move_robot.law is DriveLaw.THESIS
    assert thesis.move_robot.window_s == 0.04
    assert thesis.wait_for_obstacle.stop_ticks == 20000 and thesis.wait_for_obstacle.sensors == (
        3,
        4,
    )
    assert thesis.avoid_obstacle.offset_ticks == 14000
    assert thesis.move_to_target.crossbar_max_ticks == 10000
    assert not thesis.perception.odometry_between_fixes
    default = SchemaConfig.preset("default")
    assert default.move_robot.law is DriveLaw.HEADING
    assert default.perception.odometry_between_fixes


def test_unknown_preset_lists_the_valid_ones():
    with pytest.raises(InputError, match="expected one of: default, thesis"):
        SchemaConfig.preset("fast")


def test_validation_names_the_field():
    with pytest.raises(InputError, match=r"MoveRobotConfig.window_s must be a positive number"):
        MoveRobotConfig(window_s=0.0)
    with pytest.raises(InputError, match="law must be a DriveLaw"):
        MoveRobotConfig(law="thesis")  # type: ignore[arg-type]


def test_overrides():
    cfg = SchemaConfig.preset("thesis").with_overrides({"move_robot": {"speed_scale": 2.0}})
    assert cfg.move_robot.speed_scale == 2.0 and cfg.move_robot.law is DriveLaw.THESIS
    with pytest.raises(InputError, match="unknown move_robot settings"):
        cfg.with_overrides({"move_robot": {"speed": 1}})
    with pytest.raises(InputError, match="unknown schema config part"):
        cfg.with_overrides({"nope": {}})
