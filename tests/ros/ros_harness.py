"""The ROS bridge tests' harness: a roscore of their own on a free loopback port, processes.

Skipped with the reason when Debian's ROS 1 is not installed (``.ci/run`` installs it).
Every process is a :class:`~auranav.runtime.processes.ManagedProcess` in its own process
group, stopped by the fixture whatever happened. Generous timeouts: CI shares two cores.
"""

from __future__ import annotations

import json
import os
import shutil
import socket
import time
from collections.abc import Iterator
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
        self.process.stop()


@pytest.fixture
def ros_master(tmp_path: Path) -> Iterator[RosMaster]:
    master = RosMaster(tmp_path / "ros").start()
    try:
        yield master
    finally:
        master.close()


def bridge_process(master: RosMaster, directory: Path, *args: str) -> ManagedProcess:
    """Start ``auranav ros bridge ARGS`` and wait for its READY line."""
    process = ManagedProcess(
        "bridge",
        auranav_command("ros", "bridge", *args),
        env=master.env,
        log_path=directory / "bridge.log",
    )
    process.start()
    try:
        process.wait_for_line(r"^READY ros_bridge", START_TIMEOUT_S)
    except Exception:
        process.stop()
        raise
    return process


def ros_node(master: RosMaster, directory: Path, script: str, *args: str) -> ManagedProcess:
    """Start one of the plain rospy scripts of ``nodes/`` under Debian's Python."""
    env = master.python_env()
    return ManagedProcess(
        script,
        [DEBIAN_PYTHON, str(NODES / script), *args],
        env=env,
        log_path=directory / f"{Path(script).stem}.log",
    ).start()


def json_line(process: ManagedProcess, timeout_s: float) -> dict:
    """Return the first JSON object the process prints (waiting up to ``timeout_s``)."""
    line = process.wait_for_line(r"^\{", timeout_s)
    return json.loads(line)


def wait_exit(process: ManagedProcess, timeout_s: float) -> int:
    deadline = time.monotonic() + timeout_s
    while process.alive() and time.monotonic() < deadline:
        time.sleep(0.1)
    return process.wait(max(1.0, deadline - time.monotonic()))
