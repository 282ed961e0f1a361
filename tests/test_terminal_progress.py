"""Progress bars (issue 14): drawn on a terminal only, silent in a pipe or with --json."""

from __future__ import annotations

import fcntl
import os
import pty
import struct
import subprocess
import sys
import termios

import pytest

from auranav.terminal_progress import Stages, progress_bar, tracked

SCRIPT = """
from auranav.terminal_progress import Stages, progress_bar, tracked
import sys
bar = progress_bar(10.0, label="run", unit="s sim", wanted=sys.argv[1] == "yes")
for i in range(10):
    bar.n = i + 1
    bar.refresh()
bar.close()
with Stages(["read", "along"], label="fields", wanted=sys.argv[1] == "yes") as stages:
    stages.step("read")
    stages.step("along")
for i in tracked(range(3), label="bench runs", wanted=sys.argv[1] == "yes"):
    print("row", i)  # a benchmark's table line, printed while the bar is drawn
print("done")
"""


def run_on_terminal(wanted: str) -> bytes:
    """Run SCRIPT with stderr on a pseudo-terminal; return what the terminal showed."""
    leader, follower = pty.openpty()
    fcntl.ioctl(follower, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))
    process = subprocess.Popen(
        [sys.executable, "-c", SCRIPT, wanted], stdout=subprocess.PIPE, stderr=follower
    )
    os.close(follower)
    shown = b""
    while True:
        try:
            chunk = os.read(leader, 4096)
        except OSError:
            break
        if not chunk:
            break
        shown += chunk
    out, _ = process.communicate(timeout=60)
    os.close(leader)
    assert out == b"row 0\nrow 1\nrow 2\ndone\n"  # every line, whole, on stdout
    return shown


def test_issue_14_bars_on_a_terminal_only() -> None:
    shown = run_on_terminal("yes")
    assert b"run" in shown and b"s sim" in shown and b"100%" in shown
    assert b"fields" in shown and b"along" in shown
    assert b"bench runs" in shown and b"/3" in shown
    assert run_on_terminal("no") == b""  # --json: nothing, even on a terminal


def test_issue_14_bars_are_silent_in_a_pipe(capsys) -> None:
    bar = progress_bar(5.0, label="run", unit="s sim")
    bar.n = 5
    bar.refresh()
    bar.close()
    with Stages(["a", "b"], label="x") as stages:
        stages.step("a")
        with pytest.raises(ValueError, match="unknown step 'c'; steps: a, b"):
            stages.step("c")
    assert list(tracked(["a", "b"], label="runs")) == ["a", "b"]
    with pytest.raises(TypeError, match="give total= for an iterator"):
        next(tracked(iter("ab"), label="runs"))
    assert capsys.readouterr().err == ""
