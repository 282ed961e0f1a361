"""ManagedProcess.stop leaves nothing of the child's process group behind."""

from __future__ import annotations

import os
import time
from pathlib import Path

from auranav.runtime.processes import ManagedProcess


def _gone(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    return state == "Z"  # ended, waiting for init to reap it


def test_stop_kills_what_an_ended_child_left_in_its_group() -> None:
    child = ManagedProcess("leaver", ["sh", "-c", "sleep 120 & echo LEFT $!; exit 0"]).start()
    line = child.wait_for_line("LEFT", 60.0)
    left_pid = int(line.split()[1])
    child.wait(60.0)  # the shell has ended; its sleep runs on in the group
    assert not _gone(left_pid)
    child.stop(grace_s=1.0)
    deadline = time.monotonic() + 10.0
    while not _gone(left_pid) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert _gone(left_pid)
