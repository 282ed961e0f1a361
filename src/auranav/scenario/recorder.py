"""Record a fleet run: one recorder, pluggable outputs (an MCAP file for Foxglove, a ROS bag).

The :class:`Recorder` watches a bus (the in-process bus of ``auranav run --record``, or a client
bus of a distributed fleet in ``auranav record``) and hands every output the same three
streams, in bus-time order:

* **frames** (:class:`~auranav.scenario.fleet_frame.FleetFrame`, at ``rate_hz`` of bus time):
  every robot's pose, heading, active motor-schema vectors, plan state (leg, hold), feedback in
  force, latest sensor readings, and the order table;
* **log entries** (:class:`LogEntry`): what changed, for humans: plan state and hold changes,
  order status changes, collisions, anything a caller adds with :meth:`Recorder.log`;
* **raw bus messages** an output asks for (:meth:`RecordingOutput.bus_topics`), as they arrive.

Adding an output (the interface :class:`auranav.ros.rosbag_output.RosbagOutput`, the ROS 1 bag
of ``auranav run --rosbag``, implements beside :class:`~auranav.scenario.mcap_output.McapOutput`)::

    class RosbagOutput(RecordingOutput):
        def __init__(self, path): ...
        def bus_topics(self, robots):                     # optional: raw messages wanted
            return [(topics.cmd_vel(r), DriveCommand) for r in robots]
        def open(self, scene): ...                        # scene.world, .graph, .robots, .name
        def write_frame(self, frame): ...                 # frame.time_s, frame.robots, frame.orders
        def write_log(self, entry): ...                   # entry.time_s, .level, .source, .text
        def write_message(self, time_s, topic, message): ...
        def close(self): ...                              # finish, move the file into place
        def discard(self): ...                            # delete the partial file

and give it a file suffix in :func:`open_output`. ``open`` is called once, right before the
first frame (so the first frame's time is known); raw messages and log entries from before it
are kept and written right after it; ``write_*`` calls come from the thread that runs the bus's
executor, in non-decreasing ``time_s``; after ``close`` or ``discard`` nothing
more is called. Times are bus seconds (simulated in-process, the fleet's wall clock over zenoh).
An output that fails raises :class:`~auranav.errors.InputError` with one line. Outputs write
through a temporary file and rename on close (:class:`~auranav.files.KeptOnSuccess`), so an
interrupted run leaves no half file under the target name.
"""

from __future__ import annotations

import enum
import heapq
import math
import os
from abc import abstractmethod
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from auranav.bus.bus import Bus
from auranav.bus.executor import Executor, Job
from auranav.bus.messages import Message
from auranav.errors import InputError
from auranav.files import KeptOnSuccess
from auranav.planning.messages import OrderReport, OrderStatus, PlanState
from auranav.scenario.fleet_frame import FleetFrame, Reservation
from auranav.scenario.fleet_observer import FleetObserver, Pose
from auranav.sim.collisions import CollisionEvent
from auranav.types import Points
from auranav.world.leg_key import LegKey
from auranav.world.route_graph import RouteGraph
from auranav.world.routes import leg_polyline
from auranav.world.world import World

RECORDING_SUFFIXES = (".mcap",)
"""File suffixes :func:`open_output` knows."""
RECORD_RATE_HZ = 10.0
"""Default frames per second of bus time."""


class LogLevel(enum.Enum):
    """Severity of a :class:`LogEntry`."""

    DEBUG = "debug"
    INFO = "info"
    WARNING = "warning"
    ERROR = "error"


@dataclass(frozen=True)
class LogEntry:
    """One event of a run, for humans.

    Parameters
    ----------
    time_s : float
        Bus time, seconds.
    level : LogLevel
        Severity.
    source : str
        Who it is about (a robot name, ``mission``, ``sim``).
    text : str
        One line.
    """

    time_s: float
    level: LogLevel
    source: str
    text: str


@dataclass
class RecordingScene:
    """What does not change during a run: the world, its route graph, the robots.

    Parameters
    ----------
    name : str
        Scenario name.
    world : World
        The world (map image, frame, tags).
    graph : RouteGraph
        Its route graph (centre lines of every track).
    robots : tuple of str
        Robot names, in the fleet's order (index i has colour i).
    """

    name: str
    world: World
    graph: RouteGraph
    robots: tuple[str, ...]
    _polylines: dict[str, Points] = field(default_factory=dict, repr=False)

    def leg_polyline(self, key_text: str) -> Points:
        """Return the centre line of a leg from its key text.

        Parameters
        ----------
        key_text : str
            ``str(LegKey)``, as :attr:`PlanState.leg_key` carries it.

        Returns
        -------
        (N, 2) float64 array
            Metres, in travel direction.
        """
        found = self._polylines.get(key_text)
        if found is None:
            found = leg_polyline(self.graph, LegKey.parse(key_text))
            self._polylines[key_text] = found
        return found


class RecordingOutput(KeptOnSuccess):
    """One kind of recording file (see the module docstring for the protocol)."""

    def bus_topics(self, robots: Sequence[str]) -> Sequence[tuple[str, type[Message]]]:
        """Return the raw bus topics (name, message type) this output wants.

        Parameters
        ----------
        robots : sequence of str
            The fleet's robots.

        Returns
        -------
        sequence of (str, type)
            Empty by default.
        """
        return ()

    @abstractmethod
    def open(self, scene: RecordingScene) -> None:
        """Start the file (called once, before the first frame).

        Parameters
        ----------
        scene : RecordingScene
            The world and robots.
        """

    @abstractmethod
    def write_frame(self, frame: FleetFrame) -> None:
        """Record one frame.

        Parameters
        ----------
        frame : FleetFrame
            The fleet at ``frame.time_s``.
        """

    @abstractmethod
    def write_log(self, entry: LogEntry) -> None:
        """Record one event.

        Parameters
        ----------
        entry : LogEntry
            The event.
        """

    def write_message(self, time_s: float, topic: str, message: Message) -> None:  # noqa: B027
        """Record one raw bus message of a topic from :meth:`bus_topics` (default: nothing).

        Parameters
        ----------
        time_s : float
            Bus time of arrival, seconds.
        topic : str
            Bus topic.
        message : Message
            The message.
        """


def open_output(path: str | os.PathLike[str]) -> RecordingOutput:
    """Return the recording output for a file name, chosen by its suffix.

    Parameters
    ----------
    path : str or path-like
        ``.mcap``: :class:`~auranav.scenario.mcap_output.McapOutput` (Foxglove schemas).

    Returns
    -------
    RecordingOutput

    Raises
    ------
    InputError
        Unknown suffix or a folder that does not exist.
    """
    out = Path(path)
    suffix = out.suffix.lower()
    if suffix not in RECORDING_SUFFIXES:
        raise InputError(
            f"recording {out}: format must be one of {', '.join(RECORDING_SUFFIXES)}, "
            f"got {suffix or 'no suffix'!r}"
        )
    if not (out.parent if str(out.parent) else Path(".")).is_dir():
        raise InputError(f"recording {out}: folder {out.parent} does not exist")
    from auranav.scenario.mcap_output import McapOutput

    return McapOutput(out)


class Recorder(KeptOnSuccess):
    """Feed frames, log entries and raw messages of a fleet to recording outputs.

    Parameters
    ----------
    bus : Bus
        The fleet's bus (its clock stamps everything).
    scene : RecordingScene
        The world and robots.
    outputs : sequence of RecordingOutput
        Where to write.
    observer : FleetObserver or None
        Built on ``bus`` for the scene's robots when None.
    poses : callable or None
        Returns robot -> (x_m, y_m, heading_rad), or None while there is nothing to record
        yet; default the latest tracking fixes (``/R/pose``).
    orders : callable or None
        Returns the mission planner's orders (default none).
    notes : callable or None
        Returns robot -> text for humans (parking).
    reservations : callable or None
        Returns the shared places held.
    collisions : callable or None
        Returns every collision so far (new ones are logged).
    rate_hz : float
        Frames per second of bus time.
    """

    def __init__(
        self,
        bus: Bus,
        scene: RecordingScene,
        outputs: Sequence[RecordingOutput],
        *,
        observer: FleetObserver | None = None,
        poses: Callable[[], Mapping[str, Pose] | None] | None = None,
        orders: Callable[[], Sequence[OrderReport]] | None = None,
        notes: Callable[[], Mapping[str, str]] | None = None,
        reservations: Callable[[], Sequence[Reservation]] | None = None,
        collisions: Callable[[], Sequence[CollisionEvent]] | None = None,
        rate_hz: float = RECORD_RATE_HZ,
    ) -> None:
        if not (math.isfinite(rate_hz) and 0 < rate_hz <= 100):
            raise InputError(f"recording rate must be in (0, 100] Hz, got {rate_hz!r}")
        self.bus = bus
        self.scene = scene
        self.outputs = tuple(outputs)
        self.observer = observer or FleetObserver(bus, scene.robots)
        self.rate_hz = rate_hz
        self._poses = poses or self._fix_poses
        self._orders = orders or tuple
        self._notes = notes
        self._reservations = reservations
        self._collisions = collisions
        self.frames = 0
        """Frames written so far."""
        self.last_frame: FleetFrame | None = None
        """The frame written last."""
        self._opened = False
        self._closed = False
        self._plans: dict[str, tuple[Any, ...]] = {}
        self._order_states: dict[int, tuple[OrderStatus, str]] = {}
        self._collisions_seen = 0
        self._pending_logs: list[LogEntry] = []
        self._pending_messages: list[tuple[RecordingOutput, float, str, Message]] = []
        for output in self.outputs:
            for topic, message_type in output.bus_topics(scene.robots):
                bus.subscribe(topic, message_type, self._forward(output, topic))

    def _fix_poses(self) -> Mapping[str, Pose] | None:
        out = {}
        for robot in self.scene.robots:
            pose = self.observer.fix_pose(robot)
            if pose is not None:
                out[robot] = pose
        return out or None

    def _forward(self, output: RecordingOutput, topic: str) -> Callable[[Message], None]:
        def forward(message: Message) -> None:
            if self._closed:
                return
            if not self._opened:  # before the first frame: written right after open
                self._pending_messages.append((output, self.bus.clock.now_s(), topic, message))
                return
            output.write_message(self.bus.clock.now_s(), topic, message)

        return forward

    def add_to(self, executor: Executor) -> Job:
        """Schedule :meth:`tick` at ``rate_hz`` on ``executor``.

        Parameters
        ----------
        executor : Executor
            The executor of the bus.

        Returns
        -------
        Job
        """
        return executor.add(self.tick, rate_hz=self.rate_hz, name="recorder")

    def log(self, level: LogLevel, source: str, text: str) -> None:
        """Record an event now (written with the next frame if no frame was written yet).

        Parameters
        ----------
        level : LogLevel
            Severity.
        source : str
            Who it is about.
        text : str
            One line.
        """
        entry = LogEntry(self.bus.clock.now_s(), level, source, text)
        if not self._opened:
            self._pending_logs.append(entry)
            return
        for output in self.outputs:
            output.write_log(entry)

    def tick(self) -> None:
        """Take a frame, log what changed since the last one, and write both."""
        if self._closed:
            return
        poses = self._poses()
        if poses is None:
            return
        frame = self.observer.snapshot(
            poses,
            orders=self._orders(),
            notes=self._notes() if self._notes is not None else None,
            reservations=self._reservations() if self._reservations is not None else (),
        )
        if not self._opened:
            for output in self.outputs:
                output.open(self.scene)
            self._opened = True
            self._write_backlog()
        for output in self.outputs:
            output.write_frame(frame)
        for entry in self._changes(frame):
            for output in self.outputs:
                output.write_log(entry)
        self.frames += 1
        self.last_frame = frame

    def _write_backlog(self) -> None:
        """Write the log entries and raw messages from before the first frame, in time order."""
        logs, self._pending_logs = self._pending_logs, []
        messages, self._pending_messages = self._pending_messages, []
        backlog = heapq.merge(
            ((entry.time_s, 0, index) for index, entry in enumerate(logs)),
            ((time_s, 1, index) for index, (_, time_s, _, _) in enumerate(messages)),
        )
        for _, kind, index in backlog:
            if kind == 0:
                for output in self.outputs:
                    output.write_log(logs[index])
            else:
                output, time_s, topic, message = messages[index]
                output.write_message(time_s, topic, message)

    def _changes(self, frame: FleetFrame) -> list[LogEntry]:
        out = []
        t = frame.time_s
        for robot in frame.robots:
            plan = robot.plan
            if plan is None:
                continue
            seen = (plan.state, plan.hold, plan.leg_index, plan.leg_key, plan.detail)
            if self._plans.get(robot.name) == seen:
                continue
            self._plans[robot.name] = seen
            out.append(LogEntry(t, LogLevel.INFO, robot.name, plan_state_text(plan)))
        for order in frame.orders:
            state = (order.status, order.reason)
            if self._order_states.get(order.order_id) == state:
                continue
            self._order_states[order.order_id] = state
            level = LogLevel.ERROR if order.status is OrderStatus.FAILED else LogLevel.INFO
            reason = f": {order.reason}" if order.reason else ""
            text = f"order {order.order_id} {order.robot} -> {order.station}: "
            out.append(LogEntry(t, level, "mission", text + order.status.value + reason))
        if self._collisions is not None:
            events = self._collisions()
            for event in events[self._collisions_seen :]:
                out.append(
                    LogEntry(
                        t,
                        LogLevel.ERROR,
                        "sim",
                        f"collision at {event.time_s:.2f} s: {' and '.join(event.robots)} with "
                        f"{event.other} ({event.kind}) at ({event.x_m:.3f}, {event.y_m:.3f}) m",
                    )
                )
            self._collisions_seen = len(events)
        return out

    def close(self) -> None:
        """Take a last frame (if time went on since the last one) and finish every output."""
        if self._closed:
            return
        last = self.last_frame
        if last is not None and self.bus.clock.now_s() > last.time_s:
            self.tick()
        if not self._opened:
            self.discard()
            raise InputError("recording: nothing was recorded (no robot pose was ever seen)")
        self._closed = True
        for output in self.outputs:
            output.close()

    def discard(self) -> None:
        """Drop every output's partial file."""
        self._closed = True
        for output in self.outputs:
            output.discard()


def plan_state_text(plan: PlanState) -> str:
    """Return a plan state as one line for humans.

    Parameters
    ----------
    plan : PlanState
        The state.

    Returns
    -------
    str
        E.g. ``"navigate_to_descent, leg 2/4 TRANSIT 1002 -> 2001, holding: queue"``.
    """
    text = plan.state
    if plan.leg_kind:
        text += (
            f", leg {plan.leg_index + 1}/{plan.leg_count} {plan.leg_kind} "
            f"{plan.start_tag} -> {plan.end_tag}"
        )
    if plan.hold:
        text += f", holding: {plan.hold}"
    if plan.detail:
        text += f" ({plan.detail})"
    return text
