"""What every component process shares: zenoh transport, wall clock, bus, executor, signals.

A :class:`NodeHost` opens the zenoh transport (a hub or a member, see
:mod:`auranav.bus.zenoh_config`), builds the bus on a :class:`~auranav.bus.clock.WallClock`
and an executor; the node kind adds its components and liveliness tokens, then
:meth:`NodeHost.run` spins until SIGTERM or SIGINT and closes everything (the tokens vanish,
so the others see the component go). It prints one ``READY <name> pid <pid>`` line once it
spins, for launchers and tests.

Catching up: a node kind may set a readiness check (:meth:`NodeHost.ready_when`). The host then
spins without its liveliness tokens until the check passes (e.g. a restarted schema process
has heard every sensor topic of its robot), and only then declares them and prints ``READY``:
the others (the planner's schema guard, which sends the held goals again when a token returns;
a launcher's readiness wait) see the component only once it can work.

Time: every process uses ``WallClock(speed, start_ns=0)`` by default, i.e. the machine's
monotonic clock (times ``speed``), so stamps of processes on one machine compare without any
agreement between them. Processes on several machines compare only durations measured each on
its own clock (staleness checks do exactly that).
"""

from __future__ import annotations

import logging
import os
import sys
import threading
from collections.abc import Callable

from auranav.bus.bus import Bus
from auranav.bus.clock import WallClock
from auranav.bus.codec import Codec
from auranav.bus.executor import Executor
from auranav.bus.topics import validate_segment
from auranav.bus.zenoh_config import ZenohSettings
from auranav.bus.zenoh_liveliness import ComponentId
from auranav.bus.zenoh_transport import ZenohTransport
from auranav.runtime.registry import runtime_registry
from auranav.runtime.stop_signals import stopped_by_signals

STOP_CHECK_HZ = 20.0
"""Rate at which a node re-checks for a stop request (one that came before the spin started)."""
CATCH_UP_STEP_S = 0.05
"""Real seconds the host spins between two readiness checks."""

_log = logging.getLogger(__name__)


def configure_logging(level: int = logging.INFO) -> None:
    """Log to stdout, one line per record with the logger name (for launch logs and tests).

    Parameters
    ----------
    level : int
        The logging level.
    """
    logging.basicConfig(
        level=level,
        stream=sys.stdout,
        format="%(asctime)s %(levelname)s %(name)s: %(message)s",
        force=True,
    )


class NodeHost:
    """One component process on the zenoh bus.

    Parameters
    ----------
    name : str
        Node name (a name segment, unique in the fleet): bus node name and zenoh sender.
    settings : ZenohSettings
        How to join the zenoh network.
    speed : float
        Wall-clock speed factor (1 = real time).
    start_ns : int
        ``time.monotonic_ns()`` reading of clock time 0 (0: the machine's boot).
    """

    def __init__(
        self, name: str, settings: ZenohSettings, *, speed: float = 1.0, start_ns: int = 0
    ) -> None:
        self.name = validate_segment(name, what="node name")
        self.transport = ZenohTransport.open(settings, Codec(runtime_registry()), sender=name)
        self.clock = WallClock(speed, start_ns=start_ns)
        self.bus = Bus(self.transport, self.clock, node=name)
        self.transport.add_type_source(self.bus.topic_type)
        self.executor = Executor(self.bus)
        self._stop = threading.Event()
        self.executor.add(self._check_stop, rate_hz=STOP_CHECK_HZ, name="stop-check")
        self._tokens: list[ComponentId] = []
        self._ready: Callable[[], bool] | None = None
        self._ready_what = ""

    def declare_alive(self, component: ComponentId) -> None:
        """Hold a liveliness token for ``component`` while this process runs (once ready).

        Parameters
        ----------
        component : ComponentId
            The robot (or fleet) and name of a component this process runs.
        """
        self._tokens.append(component)

    def ready_when(self, check: Callable[[], bool], what: str) -> None:
        """Declare the liveliness tokens and print ``READY`` only once ``check()`` is true.

        Parameters
        ----------
        check : callable
            Called between spins of the executor until it returns True.
        what : str
            What the node waits for, for the log.
        """
        self._ready = check
        self._ready_what = what

    def _catch_up(self) -> bool:
        """Spin until the readiness check passes; return False if a stop came first."""
        if self._ready is None:
            return True
        _log.info("%s: catching up: waiting for %s", self.name, self._ready_what)
        start_s = self.clock.now_s()
        while not self._ready():
            if self._stop.is_set():
                return False
            self.executor.run_for(CATCH_UP_STEP_S * self.clock.speed)
        _log.info("%s: caught up after %.2f s of bus time", self.name, self.clock.now_s() - start_s)
        return True

    def request_stop(self) -> None:
        """Make :meth:`run` return soon (safe from a signal handler or another thread)."""
        self._stop.set()
        self.executor.stop()

    def _check_stop(self) -> None:
        if self._stop.is_set():
            self.executor.stop()

    def run(self) -> int:
        """Spin until SIGTERM/SIGINT (or :meth:`request_stop`), then close the transport.

        Returns
        -------
        int
            Exit code 0.
        """
        # the handlers stay until the transport is closed: a second SIGTERM during the shutdown
        # must not kill the process half-way (exit code -15 instead of 0)
        with stopped_by_signals(self.request_stop):
            try:
                if self._catch_up():
                    for component in self._tokens:
                        self.transport.declare_alive(component)
                    print(f"READY {self.name} pid {os.getpid()}", flush=True)
                while not self._stop.is_set():
                    self.executor.spin()
            finally:
                self.transport.close()
                _log.info("%s stopped", self.name)
        return 0
