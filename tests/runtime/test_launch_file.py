"""Launch files: parsing, expansion of 'robot: all', errors naming the file and entry."""

from __future__ import annotations

from pathlib import Path

import pytest

from auranav.errors import InputError
from auranav.runtime.launch_file import load_launch_file
from auranav.runtime.launcher import member_endpoint, node_command
from auranav.runtime.nodes import REALTIME_SCENARIO

pytestmark = pytest.mark.timeout(300)  # loading the AAL scenario takes 17 s under load


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "fleet.yaml"
    path.write_text(text)
    return path


def test_the_shipped_launch_file_expands_one_controller_per_robot() -> None:
    launch = load_launch_file(REALTIME_SCENARIO.parent / "fleet.yaml")
    names = [spec.node_name for spec in launch.nodes_of("local")]
    assert names == [
        "sim",
        "planner",
        "amiro1_controller",
        "amiro2_controller",
        "amiro3_controller",
        "amiro1_sequencer",
        "amiro2_sequencer",
        "amiro3_sequencer",
    ]
    planner = launch.nodes_of("local")[1]
    command = node_command(planner, "tcp/127.0.0.1:7477")
    assert command[1:4] == ["-m", "auranav.cli", "node"]
    assert "--data-dir" in command and command[command.index("--hub") + 1].endswith(":7477")
    assert "--remote-sequencers" in command  # the file has sequencer nodes
    sequencer = launch.nodes_of("local")[-1]
    assert node_command(sequencer, "tcp/127.0.0.1:7477")[4:6] == ["sequencer", "--scenario"]


def test_outage_limit_and_planner_with_its_own_sequencers(tmp_path: Path) -> None:
    path = _write(
        tmp_path,
        "scenario: default\nrobots: 1\noutage_limit_s: 10\n"
        "nodes:\n  - {kind: planner}\n  - {kind: controller, robot: all}\n",
    )
    launch = load_launch_file(path)
    planner = launch.nodes_of("local")[0]
    assert planner.outage_limit_s == 10.0 and not planner.remote_sequencers
    command = node_command(planner, "tcp/127.0.0.1:7477")
    assert command[command.index("--outage-limit") + 1] == "10.0"
    assert "--remote-sequencers" not in command
    bad = _write(tmp_path, "scenario: default\noutage_limit_s: true\nnodes: [{kind: sim}]\n")
    with pytest.raises(
        InputError, match="'outage_limit_s' must be a number, got True"
    ):
        load_launch_file(bad)


def test_machines_and_subsets(tmp_path: Path) -> None:
    path = _write(
        tmp_path,
        "scenario: default\nrobots: 2\nspeed: 2\n"
        "machines:\n  pc: {hub: 'tcp/127.0.0.1:7600', connect: ['tcp/10.0.0.2:7600']}\n"
        "  bot: {}\n"
        "nodes:\n  - {kind: sim, machine: pc}\n"
        "  - {kind: controller, robot: amiro2, schemas: [move_robot], machine: bot}\n",
    )
    launch = load_launch_file(path)
    assert [s.node_name for s in launch.nodes_of("pc")] == ["sim"]
    (bot,) = launch.nodes_of("bot")
    assert bot.node_name == "amiro2_move_robot" and bot.speed == 2.0
    assert launch.machines["pc"].settings.connect == ("tcp/10.0.0.2:7600",)
    assert member_endpoint("tcp/0.0.0.0:7600") == "tcp/127.0.0.1:7600"
    # issue 12: a profile listening beyond loopback without zenoh's TLS and auth is refused
    open_hub = _write(
        tmp_path, "machines:\n  pc: {hub: 'tcp/0.0.0.0:7600'}\nnodes:\n  - {kind: sim}\n"
    )
    with pytest.raises(InputError, match="machine 'pc': a hub listening beyond loopback"):
        load_launch_file(open_hub)
    with pytest.raises(InputError, match="no machine 'x'"):
        launch.nodes_of("x")


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("nodes: []\n", "nodes must be a non-empty list"),
        ("nodes:\n  - {kind: hub}\n", "node 1: kind must be one of"),
        ("nodes:\n  - {kind: controller}\n", "node 1: a controller node needs --robot"),
        ("nodes:\n  - {kind: sim, colour: red}\n", "node 1: unknown key 'colour'"),
        ("nodes:\n  - {kind: sim, machine: moon}\n", "unknown machine 'moon'"),
        ("nodes:\n  - {kind: sim}\n  - {kind: sim}\n", "two nodes are named 'sim'"),
        (
            "nodes:\n  - {kind: controller, robot: amiro1, schemas: [fly]}\n",
            "unknown schema 'fly'",
        ),
        ("robots: 0\nnodes:\n  - {kind: sim}\n", "'robots' must be an integer >= 1, got 0"),
        # issue 12: booleans and strings are not numbers
        ("speed: true\nnodes:\n  - {kind: sim}\n", "'speed' must be a number, got True"),
        ("grace_s: soon\nnodes:\n  - {kind: sim}\n", "'grace_s' must be a number, got 'soon'"),
        ("nodes:\n  - {kind: sim, robot: 3}\n", "node 1: 'robot' must be a string, got 3"),
        ("machines:\n  a: {hub: 'nowhere'}\nnodes:\n  - {kind: sim}\n", "tcp/HOST:PORT"),
        ("- just a list\n", "must be a mapping"),
    ],
)
def test_bad_launch_files(tmp_path: Path, text: str, message: str) -> None:
    with pytest.raises(InputError, match=message) as info:
        load_launch_file(_write(tmp_path, text))
    assert "fleet.yaml" in str(info.value) or "mapping" in str(info.value)


def test_niceness_of_the_hub_and_the_nodes(tmp_path: Path) -> None:
    path = _write(
        tmp_path,
        "scenario: default\nrobots: 1\nnice: -5\n"
        "nodes:\n  - {kind: sim, nice: -10}\n  - {kind: planner}\n",
    )
    launch = load_launch_file(path)
    assert launch.nice == -5
    assert [spec.nice for spec in launch.nodes_of("local")] == [-10, -5]
    bad = _write(tmp_path, "scenario: default\nnodes:\n  - {kind: sim, nice: -30}\n")
    with pytest.raises(InputError, match=r"node 1: nice must be an integer in \[-20, 19\]"):
        load_launch_file(bad)


def test_niced_commands_are_relative_to_our_own_niceness() -> None:
    import os

    from auranav.runtime.processes import niced

    own = os.nice(0)
    assert niced(["x"], None) == ["x"]
    assert niced(["x"], own) == ["x"]
    assert niced(["x"], min(19, own + 3)) == ["nice", "-n", str(min(19, own + 3) - own), "x"]


def test_data_dir_can_be_replaced(tmp_path: Path) -> None:
    launch = load_launch_file(REALTIME_SCENARIO.parent / "fleet.yaml").with_data_dir(tmp_path)
    assert {spec.data_dir for _, spec in launch.nodes} == {tmp_path}


def test_issue_12_a_guarded_machine_profile(tmp_path: Path) -> None:
    from auranav.runtime.launch_file import node_login_env

    for name in ("hub.pem", "hub.key", "ca.pem"):
        (tmp_path / name).write_text("placeholder (parsing only checks that the files exist)")
    users = ["sim", "planner", "amiro1_controller", "amiro2_controller"]
    (tmp_path / "users.txt").write_text("".join(f"{u}:pw-{u}\n" for u in users))
    text = (
        "scenario: default\nrobots: 2\n"
        "machines:\n  lab:\n    hub: 'tls/0.0.0.0:7600'\n    security:\n"
        "      {certificate: hub.pem, private_key: hub.key, root_ca: ca.pem,\n"
        "       credentials: users.txt}\n"
        "nodes:\n  - {kind: sim}\n  - {kind: planner}\n"
        "  - {kind: controller, robot: amiro1, name: amiro1_controller}\n"
        "  - {kind: controller, robot: amiro2, name: amiro2_controller}\n"
    )
    launch = load_launch_file(_write(tmp_path, text))
    security = launch.machines["lab"].settings.security
    assert security is not None
    assert security.publishers["amiro1/cmd_vel"] == ("amiro1_controller",)
    assert security.publishers["*/odom"] == ("sim",)
    env = node_login_env(launch.machines["lab"].settings, "amiro2_controller")
    assert env["AURANAV_ZENOH_USER"] == "amiro2_controller"
    assert env["AURANAV_ZENOH_PASSWORD"] == "pw-amiro2_controller"
    (tmp_path / "users.txt").write_text("sim:x\n")
    with pytest.raises(InputError, match=r"nodes \['planner', .*\] have no user:password line"):
        load_launch_file(_write(tmp_path, text))
    with pytest.raises(InputError, match="needs zenoh's TLS"):
        load_launch_file(
            _write(tmp_path, text.split("    security:")[0] + text.split("users.txt}\n")[1])
        )


def test_parking_is_on_unless_the_launch_file_turns_it_off(tmp_path: Path) -> None:
    nodes = "nodes:\n  - {kind: planner}\n"
    on = load_launch_file(_write(tmp_path, "scenario: default\nrobots: 1\n" + nodes))
    assert on.nodes_of("local")[0].parking
    assert "--no-parking" not in node_command(on.nodes_of("local")[0], "tcp/127.0.0.1:7477")
    off_text = "scenario: default\nrobots: 1\nparking: false\n" + nodes
    off = load_launch_file(_write(tmp_path, off_text))
    planner = off.nodes_of("local")[0]
    assert not planner.parking
    assert "--no-parking" in node_command(planner, "tcp/127.0.0.1:7477")
    bad = _write(tmp_path, "scenario: default\nparking: 'no'\n" + nodes)
    with pytest.raises(InputError, match="parking"):
        load_launch_file(bad)
