"""What the web view shows and drives: a fleet on a worker thread, its latest frame, commands.

A :class:`FleetFeed` owns one worker thread that runs the fleet's bus (the in-process run's
simulated executor, or a client's executor on a distributed fleet) and, at ``frame_hz`` of wall
time, replaces :attr:`FleetFeed.frame` with a new :class:`~auranav.scenario.fleet_frame.
FleetFrame` (one reference: the web server reads the newest one, older ones are dropped, nothing
queues). Everything the page asks for (submit, cancel, pause, step, speed) is handed to the
worker through a bounded queue and runs there between executor steps, so the bus and the
planners are only ever touched by their own thread; the caller gets a
:class:`concurrent.futures.Future` with the one-line answer.

* :class:`InProcessFeed`: ``auranav run SCENARIO --view``: the whole stack on a simulated clock,
  paced against the wall clock at ``speed`` (pause, single steps and speed changes allowed);
  orders go straight to the mission planner, with its validation.
* :class:`RemoteFeed`: ``auranav view`` on a running fleet: the mission planner's services over
  zenoh (the same calls and one-line errors as ``auranav order``); no pause or step.
"""

from __future__ import annotations

import math
import queue
import threading
import time
from abc import ABC, abstractmethod
from collections.abc import Callable, Mapping
from concurrent.futures import Future
from dataclasses import asdict
from typing import Any

from auranav.bus.errors import ServiceError
from auranav.bus.future import Future as BusFuture
from auranav.errors import AuranavError
from auranav.planning.messages import (
    MISSION_CANCEL,
    MISSION_SUBMIT,
    CancelOrder,
    OrderReport,
    SubmitOrder,
)
from auranav.runtime.remote_fleet import RemoteFleet
from auranav.scenario.fleet_frame import FleetFrame
from auranav.scenario.fleet_observer import FleetObserver
from auranav.scenario.recorder import RecordingScene
from auranav.scenario.runner import FleetRun
from auranav.scenario.summary import RunSummary

FRAME_HZ = 10.0
"""Default frames per second of wall time."""
COMMAND_QUEUE = 64
"""Most commands waiting for the worker; more are refused ("busy")."""
MAX_SPEED = 100.0
"""Fastest pace of an in-process run, simulated seconds per real second."""
SLICE_S = 0.05
"""Longest stretch of simulated time between two looks at the command queue, in-process."""
CALL_TIMEOUT_S = 3.0
"""Timeout of a service call of the remote feed, seconds."""


class FeedError(AuranavError):
    """A command the feed cannot carry out; the message is one line for the page."""


class FleetFeed(ABC):
    """A fleet seen and driven from the web view (see the module docstring).

    Parameters
    ----------
    scene : RecordingScene
        World, route graph and robots.
    gains : mapping
        Robot -> its schema settings as a JSON-ready mapping (shown on a click).
    frame_hz : float
        Frames per second of wall time.
    """

    controls = False
    """Whether pause, step and speed are available."""

    def __init__(
        self, scene: RecordingScene, gains: Mapping[str, Any], *, frame_hz: float = FRAME_HZ
    ) -> None:
        if not (math.isfinite(frame_hz) and 0 < frame_hz <= 60):
            raise FeedError(f"frame rate must be in (0, 60] Hz, got {frame_hz!r}")
        self.scene = scene
        self.gains = dict(gains)
        self.frame_hz = frame_hz
        self.frame: FleetFrame | None = None
        """The newest frame (None before the first)."""
        self.version = 0
        """Incremented with every new frame."""
        self.error: str | None = None
        """Why the worker stopped, if it failed."""
        self._commands: queue.Queue[Callable[[], None]] = queue.Queue(COMMAND_QUEUE)
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    # --- the worker --------------------------------------------------------------------------

    def start(self) -> None:
        """Start the worker thread."""
        self._thread = threading.Thread(target=self._run, name="fleet-feed", daemon=True)
        self._thread.start()

    def stop(self, timeout_s: float = 10.0) -> None:
        """Ask the worker to end and wait for it.

        Parameters
        ----------
        timeout_s : float
            Longest wait, seconds.
        """
        self._stop.set()
        self._wake()
        if self._thread is not None:
            self._thread.join(timeout_s)

    @property
    def running(self) -> bool:
        """Whether the worker thread is alive."""
        return self._thread is not None and self._thread.is_alive()

    def _run(self) -> None:
        try:
            self.work()
        except Exception as error:  # reported to the page and the command line
            self.error = f"{type(error).__name__}: {error}"
            raise

    @abstractmethod
    def work(self) -> None:
        """Run the fleet until :attr:`stopping` (on the worker thread)."""

    @property
    def stopping(self) -> bool:
        """Whether :meth:`stop` was called."""
        return self._stop.is_set()

    @abstractmethod
    def _wake(self) -> None:
        """Make the worker look at its commands soon."""

    def _publish(self, frame: FleetFrame | None) -> None:
        if frame is not None:
            self.frame = frame
            self.version += 1

    def run_commands(self) -> None:
        """Run the commands waiting (on the worker thread)."""
        while True:
            try:
                command = self._commands.get_nowait()
            except queue.Empty:
                return
            command()

    def _call(self, action: Callable[[], Any]) -> Future[Any]:
        """Queue ``action`` for the worker; its result or FeedError goes to the future."""
        done: Future[Any] = Future()
        if not self.running:
            done.set_exception(FeedError(self.error or "the fleet is not running"))
            return done

        def command() -> None:
            if not done.set_running_or_notify_cancel():
                return
            try:
                result = action()
            except FeedError as error:
                done.set_exception(error)
            except AuranavError as error:
                done.set_exception(FeedError(str(error)))
            else:
                if isinstance(result, Future):  # an answer that arrives later
                    result.add_done_callback(lambda f: _copy(f, done))
                else:
                    done.set_result(result)

        try:
            self._commands.put_nowait(command)
        except queue.Full:
            done.set_exception(FeedError("busy: too many commands waiting, try again"))
        self._wake()
        return done

    # --- commands ----------------------------------------------------------------------------

    @abstractmethod
    def submit(self, robot: str, station: str) -> Future[OrderReport]:
        """Submit an order; the future holds the planner's report (FAILED with the reason).

        Parameters
        ----------
        robot : str
            Robot name.
        station : str
            Station name or tag id.

        Returns
        -------
        Future of OrderReport
        """

    @abstractmethod
    def cancel(self, order_id: int) -> Future[OrderReport]:
        """Cancel an order; the future holds the report after the cancel.

        Parameters
        ----------
        order_id : int
            The order.

        Returns
        -------
        Future of OrderReport
        """

    def control(self, action: str, value: float | None = None) -> Future[dict[str, Any]]:
        """Pause, resume, step or set the speed (in-process runs only).

        Parameters
        ----------
        action : str
            ``pause``, ``resume``, ``step`` (``value`` simulated seconds) or ``speed``.
        value : float or None
            The step length or the speed factor.

        Returns
        -------
        Future of dict
            The new :meth:`clock_state`.
        """
        done: Future[dict[str, Any]] = Future()
        done.set_exception(FeedError("pause, step and speed exist for in-process runs only"))
        return done

    def clock_state(self) -> dict[str, Any]:
        """Return the pace of the run for the page.

        Returns
        -------
        dict
            ``controls``, ``paused``, ``speed``.
        """
        return {"controls": self.controls, "paused": False, "speed": 1.0}


def _copy(source: Future[Any], target: Future[Any]) -> None:
    error = source.exception()
    if error is not None:
        target.set_exception(error)
    else:
        target.set_result(source.result())


def schema_gains(scenario: Any, robots: tuple[str, ...]) -> dict[str, Any]:
    """Return every robot's schema settings as JSON-ready mappings.

    Parameters
    ----------
    scenario : Scenario
        The scenario (``schema_config_of``).
    robots : tuple of str
        Robot names.

    Returns
    -------
    dict
        Robot -> {part: {field: value}} (enums as their values).
    """

    def plain(value: Any) -> Any:
        if isinstance(value, dict):
            return {k: plain(v) for k, v in value.items()}
        if isinstance(value, list | tuple):
            return [plain(v) for v in value]
        if hasattr(value, "value") and not isinstance(value, int | float | str | bool):
            return plain(value.value)
        return value

    return {robot: plain(asdict(scenario.schema_config_of(robot))) for robot in robots}


class InProcessFeed(FleetFeed):
    """The in-process run of ``auranav run --view``, paced against the wall clock.

    Parameters
    ----------
    fleet : FleetRun
        The run (not started: the feed submits the scenario's orders).
    speed : float
        Simulated seconds per real second.
    paused : bool
        Start paused.
    frame_hz : float
        Frames per second of wall time.
    """

    controls = True

    def __init__(
        self,
        fleet: FleetRun,
        *,
        speed: float = 1.0,
        paused: bool = False,
        frame_hz: float = FRAME_HZ,
    ) -> None:
        scene = fleet.scene()
        super().__init__(scene, schema_gains(fleet.scenario, scene.robots), frame_hz=frame_hz)
        _check_speed(speed)
        self.fleet = fleet
        self.speed = float(speed)
        self.paused = paused
        self.summary: RunSummary | None = None
        """The run's summary once the worker ended."""
        self._observer: FleetObserver | None = None
        self._step_to: float | None = None
        self._anchor = (0.0, 0.0)
        self._wakeup = threading.Event()

    def _wake(self) -> None:
        self._wakeup.set()

    def _snapshot(self) -> FleetFrame | None:
        poses = self.fleet.true_poses()
        if poses is None:
            return None
        assert self._observer is not None
        return self._observer.snapshot(
            poses,
            orders=self.fleet.mission.orders,
            notes=self.fleet.parked,
            reservations=self.fleet.reservations(),
        )

    def _reanchor(self) -> None:
        self._anchor = (time.perf_counter(), self.fleet.rig.clock.now_s())

    def work(self) -> None:
        """Run the stack, paced, until stopped; then measure (:attr:`summary`)."""
        fleet = self.fleet
        executor = fleet.rig.executor
        clock = fleet.rig.clock
        self._observer = FleetObserver(fleet.rig.bus, self.scene.robots)
        started = time.perf_counter()
        fleet.submit_orders()
        executor.run_until(clock.now_s() + 0.02)  # the first step: poses exist
        self._publish(self._snapshot())
        self._reanchor()
        period = 1.0 / self.frame_hz
        next_frame = time.perf_counter()
        while not self.stopping:
            self.run_commands()
            now_s = clock.now_s()
            if self._step_to is not None:
                target = self._step_to
                if target <= now_s + 1e-9:
                    self._step_to = None
                    self._publish(self._snapshot())
                    continue
            elif self.paused:
                self._wakeup.wait(period)
                self._wakeup.clear()
                continue
            else:
                wall0, sim0 = self._anchor
                target = sim0 + (time.perf_counter() - wall0) * self.speed
            target = min(target, now_s + SLICE_S * max(1.0, self.speed))
            if target > now_s:
                executor.run_until(target)
            else:
                self._wakeup.wait(min(period, SLICE_S))
                self._wakeup.clear()
            if time.perf_counter() >= next_frame:
                self._publish(self._snapshot())
                next_frame = time.perf_counter() + period
        self.summary = fleet.finish(time.perf_counter() - started)

    def submit(self, robot: str, station: str) -> Future[OrderReport]:
        """Submit an order to the mission planner (see :meth:`FleetFeed.submit`).

        Parameters
        ----------
        robot : str
            Robot name.
        station : str
            Station name or tag id.

        Returns
        -------
        Future of OrderReport
        """
        return self._call(lambda: self.fleet.mission.submit(robot, station))

    def cancel(self, order_id: int) -> Future[OrderReport]:
        """Cancel an order through the mission planner (see :meth:`FleetFeed.cancel`).

        Parameters
        ----------
        order_id : int
            The order.

        Returns
        -------
        Future of OrderReport
        """
        return self._call(lambda: self.fleet.mission.cancel(order_id))

    def control(self, action: str, value: float | None = None) -> Future[dict[str, Any]]:
        """Pause, resume, step or set the speed (see :meth:`FleetFeed.control`).

        Parameters
        ----------
        action : str
            ``pause``, ``resume``, ``step`` or ``speed``.
        value : float or None
            Step length in simulated seconds (default 0.1) or the speed factor.

        Returns
        -------
        Future of dict
        """

        def apply() -> dict[str, Any]:
            if action == "pause":
                self.paused = True
                self._step_to = None
            elif action == "resume":
                self.paused = False
                self._step_to = None
                self._reanchor()
            elif action == "step":
                step = 0.1 if value is None else float(value)
                if not (math.isfinite(step) and 0 < step <= 60):
                    raise FeedError(f"step must be in (0, 60] s, got {value!r}")
                self.paused = True
                self._step_to = self.fleet.rig.clock.now_s() + step
            elif action == "speed":
                _check_speed(value)
                assert value is not None
                self.speed = float(value)
                self._reanchor()
            else:
                raise FeedError(
                    f"unknown control {action!r}; expected pause, resume, step or speed"
                )
            return self.clock_state()

        return self._call(apply)

    def clock_state(self) -> dict[str, Any]:
        """Return the pace of the run for the page.

        Returns
        -------
        dict
            ``controls``, ``paused``, ``speed``.
        """
        return {"controls": True, "paused": self.paused, "speed": self.speed}


def _check_speed(value: float | None) -> None:
    if value is None or not (math.isfinite(value) and 0 < value <= MAX_SPEED):
        raise FeedError(f"speed must be in (0, {MAX_SPEED:g}], got {value!r}")


class RemoteFeed(FleetFeed):
    """A running distributed fleet, watched and driven over zenoh.

    Parameters
    ----------
    remote : RemoteFleet
        The client of the fleet (closed by :meth:`stop`).
    frame_hz : float
        Frames per second of wall time.
    """

    def __init__(self, remote: RemoteFleet, *, frame_hz: float = FRAME_HZ) -> None:
        scene = remote.scene
        super().__init__(scene, schema_gains(remote.scenario, scene.robots), frame_hz=frame_hz)
        self.remote = remote
        bus = remote.bus
        self._submit = bus.service_client(MISSION_SUBMIT, SubmitOrder, OrderReport)
        self._cancel = bus.service_client(MISSION_CANCEL, CancelOrder, OrderReport)

    def _wake(self) -> None:
        self.remote.bus.transport.wake()

    def work(self) -> None:
        """Spin the client's executor until stopped."""
        executor = self.remote.executor

        def tick() -> None:
            self.run_commands()
            if self.stopping:
                executor.stop()

        executor.add(tick, rate_hz=20.0, name="view-commands")
        executor.add(
            lambda: self._publish(self.remote.snapshot()), rate_hz=self.frame_hz, name="view"
        )
        while not self.stopping:
            executor.spin()

    def stop(self, timeout_s: float = 10.0) -> None:
        """End the worker and leave the fleet.

        Parameters
        ----------
        timeout_s : float
            Longest wait for the worker, seconds.
        """
        super().stop(timeout_s)
        self.remote.executor.stop()
        if self._thread is not None:
            self._thread.join(timeout_s)
        self.remote.close()

    def _answer(self, what: str, call: BusFuture[OrderReport]) -> Future[OrderReport]:
        done: Future[OrderReport] = Future()

        def resolved(future: BusFuture[OrderReport]) -> None:
            error = future.exception()
            if isinstance(error, ServiceError):
                done.set_exception(FeedError(f"{what}: {error.reason}"))
            elif error is not None:
                done.set_exception(
                    FeedError(f"{what}: no answer from the mission planner (see 'auranav status')")
                )
            else:
                report = future.result()
                self.remote.orders.note(report)
                done.set_result(report)

        call.add_done_callback(resolved)
        return done

    def submit(self, robot: str, station: str) -> Future[OrderReport]:
        """Submit an order through ``/mission/submit`` (see :meth:`FleetFeed.submit`).

        Parameters
        ----------
        robot : str
            Robot name.
        station : str
            Station name or tag id.

        Returns
        -------
        Future of OrderReport
        """
        return self._call(
            lambda: self._answer(
                "submit", self._submit.call(SubmitOrder(robot, station, 0.0), CALL_TIMEOUT_S)
            )
        )

    def cancel(self, order_id: int) -> Future[OrderReport]:
        """Cancel an order through the planner's cancel service (see :meth:`FleetFeed.cancel`).

        Parameters
        ----------
        order_id : int
            The order.

        Returns
        -------
        Future of OrderReport
        """
        return self._call(
            lambda: self._answer(
                f"cancel {order_id}", self._cancel.call(CancelOrder(order_id), CALL_TIMEOUT_S)
            )
        )
