"""Child processes of the runtime: start, watch the output, stop (terminate, then kill).

A :class:`ManagedProcess` runs one command line in its own process group with stdout and
stderr merged; a reader thread keeps the lines (and copies them to a log file if given), so a
caller can wait for a line such as ``READY`` without blocking on a pipe. :meth:`ManagedProcess.stop`
sends SIGTERM to the group, waits a grace period and then sends SIGKILL: nothing survives it.
A child that outlives this process (this one was killed with SIGKILL) ends itself: the child's
environment names this pid (:mod:`~auranav.runtime.parent_watch`).
The launcher and the multi-process tests use this class alike.

Priorities: ``nice=N`` starts the child at niceness N (absolute, through the ``nice`` program,
so every thread of the child has it); :func:`set_niceness` changes a running process's
niceness, every thread of it. Raising a priority (a lower niceness than now) needs root or
CAP_SYS_NICE; without it the child runs at the inherited niceness (``nice`` prints one warning
line) and :func:`set_niceness` returns False. On a loaded machine the simulator and the hub are
what must not starve: a starved simulator makes every robot's sensor topics go stale.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import IO

from auranav.errors import AuranavError, InputError
from auranav.runtime.parent_watch import PARENT_PID_ENV

DEFAULT_GRACE_S = 3.0
"""Seconds a child gets between SIGTERM and SIGKILL."""
MAX_KEPT_LINES = 10_000
"""Output lines kept in memory per process (older ones are dropped)."""
NICENESS_RANGE = (-20, 19)
"""The niceness values Linux accepts (lower: more CPU share under load)."""


class ProcessError(AuranavError):
    """A child process did not start, or ended or stayed silent where it should not.

    Parameters
    ----------
    name : str
        The child's name.
    reason : str
        What happened.
    """

    def __init__(self, name: str, reason: str) -> None:
        super().__init__(f"process {name}: {reason}")
        self.name = name
        self.reason = reason


def auranav_command(*args: str) -> list[str]:
    """Return the command line that runs ``auranav ARGS`` with this interpreter.

    Parameters
    ----------
    *args : str
        The arguments after ``auranav``.

    Returns
    -------
    list of str
        ``[sys.executable, "-m", "auranav.cli", *args]``.
    """
    return [sys.executable, "-m", "auranav.cli", *args]


def check_niceness(nice: int, what: str = "nice") -> int:
    """Return ``nice`` if it is a niceness Linux accepts.

    Parameters
    ----------
    nice : int
        Niceness, -20 (highest priority) to 19 (lowest).
    what : str
        Name for the error message.

    Returns
    -------
    int
        ``nice``.

    Raises
    ------
    InputError
        If it is not an integer in :data:`NICENESS_RANGE`.
    """
    low, high = NICENESS_RANGE
    if type(nice) is not int or not low <= nice <= high:
        raise InputError(f"{what} must be an integer in [{low}, {high}], got {nice!r}")
    return nice


def niced(argv: Sequence[str], nice: int | None) -> list[str]:
    """Return ``argv`` prefixed so that it starts at niceness ``nice`` (absolute).

    Parameters
    ----------
    argv : sequence of str
        The command line.
    nice : int or None
        Target niceness; ``None`` (or this process's own niceness) leaves ``argv`` as it is.

    Returns
    -------
    list of str
        ``["nice", "-n", str(nice - own), *argv]`` (``nice -n`` is relative to the niceness
        the child inherits, which is this thread's).
    """
    if nice is None:
        return list(argv)
    adjustment = check_niceness(nice) - os.nice(0)
    return list(argv) if adjustment == 0 else ["nice", "-n", str(adjustment), *argv]


def set_niceness(pid: int, nice: int) -> bool:
    """Set the niceness of every thread of process ``pid`` (Linux: niceness is per thread).

    Parameters
    ----------
    pid : int
        Process id (``os.getpid()`` for this process).
    nice : int
        Target niceness.

    Returns
    -------
    bool
        True if every thread got it; False if not allowed (raising a priority needs root or
        CAP_SYS_NICE) or the process is gone.
    """
    check_niceness(nice)
    try:
        threads = [int(t) for t in os.listdir(f"/proc/{pid}/task")]
    except OSError:
        threads = [pid]
    done = True
    for tid in threads:
        try:
            os.setpriority(os.PRIO_PROCESS, tid, nice)
        except ProcessLookupError:
            continue  # a thread that just ended
        except PermissionError:
            done = False
    return done


class ManagedProcess:
    """One child process with its output kept and a clean way to stop it.

    Parameters
    ----------
    name : str
        For messages and logs.
    argv : sequence of str
        The command line.
    env : mapping or None
        Extra environment variables (added to this process's environment).
    log_path : Path or None
        Also append every output line to this file.
    on_line : callable or None
        Also called with every output line (in the reader thread), e.g. to echo it.
    nice : int or None
        Start the child at this niceness (absolute; see the module docstring).
    """

    def __init__(
        self,
        name: str,
        argv: Sequence[str],
        *,
        env: Mapping[str, str] | None = None,
        log_path: Path | None = None,
        on_line: Callable[[str], None] | None = None,
        nice: int | None = None,
    ) -> None:
        self.name = name
        self.on_line = on_line
        self.argv = list(argv)
        self.nice = None if nice is None else check_niceness(nice)
        self.env = dict(env or {})
        self.log_path = log_path
        self._popen: subprocess.Popen[str] | None = None
        self._lines: list[str] = []
        self._condition = threading.Condition()
        self._reader: threading.Thread | None = None
        self._log: IO[str] | None = None

    # --- life cycle -----------------------------------------------------------------------------

    def start(self) -> ManagedProcess:
        """Start the child (in a new process group).

        Returns
        -------
        ManagedProcess
            ``self``, for chaining.

        Raises
        ------
        ProcessError
            If it is already running or cannot be started.
        """
        if self._popen is not None and self._popen.poll() is None:
            raise ProcessError(self.name, "already running")
        env = {
            **os.environ,
            "PYTHONUNBUFFERED": "1",
            PARENT_PID_ENV: str(os.getpid()),
            **self.env,
        }
        if self.log_path is not None:
            self.log_path.parent.mkdir(parents=True, exist_ok=True)
            self._log = self.log_path.open("a", encoding="utf-8")
        try:
            self._popen = subprocess.Popen(
                niced(self.argv, self.nice),
                stdout=subprocess.PIPE,
                stderr=subprocess.STDOUT,
                stdin=subprocess.DEVNULL,
                text=True,
                encoding="utf-8",
                errors="replace",
                env=env,
                start_new_session=True,
            )
        except OSError as exc:
            raise ProcessError(self.name, f"cannot start {self.argv[0]}: {exc}") from None
        with self._condition:
            self._lines.clear()
        self._reader = threading.Thread(
            target=self._read, args=(self._popen,), name=f"read-{self.name}", daemon=True
        )
        self._reader.start()
        return self

    @property
    def pid(self) -> int | None:
        """The child's process id (``None`` before :meth:`start`)."""
        return None if self._popen is None else self._popen.pid

    def alive(self) -> bool:
        """Return whether the child runs.

        Returns
        -------
        bool
            True between start and exit.
        """
        return self._popen is not None and self._popen.poll() is None

    def returncode(self) -> int | None:
        """Return the exit code, or ``None`` while running (negative: killed by that signal).

        Returns
        -------
        int or None
            The code.
        """
        return None if self._popen is None else self._popen.poll()

    def stop(self, grace_s: float = DEFAULT_GRACE_S, *, terminate: bool = True) -> int | None:
        """Send SIGTERM to the child's group, wait ``grace_s``, then SIGKILL; wait for the exit.

        Parameters
        ----------
        grace_s : float
            Seconds between SIGTERM and SIGKILL.
        terminate : bool
            Send the SIGTERM (False: :meth:`terminate` has sent it already; only wait and kill).

        Returns
        -------
        int or None
            The exit code (``None`` if never started).
        """
        if self._popen is None:
            return None
        if self._popen.poll() is None:
            if terminate:
                self._signal(signal.SIGTERM)
            try:
                self._popen.wait(timeout=grace_s)
            except subprocess.TimeoutExpired:
                self._signal(signal.SIGKILL)
                self._popen.wait()
        self._signal(signal.SIGKILL)  # what the child left behind in its group, if anything
        self._finish()
        return self._popen.returncode

    def wait(self, timeout_s: float) -> int:
        """Wait for the child to end on its own and return its exit code.

        Parameters
        ----------
        timeout_s : float
            Longest wait in real seconds.

        Returns
        -------
        int
            The exit code.

        Raises
        ------
        ProcessError
            If it was never started, or still runs after ``timeout_s`` (it is killed then).
        """
        if self._popen is None:
            raise ProcessError(self.name, "never started")
        try:
            code = self._popen.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            self.kill()
            tail = " | ".join(self.output[-8:])
            raise ProcessError(
                self.name, f"still running after {timeout_s:g} s (killed); last output: {tail}"
            ) from None
        self._finish()
        return code

    def kill(self) -> int | None:
        """Send SIGKILL to the child's group at once (a crash, as ``kill -9``) and reap it.

        Returns
        -------
        int or None
            The exit code (``None`` if never started).
        """
        if self._popen is None:
            return None
        if self._popen.poll() is None:
            self._signal(signal.SIGKILL)
            self._popen.wait()
        self._finish()
        return self._popen.returncode

    def terminate(self) -> None:
        """Send SIGTERM to the child's group without waiting (see :meth:`stop`)."""
        if self._popen is not None and self._popen.poll() is None:
            self._signal(signal.SIGTERM)

    def _signal(self, signum: int) -> None:
        assert self._popen is not None
        try:
            os.killpg(self._popen.pid, signum)
        except ProcessLookupError:
            pass

    def _finish(self) -> None:
        if self._reader is not None:
            self._reader.join(timeout=2.0)
        if self._log is not None:
            self._log.close()
            self._log = None

    # --- output ---------------------------------------------------------------------------------

    def _read(self, popen: subprocess.Popen[str]) -> None:
        assert popen.stdout is not None
        for line in popen.stdout:
            text = line.rstrip("\n")
            if self._log is not None:
                self._log.write(f"{text}\n")
                self._log.flush()
            if self.on_line is not None:
                self.on_line(text)
            with self._condition:
                self._lines.append(text)
                if len(self._lines) > MAX_KEPT_LINES:
                    del self._lines[: len(self._lines) - MAX_KEPT_LINES]
                self._condition.notify_all()
        with self._condition:
            self._condition.notify_all()

    @property
    def output(self) -> list[str]:
        """The output lines so far (a copy)."""
        with self._condition:
            return list(self._lines)

    def find_line(self, pattern: str, *, start: int = 0) -> str | None:
        """Return the first output line so far (from index ``start``) matching ``pattern``.

        Parameters
        ----------
        pattern : str
            A regular expression searched in each line.
        start : int
            Index of the first line to consider.

        Returns
        -------
        str or None
            The line, or None if none matches yet (never waits).
        """
        regex = re.compile(pattern)
        with self._condition:
            return next((line for line in self._lines[start:] if regex.search(line)), None)

    def wait_for_line(self, pattern: str, timeout_s: float, *, start: int = 0) -> str:
        """Return the first output line (from index ``start``) matching the regex ``pattern``.

        Parameters
        ----------
        pattern : str
            A regular expression searched in each line.
        timeout_s : float
            Longest wait in real seconds.
        start : int
            Index of the first line to consider.

        Returns
        -------
        str
            The matching line.

        Raises
        ------
        ProcessError
            If the child ends or ``timeout_s`` passes first (with its last lines).
        """
        regex = re.compile(pattern)
        deadline = time.monotonic() + timeout_s
        index = start
        with self._condition:
            while True:
                while index < len(self._lines):
                    if regex.search(self._lines[index]):
                        return self._lines[index]
                    index += 1
                remaining = deadline - time.monotonic()
                exited = self._popen is None or self._popen.poll() is not None
                if exited and (self._reader is None or not self._reader.is_alive()):
                    reason = f"ended (code {self.returncode()}) before printing /{pattern}/"
                    break
                if remaining <= 0:
                    reason = f"printed no line matching /{pattern}/ within {timeout_s:g} s"
                    break
                self._condition.wait(min(remaining, 0.2))
            tail = " | ".join(self._lines[-8:])
        raise ProcessError(self.name, f"{reason}; last output: {tail or '(none)'}")

    def __repr__(self) -> str:
        return f"ManagedProcess({self.name!r}, pid={self.pid}, alive={self.alive()})"
