"""A fleet launched with ``auranav launch`` for the multi-process tests, and what they measure.

Robust on a loaded 2-core machine (CI runs the whole suite beside other work):

- the launch file gives the hub (the launcher) and the nodes a niceness of -5 and the
  simulator -10 (the tests run as root; without the right the nodes run at the inherited
  niceness): a starved simulator or hub makes every sensor topic go stale;
- the scenario (``loaded_machine.yaml``) allows 6 s of bus time for a sensor message: a stale
  input is still a fault, the limit only allows for scheduling jitter across processes;
- every wait is long (:data:`STARTUP_S`, :data:`MOVING_WITHIN_S`, ...: minutes) and ends as
  soon as its event comes: only a hang reaches it, never a slow machine. What the issue bounds
  (a stop within 0.5 s) is measured on the simulator's stamps, never on this process's wall
  clock;
- a node the test starts again starts at niceness 10 (its start-up burst, imports and the route
  graph, must not starve the running fleet) and gets its launch niceness once it is READY;
- times are measured on one clock: the odometry *stamps* (the simulator's bus clock is the
  machine's monotonic clock times the speed) against ``time.monotonic()`` at the kill, so a
  starved test process does not make a stop look late.

Every process is a :class:`~auranav.runtime.processes.ManagedProcess`; :meth:`Fleet.close`
kills the extra ones and stops the launcher (SIGTERM, then SIGKILL), whatever happened.
"""

from __future__ import annotations

import os
import signal
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from auranav.bus.messages import Odometry
from auranav.bus.zenoh_config import ZenohSettings, free_loopback_endpoint
from auranav.bus.zenoh_liveliness import ComponentId
from auranav.runtime.client import PLANNER, FleetClient
from auranav.runtime.launch_file import load_launch_file
from auranav.runtime.launcher import node_command
from auranav.runtime.nodes import NodeSpec
from auranav.runtime.processes import ManagedProcess, auranav_command, set_niceness

SCENARIO = Path(__file__).parent / "loaded_machine.yaml"
"""The tests' scenario (three robots on stations, sensor-age limits for a loaded machine)."""
RESTART_NICE = 10
"""Niceness of a node the test starts again, until it is READY."""
CLIENT_NICE = 10
"""Niceness of the ``auranav order``/``status`` clients the tests run."""
STARTUP_S = 240.0
"""Longest wall time for a fleet (or one node) to start: imports and route graphs of several
processes at once, beside other work (58 s seen with load 16 on 2 cores)."""
MOVING_WITHIN_S = 60.0
"""Longest wall time for a robot to start moving after an order or a restart."""
FLEET_TEST_TIMEOUT_S = 600
"""pytest-timeout of a fleet test: it covers the module fixture's start-up too. Only a hang
reaches it; every wait inside has its own, shorter, limit."""


class Fleet:
    """A launch file written to ``directory`` and the launcher process that runs it.

    Parameters
    ----------
    directory : Path
        Where the launch file, the logs and the order store go.
    hub : str
        The hub endpoint (a free loopback port).
    launch_text : str
        The launch file, with ``{hub}`` and ``{scenario}`` to fill in.
    launch_args : tuple of str
        More arguments of ``auranav launch`` (e.g. ``--restart``).
    """

    def __init__(
        self, directory: Path, hub: str, launch_text: str, launch_args: tuple[str, ...] = ()
    ) -> None:
        self.directory = directory
        self.hub = hub
        self.file = directory / "fleet.yaml"
        self.file.write_text(launch_text.format(hub=hub, scenario=SCENARIO))
        self.launch = load_launch_file(self.file)
        self.speed = self.launch.nodes[0][1].speed
        self.launcher = ManagedProcess(
            "launcher",
            auranav_command(
                "launch", str(self.file), "--log-dir", str(directory / "logs"), *launch_args
            ),
        )
        self.extra: list[ManagedProcess] = []

    def start(self, timeout_s: float = STARTUP_S) -> None:
        """Start the launcher and wait for ``fleet up``."""
        self.launcher.start()
        self.launcher.wait_for_line("fleet up", timeout_s=timeout_s)

    def close(self) -> None:
        """Kill every extra process, stop the launcher (and with it every node)."""
        for extra in self.extra:
            extra.kill()
        self.launcher.stop(grace_s=10)

    def spec(self, name: str) -> NodeSpec:
        """Return the spec of node ``name``."""
        return next(s for _, s in self.launch.nodes if s.node_name == name)

    def log(self, name: str) -> str:
        """Return everything node ``name`` logged (all its runs)."""
        return (self.directory / "logs" / f"{name}.log").read_text()

    def pid_of(self, name: str) -> int:
        """Return the pid of node ``name``: its latest restart, or the launcher's child."""
        for extra in reversed(self.extra):
            if extra.name == name and extra.alive() and extra.pid is not None:
                return extra.pid
        return self.launched_pid(name)

    def launched_pid(self, name: str) -> int:
        """Return the pid of the launcher's child ``name`` (from its latest READY line)."""
        for line in reversed(self.launcher.output):
            if line.startswith(f"[{name}] READY {name} pid "):
                return int(line.split()[-1])
        raise AssertionError(f"no pid line of {name}")

    def kill(self, name: str) -> float:
        """``kill -9`` node ``name``; return ``time.monotonic()`` just after the signal."""
        os.kill(self.pid_of(name), signal.SIGKILL)
        return time.monotonic()

    def restart(self, name: str, timeout_s: float = STARTUP_S) -> ManagedProcess:
        """Start node ``name`` again (niced until READY, then at its launch niceness)."""
        spec = self.spec(name)
        again = ManagedProcess(
            name,
            node_command(spec, self.hub),
            nice=RESTART_NICE,
            log_path=self.directory / "logs" / f"{name}.log",
        )
        self.extra.append(again)
        again.start()
        again.wait_for_line("^READY ", timeout_s)
        assert again.pid is not None
        if spec.nice is not None:
            set_niceness(again.pid, spec.nice)
        return again

    def client_process(self, name: str, *args: str) -> ManagedProcess:
        """Start ``auranav ARGS --hub HUB`` (niced), stopped by :meth:`close` at the latest."""
        process = ManagedProcess(name, auranav_command(*args, "--hub", self.hub), nice=CLIENT_NICE)
        self.extra.append(process)
        return process.start()


def running_fleet(
    tmp_path_factory: pytest.TempPathFactory,
    folder: str,
    launch_text: str,
    launch_args: tuple[str, ...] = (),
) -> Iterator[Fleet]:
    """Yield a started fleet in a fresh temporary ``folder``; close it whatever happens.

    For a module-scoped fixture: ``yield from running_fleet(tmp_path_factory, "fleet", LAUNCH)``.
    """
    fleet = Fleet(
        tmp_path_factory.mktemp(folder), free_loopback_endpoint(), launch_text, launch_args
    )
    try:
        fleet.start()
        yield fleet
    finally:
        fleet.close()


def fleet_client(fleet: Fleet) -> Iterator[FleetClient]:
    """Yield a :class:`FleetClient` on ``fleet``'s hub; close it whatever happens."""
    client = FleetClient(ZenohSettings(hub=fleet.hub), name="test_client")
    try:
        yield client
    finally:
        client.close()


def restart_planner(fleet: Fleet, client: FleetClient) -> None:
    """``kill -9`` the planner, wait until ``client`` sees it gone, start it again, wait alive."""
    fleet.kill("planner")
    assert client.executor.run_until_done(
        lambda: PLANNER not in client.components(), timeout_s=30
    ), "the killed planner still looks alive"
    fleet.restart("planner")
    wait_until_alive(client, PLANNER)


def wait_until_alive(client: FleetClient, component: ComponentId, timeout_s: float = 60.0) -> None:
    """Wait until ``client`` sees ``component``'s liveliness token (a READY line comes first)."""
    seen = client.executor.run_until_done(
        lambda: component in client.components(), timeout_s=timeout_s
    )
    assert seen, f"{component} not alive within {timeout_s:g} s"


class SpeedWatch:
    """The odometry speeds of one robot, with the stamps in ``time.monotonic()`` seconds.

    Parameters
    ----------
    client : FleetClient
        The test's client (its executor delivers the messages).
    robot : str
        Robot name.
    speed : float
        The fleet's wall-clock speed factor (stamps are monotonic seconds times it).
    """

    def __init__(self, client: FleetClient, robot: str, speed: float) -> None:
        self.client = client
        self.samples: list[tuple[float, float]] = []
        client.bus.subscribe(
            f"/{robot}/odom",
            Odometry,
            lambda m: self.samples.append((m.stamp_s / speed, abs(m.v_mps))),
        )

    def moving(self, timeout_s: float, *, faster_than_mps: float = 0.02) -> bool:
        """Return whether the robot drives faster than ``faster_than_mps`` within ``timeout_s``."""
        start = len(self.samples)
        return self.client.executor.run_until_done(
            lambda: any(v > faster_than_mps for _, v in self.samples[start:]),
            timeout_s=timeout_s,
        )

    def stopped_after(self, t0: float, *, settle_s: float = 1.0, timeout_s: float = 10.0) -> float:
        """Return how long after ``t0`` the speed fell below 1 cm/s for good.

        Waits until samples stamped ``settle_s`` after the stop (or after ``t0 + timeout_s``)
        have arrived, so the answer does not depend on how fast this process is scheduled.
        """

        def settled() -> bool:
            stop = self._stop_time(t0)
            latest = self.samples[-1][0] if self.samples else -1.0
            return latest >= min(stop, t0 + timeout_s) + settle_s

        self.client.executor.run_until_done(settled, timeout_s=timeout_s + settle_s + 5.0)
        return self._stop_time(t0) - t0

    def _stop_time(self, t0: float) -> float:
        after = [(t, v) for t, v in self.samples if t >= t0]
        for index, (t, _) in enumerate(after):
            if all(v < 0.01 for _, v in after[index:]):
                return t
        return float("inf")


def process_gone(pid: int) -> bool:
    """Return whether process ``pid`` has ended (a zombie not yet reaped by init counts)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    return state == "Z"
