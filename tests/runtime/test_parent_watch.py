"""A child started by a ManagedProcess ends when the process that started it is killed."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import pytest
from fleet_harness import process_gone

from auranav.runtime import parent_watch
from auranav.runtime.parent_watch import PARENT_PID_ENV, watch_parent
from auranav.runtime.processes import ManagedProcess


def test_no_watch_without_the_variable(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(PARENT_PID_ENV, raising=False)
    assert watch_parent() is None


def test_no_watch_when_the_named_pid_is_not_the_parent(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(PARENT_PID_ENV, str(os.getppid() + 1))
    assert watch_parent() is None
    assert PARENT_PID_ENV not in os.environ  # grandchildren do not inherit it


def test_a_malformed_variable_is_ignored(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(PARENT_PID_ENV, "not-a-pid")
    assert watch_parent() is None


def test_the_callback_runs_once_the_parent_pid_changes(monkeypatch: pytest.MonkeyPatch) -> None:
    parent = os.getppid()
    monkeypatch.setenv(PARENT_PID_ENV, str(parent))
    looks = iter([parent, parent, parent])
    monkeypatch.setattr(parent_watch.os, "getppid", lambda: next(looks, 1))
    orphaned = threading.Event()
    thread = watch_parent(poll_s=0.001, on_orphaned=orphaned.set)
    assert thread is not None
    assert orphaned.wait(10.0)
    thread.join(10.0)
    assert not thread.is_alive()


CHILD = (
    "from auranav.runtime.parent_watch import watch_parent; import time; "
    "assert watch_parent(poll_s=0.05) is not None; print('READY', flush=True); time.sleep(120)"
)

LAUNCHER = textwrap.dedent(
    f"""
    import sys, time
    from auranav.runtime.processes import ManagedProcess
    child = ManagedProcess("child", [sys.executable, "-c", {CHILD!r}]).start()
    child.wait_for_line("READY", 60.0)
    print(child.pid, flush=True)
    time.sleep(120)
    """
)


def test_a_child_ends_when_its_launcher_is_killed() -> None:
    launcher = subprocess.Popen([sys.executable, "-c", LAUNCHER], stdout=subprocess.PIPE, text=True)
    try:
        assert launcher.stdout is not None
        child_pid = int(launcher.stdout.readline())
        assert not process_gone(child_pid)
        launcher.send_signal(signal.SIGKILL)
        launcher.wait(30.0)
        deadline = time.monotonic() + 30.0
        while not process_gone(child_pid) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert process_gone(child_pid), f"child {child_pid} outlived its killed launcher"
    finally:
        launcher.kill()
        launcher.wait()


def test_a_managed_child_is_told_its_parent() -> None:
    probe = ManagedProcess(
        "probe",
        [sys.executable, "-c", f"import os; print(os.environ['{PARENT_PID_ENV}'], os.getppid())"],
    ).start()
    assert probe.wait(60.0) == 0
    named, actual = probe.output[-1].split()
    assert int(named) == os.getpid() == int(actual)
