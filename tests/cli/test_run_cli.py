import json

import pytest

from auranav.cli import main

SHORT = """
name: short
world: aal
seed: 3
time_limit_s: 120
robots:
  - {name: amiro1, station: Stock 1}
orders:
  - {robot: amiro1, to: Stock 2}
  - {robot: amiro1, to: Atlantis}
"""


def test_unknown_scenario_exits_2_listing_the_builtins(capsys):
    with pytest.raises(SystemExit) as info:
        main(["run", "nowhere"])
    assert info.value.code == 2
    assert "default, thesis_lap, thesis_stock, route_lap, route_stock" in capsys.readouterr().err


def test_json_output_schema_and_unknown_station_fails_with_reason(tmp_path, capsys):
    scenario = tmp_path / "short.yaml"
    scenario.write_text(SHORT)
    code = main(
        [
            "run",
            str(scenario),
            "--json",
            "--log",
            str(tmp_path / "log"),
            "--video",
            str(tmp_path / "v.gif"),
        ]
    )
    out = json.loads(capsys.readouterr().out)
    assert code == 1  # one order failed
    assert set(out) == {
        "orders",
        "collisions",
        "min_separation_m",
        "queue_waits",
        "overtakes",
        "passes",
        "deadlocks",
        "throughput_orders_per_h",
        "activity_s",
        "parked",
        "time_limit_s",
        "sim_time_s",
        "wall_time_s",
        "real_time_factor",
    }
    first, second = out["orders"]
    assert set(first) == {
        "robot",
        "from",
        "to",
        "status",
        "reason",
        "duration_s",
        "mean_xte_mm",
        "max_xte_mm",
    }
    assert (first["from"], first["to"], first["status"]) == ("Stock 1", "Stock 2", "succeeded")
    assert first["mean_xte_mm"] < 2.0
    assert second["status"] == "failed" and "unknown station 'Atlantis'" in second["reason"]
    assert out["collisions"] == 0 and out["sim_time_s"] < 120
    assert set(out["passes"]) == {"count", "largest_offset_m", "list"}
    assert set(out["deadlocks"]) == {"detected", "resolved", "unresolved", "open"}
    assert set(out["activity_s"]["amiro1"]) == {"moving", "following", "queued", "held", "parked"}
    assert out["throughput_orders_per_h"] > 0
    assert (tmp_path / "log" / "tracking.csv").read_text().startswith("time_s,robot,")
    assert json.loads((tmp_path / "log" / "events.json").read_text())["collisions"] == []
    assert (tmp_path / "v.gif").stat().st_size > 0
    assert not list((tmp_path / "log").glob(".auranav-run-*"))


def test_bad_video_suffix_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as info:
        main(["run", "thesis_stock", "--video", "x.avi"])
    assert info.value.code == 2
    assert ".gif or .mp4" in capsys.readouterr().err


def test_robots_beyond_the_world_capacity_are_refused_with_the_capacity(capsys):
    with pytest.raises(SystemExit) as info:
        main(["run", "--robots", "42"])
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert "--robots 42 is beyond the aal world's capacity: 41 robots" in err
    assert "36 on the 9.51 m loop at a 0.26 m headway, 5 on stations" in err


def test_world_check_prints_the_capacity(capsys):
    assert main(["world", "check", "oval"]) == 0
    assert "capacity: 29 robots (26 on the 6.97 m loop" in capsys.readouterr().out
