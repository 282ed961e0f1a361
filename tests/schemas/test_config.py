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
    with pytest.raises(
        InputError, match=r"MoveRobotConfig.law must be one of 'thesis' or 'heading', got 'x'"
    ):
        MoveRobotConfig(law="x")  # type: ignore[arg-type]
    # issue 12: an enum takes its YAML string; a boolean is never a number
    assert MoveRobotConfig(law="thesis").law is DriveLaw.THESIS  # type: ignore[arg-type]
    with pytest.raises(InputError, match=r"MoveRobotConfig.speed_scale must be a number, got True"):
        MoveRobotConfig(speed_scale=True)


def test_overrides():
    cfg = SchemaConfig.preset("thesis").with_overrides({"move_robot": {"speed_scale": 2.0}})
    assert cfg.move_robot.speed_scale == 2.0 and cfg.move_robot.law is DriveLaw.THESIS
    with pytest.raises(InputError, match="unknown move_robot settings"):
        cfg.with_overrides({"move_robot": {"speed": 1}})
    with pytest.raises(InputError, match="unknown schema config part"):
        cfg.with_overrides({"nope": {}})


def test_issue_12_overrides_take_yaml_values_and_refuse_wrong_types():
    cfg = SchemaConfig.preset("default").with_overrides(
        {"move_robot": {"law": "thesis"}, "wait_for_obstacle": {"sensors": [3, 4]}}
    )
    assert cfg.move_robot.law is DriveLaw.THESIS and cfg.wait_for_obstacle.sensors == (3, 4)
    for overrides, match in [
        ({"move_robot": {"window_s": True}}, r"'o.move_robot.window_s' must be a number, got True"),
        ({"move_robot": {"window_s": "fast"}}, r"'o.move_robot.window_s' must be a number, got 'f"),
        ({"move_robot": {"law": "nope"}}, r"'o.move_robot.law' must be one of"),
        ({"wait_for_obstacle": {"sensors": [3, True]}}, r"sensors\[1\]' must be an integer"),
        ({"perception": {"odometry_between_fixes": 1}}, r"must be true or false, got 1"),
        ({"move_robot": {"window_s": float("nan")}}, r"must be a finite number, got nan"),
    ]:
        with pytest.raises(InputError, match=match) as info:
            cfg.with_overrides(overrides, where="f.yaml", at="o")
        assert str(info.value).startswith("f.yaml: ") and "\n" not in str(info.value)
