"""``--rosbag``: a run written as a ROS 1 bag through the bridge's mapping, read back by rosbag."""

from __future__ import annotations

import subprocess
from dataclasses import replace
from pathlib import Path

import pytest
import yaml
from ros_harness import requires_ros

from auranav.bus.messages import Odometry
from auranav.cli import main
from auranav.sim.config import SimConfig

RUN_S = 4.0


def test_rosbag_must_name_a_bag_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main(["run", "thesis_stock", "--rosbag", str(tmp_path / "run.mcap")])
    assert exit_info.value.code == 2
    assert "--rosbag must name a .bag file" in capsys.readouterr().err
    assert not list(tmp_path.iterdir())


@requires_ros
@pytest.mark.slow
def test_a_run_as_a_bag_readable_by_rosbag(tmp_path: Path) -> None:
    from auranav.ros.debian_ros import module
    from auranav.ros.rosbag_output import RosbagOutput
    from auranav.scenario.runner import FleetRun
    from auranav.scenario.spec import load_scenario

    scenario = replace(load_scenario("thesis_stock"), time_limit_s=RUN_S)
    fleet = FleetRun(scenario)
    path = tmp_path / "run.bag"
    odoms = []
    fleet.rig.bus.subscribe("/amiro1/odom", Odometry, odoms.append)
    with fleet.recorder([RosbagOutput(path)]):  # the run's one recorder, the bag its output
        fleet.run()
    assert not [p for p in tmp_path.iterdir() if p.name != "run.bag"], "temporary file left"
    info = yaml.safe_load(
        subprocess.run(
            ["rosbag", "info", "--yaml", str(path)],
            capture_output=True,
            text=True,
            timeout=120,
            check=True,
        ).stdout
    )
    counts = {t["topic"]: t["messages"] for t in info["topics"]}
    types = {t["topic"]: t["type"] for t in info["topics"]}
    rates = SimConfig().rates
    assert types["/amiro1/odom"] == "nav_msgs/Odometry"
    assert types["/amiro1/cmd_vel"] == "geometry_msgs/Twist"
    assert types["/amiro1/proximity_ring/values"] == "std_msgs/UInt16MultiArray"
    assert types["/tf"] == "tf2_msgs/TFMessage"
    assert types["/rosout"] == "rosgraph_msgs/Log"  # the recorder's log
    for topic, hz in (
        ("/amiro1/odom", rates.odom_hz),
        ("/amiro1/proximity_floor/values", rates.floor_publish_hz),
        ("/amiro1/proximity_ring/values", rates.ring_hz),
        ("/amiro1/pose", rates.tracking_hz),
    ):
        assert abs(counts[topic] - hz * RUN_S) <= 0.1 * hz * RUN_S + 1, (topic, counts[topic])
    assert info["duration"] == pytest.approx(RUN_S, abs=0.05)
    rosbag = module("rosbag")
    with rosbag.Bag(str(path)) as reader:
        read = [(m, t) for _, m, t in reader.read_messages(topics=["/amiro1/odom"])]
        logs = [(m.name, m.msg) for _, m, _ in reader.read_messages(topics=["/rosout"])]
    # the recorder's log, as the MCAP file's /events has it: order changes and plan states
    assert any(
        source == "mission" and text.startswith("order 1 amiro1 -> ") and text.endswith(": running")
        for source, text in logs
    ), logs[:5]
    assert any(source == "amiro1" and text.startswith("navigate_to") for source, text in logs)
    assert len(read) == len(odoms)
    for (message, t), odom in zip(read, odoms, strict=True):
        assert t.to_sec() == pytest.approx(odom.stamp_s, abs=1e-6)
        assert message.pose.pose.position.x == odom.pose.x_m
