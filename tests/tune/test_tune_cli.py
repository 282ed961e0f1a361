"""`auranav tune` end to end on the real stack: a 10-trial study on a short hop at 0.15 m/s."""

from __future__ import annotations

import json
import subprocess
import sys

import optuna
import pytest
import yaml

from auranav.cli import main

HOP = """\
name: hop
world: aal
seed: 1
time_limit_s: 60
robots:
  - {name: amiro1, station: Assembly 1}
orders:
  - {robot: amiro1, to: Assembly 2}
"""


@pytest.mark.slow
def test_ten_trials_improve_on_the_first_and_write_a_preset_run_accepts(tmp_path, capsys):
    scenario = tmp_path / "hop.yaml"
    scenario.write_text(HOP)
    out = tmp_path / "tuned.yaml"
    code = main(
        [
            "tune",
            str(scenario),
            "--trials",
            "10",
            "--speed",
            "0.15",
            "--train-seeds",
            "1",
            "--holdout-seeds",
            "7",
            "--holdout-worlds",
            "1",
            "--seed",
            "0",
            "--out",
            str(out),
        ]
    )
    printed = capsys.readouterr().out
    assert code == 0, printed
    study = optuna.load_study(
        study_name="tune-hop-xte", storage=f"sqlite:///{tmp_path / 'tuned.study.db'}"
    )
    trials = study.get_trials()
    assert len(trials) == 10
    assert trials[0].params["move_robot.heading_gain_per_s"] == 4.0  # the default preset
    best = study.best_trial
    assert best.number > 0 and best.values[0] < trials[0].values[0]
    doc = yaml.safe_load(out.read_text())
    assert doc["name"] == "default"
    assert doc["overrides"]["move_robot"]["nominal_speed_mps"] == 0.15
    assert doc["overrides"]["move_robot"]["heading_gain_per_s"] == pytest.approx(
        best.params["move_robot.heading_gain_per_s"], rel=1e-5
    )
    seeds_table, worlds_table = printed.split("held-out seeds (hop):")[1].split(
        "held-out generated worlds"
    )
    for table in (seeds_table, worlds_table):
        assert "| tuned at 0.15 m/s |" in table and "| default at 0.15 m/s |" in table
    assert "| seed 7 |" in seeds_table and "| gen-1000 |" in worlds_table.splitlines()[1]
    notes = [line for line in out.read_text().splitlines() if line.startswith("# held-out")]
    assert [n.split(":")[0] for n in notes] == ["# held-out seeds"] * 2 + ["# held-out worlds"] * 2
    for picture in ("tuned.history.png", "tuned.importances.png"):
        assert (tmp_path / picture).stat().st_size > 1000
    # the preset file runs: `auranav run --preset FILE`
    done = subprocess.run(
        [sys.executable, "-m", "auranav.cli", "run", str(scenario), "--preset", str(out), "--json"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    summary = json.loads(done.stdout)
    assert [o["status"] for o in summary["orders"]] == ["succeeded"]


def test_bad_options_exit_2_with_one_line(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["tune", "thesis_lap", "--trials", "0", "--out", str(tmp_path / "p.yaml")])
    assert exit_info.value.code == 2
    assert "--trials must be at least 1" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["tune", "thesis_lap", "--trials", "3", "--out", str(tmp_path / "p.txt")])
    assert "--out must name a .yaml" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(
            [
                "tune",
                "thesis_lap",
                "--trials",
                "3",
                "--train-seeds",
                "1,2",
                "--holdout-seeds",
                "2,3",
                "--out",
                str(tmp_path / "p.yaml"),
            ]
        )
    assert "held-out seeds must not be training seeds, both: [2]" in capsys.readouterr().err
    assert not (tmp_path / "p.yaml").exists()
