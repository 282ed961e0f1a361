"""ManagedProcess.stop leaves nothing of the child's process group behind."""

from __future__ import annotations

import time

from fleet_harness import process_gone

from auranav.runtime.processes import ManagedProcess


def test_stop_kills_what_an_ended_child_left_in_its_group() -> None:
    child = ManagedProcess("leaver", ["sh", "-c", "sleep 120 & echo LEFT $!; exit 0"]).start()
    line = child.wait_for_line("LEFT", 60.0)
    left_pid = int(line.split()[1])
    child.wait(60.0)  # the shell has ended; its sleep runs on in the group
    assert not process_gone(left_pid)
    child.stop(grace_s=1.0)
    deadline = time.monotonic() + 10.0
    while not process_gone(left_pid) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert process_gone(left_pid)
