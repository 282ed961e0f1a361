import argparse

import pytest

from auranav.cli import main
from auranav.errors import InputError, UsageError
from auranav.scenario.spec import parse_scenario
from auranav.schemas.config import DriveLaw, SchemaConfig
from auranav.schemas.preset import load_preset_file, parse_preset


def _scenario_with_preset(preset: str):
    from auranav.commands.run import _scenario

    args = argparse.Namespace(scenario="default", seed=None, preset=preset, robots=None)
    return _scenario(args)


def test_issue_12_preset_file_with_an_enum_override(tmp_path):
    path = tmp_path / "fast.yaml"
    path.write_text("name: default\noverrides:\n  move_robot: {law: thesis, speed_scale: 2}\n")
    preset = load_preset_file(path)
    assert preset.name == "fast (default)"
    assert preset.config.move_robot.law is DriveLaw.THESIS
    assert preset.config.move_robot.speed_scale == 2.0
    assert preset.config.perception == SchemaConfig.preset("default").perception
    scenario = _scenario_with_preset(str(path))
    assert scenario.preset == "fast (default)" and scenario.schema_config == preset.config


def test_a_scenario_names_a_preset_file_relative_to_itself(tmp_path):
    (tmp_path / "p.yml").write_text("name: thesis\n")
    data = {"world": "aal", "robots": [{"name": "a", "station": "Stock 1"}], "preset": "p.yml"}
    s = parse_scenario(data, source=tmp_path / "s.yaml", base=tmp_path)
    assert s.schema_config == SchemaConfig.preset("thesis")


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("name: default\noverrides: {drive: {max_wheel_speed_mps: 1}}\n", "unknown schema config"),
        (
            "name: default\noverrides: {move_robot: {max_speed_mps: true}}\n",
            r"'overrides.move_robot.max_speed_mps' must be a number, got True",
        ),
        (
            "name: default\noverrides: {move_robot: {max_speed_mps: fast}}\n",
            r"'overrides.move_robot.max_speed_mps' must be a number, got 'fast'",
        ),
        ("name: turbo\n", "unknown schema preset 'turbo'"),
        ("overrides: {}\n", "a preset must be a name"),
        ("name: default\nspeed: 1\n", "a preset must be a name"),
        ("name: default\noverrides: [1, 2]\n", "overrides must be a mapping"),
        ("name: [default\n", "not valid YAML"),
    ],
)
def test_bad_preset_files_fail_in_one_line_naming_the_file(tmp_path, text, match):
    path = tmp_path / "p.yaml"
    path.write_text(text)
    with pytest.raises(InputError, match=match) as info:
        load_preset_file(path)
    assert str(info.value).startswith(str(path)) and "\n" not in str(info.value)


def test_preset_option_errors(tmp_path, capsys):
    with pytest.raises(UsageError, match="unknown schema preset 'fast'"):
        _scenario_with_preset("fast")
    with pytest.raises(InputError, match="preset file .* does not exist"):
        _scenario_with_preset(str(tmp_path / "missing.yaml"))
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: default\noverrides: {move_robot: {window_s: slow}}\n")
    assert main(["run", "default", "--preset", str(bad)]) == 1
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "'overrides.move_robot.window_s' must be a number" in err


def test_scenario_preset_mapping_reports_the_key_path(tmp_path):
    data = {
        "world": "aal",
        "robots": [{"name": "a", "station": "Stock 1"}],
        "preset": {"name": "default", "overrides": {"move_robot": {"law": 3}}},
    }
    with pytest.raises(InputError, match=r"s.yaml: 'preset.overrides.move_robot.law' must be one"):
        parse_scenario(data, source=tmp_path / "s.yaml")
    assert parse_preset({"name": "thesis"}, where="x").config == SchemaConfig.preset("thesis")
