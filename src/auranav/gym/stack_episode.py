"""One episode of the whole stack, stepped from outside: the engine of the environments.

An episode is a :class:`~auranav.scenario.runner.FleetRun` of a scenario (the same components
as ``auranav run``: simulator and driver, beacon, field server, a schema controller and a plan
sequencer per robot, mission planner, traffic manager on one in-process bus with a simulated
clock), with its orders submitted. The environments advance its executor by one control period
per step and act on the stack only through the bus:

- *gains*: the learner sends factors on ``/R/feedback`` (sender ``learner``) to
  move-to-target, stay-on-path and avoid-obstacle: the thesis's *Feedback* topic, which the
  motor schemas multiply their vectors with (other senders' factors, e.g. a traffic hold,
  still apply: the gains multiply);
- *drive*: move-robot's tick is taken off the schedule and the learner's ``(v, omega)`` goes
  out on ``/R/cmd_vel`` at move-robot's rate instead (the other schemas, the plan and the
  traffic manager run as before).

It reads back what a robot perceives (ring, floor, the pose estimate of "get pose", the leg's
fields at that estimate) and, for the reward, the simulator's true pose against the leg's
centre line.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from auranav.bus import topics
from auranav.bus.bus import Latest, Publisher
from auranav.bus.messages import DriveCommand, Feedback, FloorValues, RingValues
from auranav.errors import InputError
from auranav.gym.leg_progress import LegLine
from auranav.gym.reward import RewardTerms
from auranav.scenario.runner import FleetRun
from auranav.scenario.spec import Scenario
from auranav.scenario.summary import RunSummary
from auranav.schemas.errors import StaleInput
from auranav.schemas.ids import SchemaId
from auranav.world.leg_fields import LegFieldCache
from auranav.world.route_graph import RouteGraph

GAIN_SCHEMAS: tuple[SchemaId, ...] = (
    SchemaId.MOVE_TO_TARGET,
    SchemaId.STAY_ON_PATH,
    SchemaId.AVOID_OBSTACLE,
)
"""The motor schemas whose output the gains scale, in the order of a gain vector."""

LEARNER_SENDER = "learner"
"""Sender name of the environments' factors on ``/R/feedback``."""

FloatArray = NDArray[np.float32]


@dataclass
class _Progress:
    key: str | None = None
    s_m: float = 0.0


class StackEpisode:
    """The stack of one scenario, running, stepped by the caller.

    Parameters
    ----------
    scenario : Scenario
        What runs (its seed included).
    graph : RouteGraph
        The scenario world's route graph (built once, shared by episodes).
    fields : LegFieldCache
        Its leg-field cache (shared by episodes: legs stay resident).
    lines : dict
        Leg key -> :class:`LegLine`, shared by episodes (filled as legs are met).
    drive_robots : sequence of str
        Robots the learner drives with ``(v, omega)`` instead of move-robot.
    """

    def __init__(
        self,
        scenario: Scenario,
        graph: RouteGraph,
        fields: LegFieldCache,
        lines: dict[str, LegLine],
        drive_robots: Sequence[str] = (),
    ) -> None:
        self.run = FleetRun(scenario, graph=graph, fields=fields)
        self.robots: tuple[str, ...] = tuple(r.name for r in scenario.robots)
        unknown = sorted(set(drive_robots) - set(self.robots))
        if unknown:
            raise InputError(f"robots to drive are not in the scenario: {', '.join(unknown)}")
        rig = self.run.rig
        bus = rig.bus
        self._lines = lines
        self._ring: dict[str, Latest[RingValues]] = {}
        self._floor: dict[str, Latest[FloorValues]] = {}
        self._feedback: dict[str, Publisher[Feedback]] = {}
        self._gains: dict[str, tuple[float, ...]] = {}
        self._progress: dict[str, _Progress] = {}
        self._pose: dict[str, tuple[float, float, float]] = {}
        self._index = {name: i for i, name in enumerate(rig.sim.robot_names)}
        starts = {r.name: (r.x_m, r.y_m, r.heading_rad) for r in scenario.robots}
        for robot in self.robots:
            self._ring[robot] = bus.latest(topics.proximity_ring(robot), RingValues)
            self._floor[robot] = bus.latest(topics.proximity_floor(robot), FloorValues)
            self._feedback[robot] = bus.publisher(topics.feedback(robot), Feedback)
            self._gains[robot] = (1.0,) * len(GAIN_SCHEMAS)
            self._progress[robot] = _Progress()
            self._pose[robot] = starts[robot]  # until the first estimate: the start pose
        self._drive: dict[str, tuple[float, float]] = {}
        for robot in drive_robots:
            self._take_over(robot)
        self._events_seen = 0
        self._wall_s = 0.0
        self.run.submit_orders()
        self._ended = {id(record): record.status for record in self.run.records}

    def _take_over(self, robot: str) -> None:
        controller = self.run.controllers[robot]
        name = f"{robot}/{SchemaId.MOVE_ROBOT.value}"
        executor = self.run.rig.executor
        for job in controller.jobs:
            if job.name == name:
                executor.remove(job)
        publisher = self.run.rig.bus.publisher(topics.cmd_vel(robot), DriveCommand)
        clock = self.run.rig.clock
        self._drive[robot] = (0.0, 0.0)

        def command() -> None:
            v, omega = self._drive[robot]
            publisher.publish(DriveCommand(v, omega, clock.now_s()))

        period_s = controller.config.move_robot.period_s
        executor.add(command, rate_hz=1.0 / period_s, name=f"{robot}/learner_drive")

    # --- acting ---------------------------------------------------------------------------------

    def set_gains(self, robot: str, gains: Sequence[float]) -> None:
        """Set the factors on the robot's motor schemas (sent only when they change).

        Parameters
        ----------
        robot : str
            Robot name.
        gains : sequence of float
            One factor >= 0 per schema of :data:`GAIN_SCHEMAS`.
        """
        new = tuple(float(g) for g in gains)
        if len(new) != len(GAIN_SCHEMAS) or not all(math.isfinite(g) and g >= 0 for g in new):
            raise InputError(
                f"{robot}: gains must be {len(GAIN_SCHEMAS)} finite factors >= 0, got {gains!r}"
            )
        old = self._gains[robot]
        now = self.run.rig.clock.now_s()
        for schema, before, after in zip(GAIN_SCHEMAS, old, new, strict=True):
            if after != before:
                self._feedback[robot].publish(Feedback(LEARNER_SENDER, schema.value, after, now))
        self._gains[robot] = new

    def set_drive(self, robot: str, v_mps: float, omega_radps: float) -> None:
        """Set the drive command the learner sends for a robot it drives.

        Parameters
        ----------
        robot : str
            A robot of ``drive_robots``.
        v_mps, omega_radps : float
            Forward speed, m/s, and turn rate, rad/s.
        """
        if robot not in self._drive:
            raise InputError(f"{robot} is driven by move-robot, not by the learner")
        self._drive[robot] = (float(v_mps), float(omega_radps))

    def advance(self, duration_s: float) -> None:
        """Run the stack for ``duration_s`` seconds of simulated time.

        Parameters
        ----------
        duration_s : float
            Seconds, > 0.
        """
        start = time.perf_counter()
        executor = self.run.rig.executor
        executor.run_until(self.run.rig.clock.now_s() + duration_s)
        self._wall_s += time.perf_counter() - start

    # --- reading --------------------------------------------------------------------------------

    @property
    def time_s(self) -> float:
        """Simulated time of the episode, seconds."""
        return self.run.rig.clock.now_s()

    def pose_estimate(self, robot: str) -> tuple[float, float, float]:
        """Return the robot's pose estimate ("get pose"), the last good one if it is stale.

        Parameters
        ----------
        robot : str
            Robot name.

        Returns
        -------
        (x_m, y_m, heading_rad)
        """
        try:
            pose = self.run.controllers[robot].pose.get().value
        except StaleInput:
            return self._pose[robot]
        self._pose[robot] = (pose.x_m, pose.y_m, pose.heading_rad)
        return self._pose[robot]

    def leg_key(self, robot: str) -> str | None:
        """Return the key of the leg the robot drives (None between orders)."""
        sequencer = self.run.sequencers[robot]
        leg = sequencer.leg
        return leg.key if leg is not None and sequencer.busy else None

    def _line(self, key: str) -> LegLine:
        line = self._lines.get(key)
        if line is None:
            line = LegLine(self.run.polyline(key))
            self._lines[key] = line
        return line

    def observe(self, robot: str) -> dict[str, FloatArray]:
        """Return what the robot perceives (see the environments' observation spaces).

        Parameters
        ----------
        robot : str
            Robot name.

        Returns
        -------
        dict
            ``ring`` (8,), ``floor`` (4,) raw ticks; ``pose`` (3,) estimate (x_m, y_m,
            heading_rad); ``along``, ``toward`` (2,) the leg's fields at the estimate
            (world frame, field units); ``progress`` (1,) fraction of the leg behind the
            estimate (0 without a leg). float32.
        """
        ring = self._ring[robot].value
        floor = self._floor[robot].value
        x, y, heading = self.pose_estimate(robot)
        along = toward = (0.0, 0.0)
        progress = 0.0
        key = self.leg_key(robot)
        if key is not None:
            fields = self.run.field_server.fields(key)
            a = fields.along.at((x, y))
            t = fields.toward.at((x, y))
            along, toward = (float(a[0]), float(a[1])), (float(t[0]), float(t[1]))
            progress = self._line(key).locate(x, y).fraction
        return {
            "ring": np.asarray(ring.ticks if ring is not None else (0,) * 8, dtype=np.float32),
            "floor": np.asarray(floor.ticks if floor is not None else (0,) * 4, dtype=np.float32),
            "pose": np.asarray((x, y, heading), dtype=np.float32),
            "along": np.asarray(along, dtype=np.float32),
            "toward": np.asarray(toward, dtype=np.float32),
            "progress": np.asarray((min(max(progress, 0.0), 1.0),), dtype=np.float32),
        }

    def terms(self) -> dict[str, RewardTerms]:
        """Return each robot's reward terms since the last call (true poses, order outcomes).

        Returns
        -------
        dict
            Robot name -> :class:`RewardTerms`.
        """
        out = {robot: RewardTerms() for robot in self.robots}
        truth = self.run.rig.sim.true_pose
        for robot in self.robots:
            key = self.leg_key(robot)
            state = self._progress[robot]
            if key is None:
                state.key = None
                continue
            x, y = truth[self._index[robot], :2]
            station = self._line(key).locate(float(x), float(y))
            if key == state.key:
                out[robot].progress_m = station.s_m - state.s_m
            state.key, state.s_m = key, station.s_m
            out[robot].xte_mm = 1000.0 * station.distance_m
        for record in self.run.records:
            before = self._ended.get(id(record))
            if record.status != before and record.status in ("succeeded", "failed"):
                if record.status == "succeeded":
                    out[record.robot].succeeded += 1
                else:
                    out[record.robot].failed += 1
            self._ended[id(record)] = record.status
        events = self.run.rig.driver.events
        for event in events[self._events_seen :]:
            for robot in event.robots:
                if robot in out:
                    out[robot].collisions += 1
        self._events_seen = len(events)
        return out

    @property
    def collisions(self) -> int:
        """Collision events so far."""
        return len(self.run.rig.driver.events)

    def orders_ended(self) -> bool:
        """Whether every scenario order has ended."""
        return self.run.orders_ended()

    def order_outcomes(self) -> Mapping[str, list[str]]:
        """Return each robot's order statuses so far, in order."""
        out: dict[str, list[str]] = {robot: [] for robot in self.robots}
        for record in self.run.records:
            out[record.robot].append(record.status)
        return out

    def finish(self) -> RunSummary:
        """End the episode and measure it as ``auranav run`` does (call once)."""
        return self.run.finish(self._wall_s)
