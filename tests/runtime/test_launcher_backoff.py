"""The launcher's restart policy on scripted processes (no child processes, times given)."""

from __future__ import annotations

from pathlib import Path

import pytest

from auranav.bus.zenoh_config import ZenohSettings
from auranav.runtime.launch_file import LaunchFile, MachineProfile
from auranav.runtime.launcher import RESTART_BACKOFF_S, STABLE_RUN_S, Launcher, Supervised

pytestmark = pytest.mark.timeout(30)


class _Process:
    """What the launcher reads of a ManagedProcess: exit code, start, READY lines."""

    name = "sim"

    def __init__(self) -> None:
        self.code: int | None = None
        self.starts = 0
        self.ready = False

    def returncode(self) -> int | None:
        return self.code

    def start(self) -> None:
        self.starts += 1
        self.code = None
        self.ready = False

    def find_line(self, pattern: str) -> str | None:
        return "READY sim pid 1" if self.ready else None

    def kill(self) -> None:
        self.code = -9


def _launcher(restart: bool) -> Launcher:
    machine = MachineProfile("local", ZenohSettings(role="hub"))
    return Launcher(
        LaunchFile(Path("x.yaml"), {"local": machine}), "local", log_dir=Path("."), restart=restart
    )


def test_a_dying_node_is_restarted_with_doubling_backoff_reset_after_a_stable_run() -> None:
    launcher = _launcher(restart=True)
    process = _Process()
    node = Supervised(process, started_s=0.0, ready=True)  # type: ignore[arg-type]
    t = 5.0
    waits = []
    for _ in range(7):  # dies at once after every start
        process.code = -9
        launcher._supervise(node, t)
        assert node.restart_at_s is not None
        waits.append(node.restart_at_s - t)
        t = node.restart_at_s
        launcher._supervise(node, t - 0.01)  # not yet
        assert process.starts == len(waits) - 1
        launcher._supervise(node, t)  # now
        assert process.starts == len(waits) and not node.ready
        process.ready = True
        launcher._supervise(node, t + 0.1)
        assert node.ready
    assert waits == [1.0, 2.0, 4.0, 8.0, 16.0, 30.0, 30.0]
    assert RESTART_BACKOFF_S == (1.0, 30.0)
    process.code = 1  # then it runs a while before it dies: the backoff starts afresh
    launcher._supervise(node, t + STABLE_RUN_S + 1.0)
    assert node.restart_at_s == pytest.approx(t + STABLE_RUN_S + 1.0 + 1.0)


def test_a_node_not_ready_in_time_is_killed_and_without_restart_stays_down() -> None:
    launcher = _launcher(restart=False)
    process = _Process()
    node = Supervised(process, started_s=0.0)  # type: ignore[arg-type]
    launcher._supervise(node, 1.0)
    assert process.code is None
    from auranav.runtime.launcher import READY_TIMEOUT_S

    launcher._supervise(node, READY_TIMEOUT_S + 1.0)
    assert process.code == -9  # killed: it never printed READY
    launcher._supervise(node, READY_TIMEOUT_S + 2.0)
    assert node.reported and node.restart_at_s is None and process.starts == 0
