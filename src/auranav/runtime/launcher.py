"""Start a fleet from a launch file, keep the hub, stop everything cleanly.

:class:`Launcher` is the hub of its machine (a zenoh router in this process), starts each node
as ``auranav node KIND ...`` (a :class:`~auranav.runtime.processes.ManagedProcess` with its log
in ``log_dir/<node>.log``, echoed with a prefix, at the node's niceness if the file sets one),
waits for every ``READY`` line, then watches: a child that ends is reported, and with
``restart`` (``auranav launch --restart``) started again after a backoff (1 s, doubling up to
30 s while it keeps dying; back to 1 s once a run lasted a minute). A restarted node counts as
up again once it prints ``READY`` (the readiness wait; a node that does not within
:data:`READY_TIMEOUT_S` is killed and restarted). On SIGINT or SIGTERM, also during the start-up,
it sends SIGTERM to every child, waits the grace period, SIGKILLs what is left, and closes the
hub. Nothing survives it.
"""

from __future__ import annotations

import logging
import os
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

from auranav.bus.codec import Codec
from auranav.bus.zenoh_liveliness import AliveEvent
from auranav.bus.zenoh_transport import ZenohTransport
from auranav.runtime.launch_file import LaunchFile, node_login_env
from auranav.runtime.nodes import NodeSpec
from auranav.runtime.processes import (
    ManagedProcess,
    ProcessError,
    auranav_command,
    set_niceness,
)
from auranav.runtime.registry import runtime_registry
from auranav.runtime.stop_signals import stopped_by_signals

READY_TIMEOUT_S = 300.0
"""Longest wait for a node's ``READY`` line (imports and route graph of several nodes starting at
once took 58 s on a loaded 2-core machine)."""
RESTART_BACKOFF_S = (1.0, 30.0)
"""First and longest wait before a dead node is started again (doubling in between)."""
STABLE_RUN_S = 60.0
"""A node that ran this long before it died is restarted after the first backoff again."""
WATCH_PERIOD_S = 0.2
"""How often the launcher checks its children."""

_log = logging.getLogger(__name__)


def node_command(spec: NodeSpec, hub: str) -> list[str]:
    """Return the command line of one node.

    Parameters
    ----------
    spec : NodeSpec
        The node.
    hub : str
        The hub endpoint it connects to.

    Returns
    -------
    list of str
        ``python -m auranav.cli node KIND ...``.
    """
    args = ["node", spec.kind, "--scenario", spec.scenario, "--hub", hub]
    args += ["--speed", repr(spec.speed), "--name", spec.node_name]
    if spec.robots is not None:
        args += ["--robots", str(spec.robots)]
    if spec.seed is not None:
        args += ["--seed", str(spec.seed)]
    if spec.robot is not None:
        args += ["--robot", spec.robot]
    if spec.schemas:
        args += ["--schemas", ",".join(spec.schemas)]
    if spec.kind == "planner":
        args += ["--data-dir", str(spec.data_dir)]
        if spec.remote_sequencers:
            args += ["--remote-sequencers"]
        if not spec.parking:
            args += ["--no-parking"]
    if spec.kind in ("planner", "sequencer") and spec.outage_limit_s:
        args += ["--outage-limit", repr(spec.outage_limit_s)]
    return auranav_command(*args)


def member_endpoint(hub: str) -> str:
    """Return the endpoint local nodes use to reach a hub listening on ``hub``.

    Parameters
    ----------
    hub : str
        The hub's listen endpoint (``0.0.0.0`` means every interface).

    Returns
    -------
    str
        The same endpoint with a wildcard address replaced by ``127.0.0.1``.
    """
    return hub.replace("0.0.0.0", "127.0.0.1").replace("[::]", "127.0.0.1")


@dataclass
class Supervised:
    """One node of the launcher and its restart bookkeeping.

    Parameters
    ----------
    process : ManagedProcess
        The node's process.
    started_s : float
        ``time.monotonic()`` of its latest start.
    ready : bool
        Whether it printed ``READY`` since then.
    restarts : int
        How often it was started again.
    backoff_s : float
        Wait before the next restart.
    restart_at_s : float or None
        ``time.monotonic()`` of the pending restart (None: none pending).
    reported : bool
        Whether its latest end was logged.
    """

    process: ManagedProcess
    started_s: float = 0.0
    ready: bool = False
    restarts: int = 0
    backoff_s: float = RESTART_BACKOFF_S[0]
    restart_at_s: float | None = None
    reported: bool = False


class Launcher:
    """Run the nodes of one machine of a launch file (see the module docstring).

    Parameters
    ----------
    launch : LaunchFile
        The parsed file.
    machine : str
        The profile to start here.
    log_dir : Path
        Where each node's log goes.
    restart : bool
        Start a node again when it ends on its own (with backoff and a readiness wait).
    echo : bool
        Copy every child's output to stdout, prefixed with its name.
    """

    def __init__(
        self,
        launch: LaunchFile,
        machine: str,
        *,
        log_dir: Path,
        restart: bool = False,
        echo: bool = True,
    ) -> None:
        self.launch = launch
        self.machine = launch.machines[machine] if machine in launch.machines else None
        self.specs = launch.nodes_of(machine)
        self.log_dir = Path(log_dir)
        self.restart = restart
        self.echo = echo
        self.nodes: list[Supervised] = []
        self._stop = threading.Event()
        self._hub: ZenohTransport | None = None

    @property
    def children(self) -> list[ManagedProcess]:
        """The node processes, in launch-file order."""
        return [node.process for node in self.nodes]

    def request_stop(self) -> None:
        """Make :meth:`run` shut the fleet down (safe from a signal handler)."""
        self._stop.set()

    def start(self) -> None:
        """Open the hub and start every node, waiting for each one's ``READY``.

        Raises
        ------
        ProcessError
            If a node fails to start (everything started so far is stopped again), or a stop
            was requested meanwhile.
        """
        assert self.machine is not None
        settings = self.machine.settings
        if self.launch.nice is not None and not set_niceness(os.getpid(), self.launch.nice):
            _log.warning("cannot set the hub's niceness to %d (needs root)", self.launch.nice)
        self._hub = ZenohTransport.open(settings, Codec(runtime_registry()), sender="launcher")
        self._hub.watch_alive(self._log_alive)
        hub = member_endpoint(settings.hub)
        _log.info("hub on %s; starting %d node(s)", settings.hub, len(self.specs))
        try:
            for spec in self.specs:
                child = ManagedProcess(
                    spec.node_name,
                    node_command(spec, hub),
                    log_path=self.log_dir / f"{spec.node_name}.log",
                    on_line=self._echo(spec.node_name) if self.echo else None,
                    nice=spec.nice,
                    env=node_login_env(settings, spec.node_name),
                )
                self.nodes.append(Supervised(child, started_s=time.monotonic()))
                child.start()
            for node in self.nodes:
                deadline = time.monotonic() + READY_TIMEOUT_S
                while node.process.find_line(r"^READY ") is None:
                    if self._stop.is_set():
                        raise ProcessError(node.process.name, "stop requested during start-up")
                    remaining = deadline - time.monotonic()
                    wait_s = min(WATCH_PERIOD_S, max(remaining, 0.0))
                    try:
                        node.process.wait_for_line(r"^READY ", wait_s)
                    except ProcessError:
                        if not node.process.alive() or remaining <= 0:
                            raise
                node.ready = True
        except BaseException:
            self.stop()
            raise
        _log.info("fleet up: %s", ", ".join(c.name for c in self.children))

    def _echo(self, name: str):  # type: ignore[no-untyped-def]
        def echo(line: str) -> None:
            sys.stdout.write(f"[{name}] {line}\n")
            sys.stdout.flush()

        return echo

    def _log_alive(self, event: AliveEvent) -> None:
        _log.info("component %s %s", event.component, "up" if event.alive else "DOWN")

    def watch(self) -> None:
        """Until a stop is requested: report children that end, restart them if asked."""
        while not self._stop.wait(WATCH_PERIOD_S):
            if self._hub is not None:
                self._hub.deliver()
            for node in self.nodes:
                self._supervise(node, time.monotonic())

    def _supervise(self, node: Supervised, now_s: float) -> None:
        child = node.process
        if node.restart_at_s is not None:
            if now_s >= node.restart_at_s:
                node.restart_at_s = None
                node.restarts += 1
                node.ready = False
                node.reported = False
                node.started_s = now_s
                _log.info("restarting %s (restart %d)", child.name, node.restarts)
                child.start()
            return
        code = child.returncode()
        if code is None:
            if not node.ready and child.find_line(r"^READY ") is not None:
                node.ready = True
                if node.restarts:
                    _log.info("node %s ready again (restart %d)", child.name, node.restarts)
            elif not node.ready and now_s - node.started_s > READY_TIMEOUT_S:
                _log.warning("node %s not ready within %g s: killed", child.name, READY_TIMEOUT_S)
                child.kill()
            return
        if node.reported:
            return
        node.reported = True
        node.ready = False
        _log.warning("node %s ended with code %s", child.name, code)
        if not self.restart:
            return
        if now_s - node.started_s >= STABLE_RUN_S:
            node.backoff_s = RESTART_BACKOFF_S[0]
        node.restart_at_s = now_s + node.backoff_s
        _log.info("node %s: restart in %g s", child.name, node.backoff_s)
        node.backoff_s = min(node.backoff_s * 2.0, RESTART_BACKOFF_S[1])

    def stop(self) -> None:
        """SIGTERM every child, SIGKILL what is left after the grace period, close the hub."""
        for child in self.children:
            child.terminate()
        deadline = time.monotonic() + self.launch.grace_s
        for child in self.children:
            code = child.stop(max(0.0, deadline - time.monotonic()), terminate=False)
            _log.info("node %s stopped (code %s)", child.name, code)
        if self._hub is not None:
            self._hub.close()
            self._hub = None

    def run(self) -> int:
        """Start, watch until SIGINT/SIGTERM, stop.

        Returns
        -------
        int
            0 after a clean shutdown, 1 if a node failed to start.
        """
        with stopped_by_signals(self.request_stop):
            try:
                try:
                    self.start()
                except ProcessError as exc:
                    _log.error("%s", exc)
                    return 0 if self._stop.is_set() else 1
                self.watch()
                return 0
            finally:
                self.stop()
