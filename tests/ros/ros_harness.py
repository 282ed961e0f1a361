"""The ROS bridge tests' harness: a roscore of their own on a free loopback port, processes.

Skipped with the reason when Debian's ROS 1 is not installed (``.ci/run`` installs it).
Every process is a :class:`~auranav.runtime.processes.ManagedProcess` in its own process
group, started through :meth:`RosMaster.start_process`: the ``ros_master`` fixture's finalizer
stops (SIGTERM, then SIGKILL to the whole group) every one of them, then the roscore, whatever
happened: a test that fails half-way, even in a helper's READY wait, leaves nothing running.
Generous timeouts: CI shares two cores.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import signal
import socket
import subprocess
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

from auranav.ros.debian_ros import ros_available
from auranav.runtime.processes import ManagedProcess, auranav_command

NODES = Path(__file__).parent / "nodes"
"""The rospy scripts the tests run (plain ROS nodes)."""
DEBIAN_PYTHON = "/usr/bin/python3"
"""Debian's interpreter, which the plain rospy nodes run under."""
START_TIMEOUT_S = 180.0
"""Real seconds a process may take to come up on a loaded machine."""

_reason = ros_available() or (None if shutil.which("roscore") else "roscore not on PATH")
requires_ros = pytest.mark.skipif(_reason is not None, reason=f"ROS 1 unavailable: {_reason}")
"""Mark of every test that needs ROS 1 (skipped with the reason otherwise)."""


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class RosMaster:
    """A roscore on a free loopback port and the environment that reaches it."""

    def __init__(self, home: Path) -> None:
        self.port = free_port()
        self.uri = f"http://127.0.0.1:{self.port}"
        home.mkdir(parents=True, exist_ok=True)
        self.env = {
            "ROS_MASTER_URI": self.uri,
            "ROS_IP": "127.0.0.1",
            "ROS_HOME": str(home),
            "ROS_LOG_DIR": str(home / "log"),
            "AURANAV_ROS_MSG_CACHE": str(home / "msgs"),
        }
        self._msgs_dir: str | None = None
        self.children: list[ManagedProcess] = []
        """Every process started through :meth:`start_process` (stopped by :meth:`close`)."""
        self.process = ManagedProcess(
            "roscore",
            ["roscore", "-p", str(self.port)],
            env=self.env,
            log_path=home / "roscore.log",
        )

    def start(self) -> RosMaster:
        self.process.start()
        self.process.wait_for_line("started core service", START_TIMEOUT_S)
        return self

    def start_process(
        self,
        name: str,
        argv: list[str],
        directory: Path,
        *,
        env: dict[str, str] | None = None,
        nice: int | None = None,
    ) -> ManagedProcess:
        """Start a child (logged to ``directory/NAME.log``) that :meth:`close` stops for sure."""
        process = ManagedProcess(
            name,
            argv,
            env=self.env if env is None else env,
            log_path=directory / f"{name}.log",
            nice=nice,
        )
        self.children.append(process)
        return process.start()

    def python_env(self) -> dict[str, str]:
        """The environment of a plain rospy node (auranav_msgs on PYTHONPATH)."""
        if self._msgs_dir is None:
            self._msgs_dir = self.run_auranav("ros", "msgs").strip().splitlines()[-1]
        return {**self.env, "PYTHONPATH": self._msgs_dir}

    def run_auranav(self, *args: str, timeout_s: float = START_TIMEOUT_S) -> str:
        import subprocess

        done = subprocess.run(
            auranav_command(*args),
            env={**os.environ, **self.env},
            capture_output=True,
            text=True,
            timeout=timeout_s,
            check=True,
        )
        return done.stdout

    def close(self) -> None:
        """Stop every child (newest first: clients before the bridge), then the roscore."""
        try:
            for child in reversed(self.children):
                child.stop()
                kill_group(child)
        finally:
            self.process.stop()
            kill_group(self.process)


def kill_group(process: ManagedProcess) -> None:
    """SIGKILL whatever is left of a stopped child's process group (its own children)."""
    if process.pid is None:
        return
    try:
        os.killpg(process.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass  # the group is gone


@contextmanager
def running_master(home: Path) -> Iterator[RosMaster]:
    """A started roscore; stops it and every child started through it, whatever happens."""
    master = RosMaster(home)
    try:
        yield master.start()
    finally:
        master.close()


@pytest.fixture
def ros_master(tmp_path: Path) -> Iterator[RosMaster]:
    with running_master(tmp_path / "ros") as master:
        yield master


def bridge_process(
    master: RosMaster, directory: Path, *args: str, nice: int | None = None
) -> ManagedProcess:
    """Start ``auranav ros bridge ARGS`` and wait for its READY line."""
    process = master.start_process(
        "bridge", auranav_command("ros", "bridge", *args), directory, nice=nice
    )
    process.wait_for_line(r"^READY ros_bridge", START_TIMEOUT_S)
    return process


def ros_node(master: RosMaster, directory: Path, script: str, *args: str) -> ManagedProcess:
    """Start one of the plain rospy scripts of ``nodes/`` under Debian's Python."""
    return master.start_process(
        Path(script).stem,
        [DEBIAN_PYTHON, str(NODES / script), *args],
        directory,
        env=master.python_env(),
    )


ROBOT = "amiro1"
TOPIC_TYPES = {
    f"/{ROBOT}/cmd_vel": "geometry_msgs/Twist",
    f"/{ROBOT}/odom": "nav_msgs/Odometry",
    f"/{ROBOT}/pose": "geometry_msgs/PoseStamped",
    f"/{ROBOT}/proximity_ring/values": "std_msgs/UInt16MultiArray",
    f"/{ROBOT}/proximity_floor/values": "std_msgs/UInt16MultiArray",
    f"/{ROBOT}/rfid_tag_list": "std_msgs/UInt32MultiArray",
    f"/{ROBOT}/plan_state": "auranav_msgs/PlanState",
    f"/{ROBOT}/call_move_to_target/goal": "auranav_msgs/LegSchemaActionGoal",
    f"/{ROBOT}/call_move_robot/goal": "auranav_msgs/SchemaActionGoal",
    "/clock": "rosgraph_msgs/Clock",
    "/tf": "tf2_msgs/TFMessage",
}


def rostopic(master: RosMaster, *args: str) -> str:
    """Return what ``rostopic ARGS`` prints."""
    done = subprocess.run(
        ["rostopic", *args],
        env={**os.environ, **master.python_env()},
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
    )
    return done.stdout


def published_types(listing: str) -> dict[str, str]:
    """Topic -> type of the topics `rostopic list -v` lists (published and subscribed)."""
    found = {}
    for line in listing.splitlines():
        match = re.match(r"\s*\* (\S+) \[(\S+)\]", line)
        if match:
            found[match.group(1)] = match.group(2)
    return found


def rosservice_list(master: RosMaster) -> set[str]:
    """Return the services ``rosservice list`` names."""
    done = subprocess.run(
        ["rosservice", "list"],
        env={**os.environ, **master.env},
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
    )
    return set(done.stdout.split())


def check_probe_report(report: dict) -> None:
    """Check ``topic_probe.py``'s report: sensor rates within 10 % of the simulator's, frames."""
    from auranav.sim.config import SimConfig

    rates = SimConfig().rates
    expected = {
        f"/{ROBOT}/odom": rates.odom_hz,
        f"/{ROBOT}/pose": rates.tracking_hz,
        f"/{ROBOT}/proximity_ring/values": rates.ring_hz,
        f"/{ROBOT}/proximity_floor/values": rates.floor_publish_hz,
        f"/{ROBOT}/rfid_tag_list": rates.rfid_hz,
        "/tf": rates.odom_hz,
    }
    for topic, hz in expected.items():
        measured = report["rates_hz"][topic]
        assert abs(measured - hz) <= 0.1 * hz, f"{topic}: {measured:.2f} Hz, expected {hz} Hz"
    assert report["odom_frames"] == [f"{ROBOT}/odom", f"{ROBOT}/base_link"]
    assert report["tf_frames"] == [f"{ROBOT}/odom", f"{ROBOT}/base_link"]
    assert report["pose_frame"] == "map"
    assert report["ring_len"] == 8 and report["floor_len"] == 4


def check_leg_to_gateway(report: dict) -> None:
    """Check ``schema_client.py 1000 2000``'s report: move_to_target ended at 1002 (ASCEND)."""
    assert report["state_code"] == 3, report  # actionlib_msgs/GoalStatus.SUCCEEDED
    assert report["success"] is True
    assert report["event"] == "ascend" and report["tag_id"] == 1002, report
    assert report["next_leg_key"], report


def check_cancelled_order(report: dict) -> None:
    """Check ``order_cancel.py``'s report: cancelled while running, once; unknown id refused."""
    assert report["before"] == "running", report
    assert report["cancelled"] == "cancelled" and "test" in report["reason"], report
    assert report["again"] == "cancelled" and report["final"] == "cancelled", report
    assert "9999" in report["unknown"], report


def json_line(process: ManagedProcess, timeout_s: float) -> dict:
    """Return the first JSON object the process prints (waiting up to ``timeout_s``)."""
    line = process.wait_for_line(r"^\{", timeout_s)
    return json.loads(line)


def wait_exit(process: ManagedProcess, timeout_s: float) -> int:
    deadline = time.monotonic() + timeout_s
    while process.alive() and time.monotonic() < deadline:
        time.sleep(0.1)
    return process.wait(max(1.0, deadline - time.monotonic()))
