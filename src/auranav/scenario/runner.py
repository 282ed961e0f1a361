"""Run a scenario end to end: the whole AuRA stack on the simulator, measured.

One in-process bus on a SimClock, one executor, in tick order: the simulator and its bus
driver (100 Hz), a beacon and a field server (leg fields from a bounded cache), per robot a
schema controller (the five motor schemas at their preset rates) and a plan sequencer
(10 Hz), the mission planner (10 Hz) holding every order, and the fleet's traffic manager
(``/traffic/permit``: one robot per two-way spur, merges yield to transit traffic). A robot that
starts on the loop between tags is routed from its pose (a start mark of the topology). A robot
left without orders on a spur or on a station another order needs, or whose order failed, parks
on a free one-way side loop's station (:class:`~auranav.planning.parking.FleetParking`, 1 Hz).
The run ends when every scenario order has ended or at the run's time limit (the scenario's per
order times the most orders of one robot; orders still open then fail with that reason). A seed
gives one run.

Figures come from :mod:`auranav.scenario.metrics` on the noise-free tracking log; the leg being
driven at each moment (for the cross-track error) is taken from the plan sequencers' state.
"""

from __future__ import annotations

import logging
import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, replace
from dataclasses import fields as dataclass_fields
from pathlib import Path

import numpy as np

from auranav.errors import InputError
from auranav.planning.config import PlanningConfig, TrafficConfig
from auranav.planning.messages import OrderReport
from auranav.planning.mission_planner import MissionPlanner, order_leg_keys
from auranav.planning.parking import FleetParking
from auranav.planning.path_sequencer import PathSequencer, PlanningError
from auranav.planning.plan_sequencer import PlanSequencer
from auranav.planning.reservation_feed import held_places
from auranav.planning.traffic_manager import TrafficManager, serve_traffic
from auranav.planning.traffic_map import traffic_map_from_graph
from auranav.planning.world_topology import WorldTopology
from auranav.scenario.fleet_activity import FleetActivity, activity_of
from auranav.scenario.fleet_frame import Reservation
from auranav.scenario.metrics import (
    LegInterval,
    LoopCoordinate,
    cross_track,
    min_separation_m,
    passes,
    queue_waits,
)
from auranav.scenario.recorder import RECORD_RATE_HZ, Recorder, RecordingOutput, RecordingScene
from auranav.scenario.sim_rig import ProgressBar, SimRig
from auranav.scenario.spec import Scenario, nominal_speed_mps
from auranav.scenario.summary import OrderRecord, RunSummary
from auranav.schemas.controller import SchemaController
from auranav.services.beacon import Beacon, serve_beacon
from auranav.services.field_server import FieldServer
from auranav.sim.robot_spec import RobotSpec
from auranav.sim.tracking_log import TrackingLog
from auranav.types import Points
from auranav.viz.video import RunVideo
from auranav.world.leg_fields import LegFieldCache
from auranav.world.leg_key import LegKey
from auranav.world.route_graph import RouteGraph, build_route_graph, concatenate
from auranav.world.routes import leg_polyline
from auranav.world.track_parameters import derive_track_parameters

_log = logging.getLogger(__name__)

START_ON_STATION_M = 0.02
"""A robot starting this close to a station tag starts on that station."""
ACTIVITY_HZ = 5.0
"""Rate at which each robot's activity (moving, following, ...) is sampled."""


@dataclass
class _LegLog:
    """Leg switches of one robot: (time, key text or None)."""

    robot: str
    current: str | None = None
    since_s: float = 0.0


class FleetRun:
    """The whole stack of one scenario, built and ready to run.

    Parameters
    ----------
    scenario : Scenario
        What to run.
    tracking_log : TrackingLog or None
        Also write the tracking log there.
    planning : PlanningConfig or None
        Plan sequencer and mission planner settings; order time limits default to the
        scenario's time limit.
    traffic : TrafficConfig or None
        Traffic manager settings (default :class:`TrafficConfig` with the distances derived
        from the world's geometry, :meth:`TrackParameters.traffic_values`).
    graph : RouteGraph or None
        The route graph of the scenario's world, already built (runs of one world share it:
        building it takes seconds); None builds it.
    fields : LegFieldCache or None
        A leg-field cache of that graph to share between runs (legs stay resident); None
        makes one.
    track_spill_dir : Path or None
        Stream the tracking log kept for the figures to this folder instead of memory (long
        runs, :class:`~auranav.scenario.track_recorder.TrackRecorder`).
    """

    def __init__(
        self,
        scenario: Scenario,
        *,
        tracking_log: TrackingLog | None = None,
        planning: PlanningConfig | None = None,
        traffic: TrafficConfig | None = None,
        graph: RouteGraph | None = None,
        fields: LegFieldCache | None = None,
        track_spill_dir: Path | None = None,
    ) -> None:
        self.scenario = scenario
        world = scenario.world
        self.rig = SimRig(
            world,
            scenario.robots,
            tags=world.tags,
            obstacles=scenario.sim.obstacles,
            config=scenario.sim.config,
            seed=scenario.seed,
            tracking_log=tracking_log,
            track_spill_dir=track_spill_dir,
        )
        bus, executor = self.rig.bus, self.rig.executor
        if graph is not None and graph.world is not world:
            raise InputError(
                f"scenario {scenario.name!r}: the route graph given is of world "
                f"{graph.world.name!r}, not of the scenario's world {world.name!r}"
            )
        if fields is not None and graph is not None and fields.graph is not graph:
            raise InputError("the leg-field cache given belongs to another route graph")
        self.graph = graph if graph is not None else build_route_graph(world)
        track = derive_track_parameters(self.graph)  # bands, overlaps, traffic distances
        self.topology = WorldTopology(self.graph, track.route_params())
        self.fields = fields if fields is not None else LegFieldCache(self.graph)
        self._polylines: dict[str, Points] = {}
        self.field_server = FieldServer.of_cache(self.fields)
        serve_beacon(bus, Beacon(self.topology))
        self.path_sequencer = PathSequencer(self.topology)
        config = planning or PlanningConfig(time_limit_s=scenario.time_limit_s)
        traffic_config = traffic or replace(
            TrafficConfig(
                **track.traffic_values([f.name for f in dataclass_fields(TrafficConfig)])
            ),
            nominal_speed_mps=nominal_speed_mps(scenario.schema_config),
        )
        self.traffic = TrafficManager(traffic_map_from_graph(self.graph), traffic_config, bus.clock)
        self.traffic.attach(bus, [robot.name for robot in scenario.robots])
        self.traffic.add_to(executor)
        serve_traffic(bus, self.traffic)
        self.mission = MissionPlanner(self.path_sequencer, bus.clock, config)
        self._starts = {robot.name: self._start_location(robot) for robot in scenario.robots}
        # Load the legs the orders will drive before the clock starts and hold them for the
        # run, so the cache's bound never evicts them (re-plans and parking moves may still
        # load others while running: those stay resident while driven, then within the bound).
        self._order_legs = [
            self.fields.get(key)
            for robot in scenario.robots
            for key in order_leg_keys(
                self.path_sequencer,
                self._starts[robot.name],
                [order.to for order in scenario.orders if order.robot == robot.name],
            )
        ]
        rng = np.random.default_rng(scenario.seed + 1)
        self.controllers: dict[str, SchemaController] = {}
        self.sequencers: dict[str, PlanSequencer] = {}
        self._legs: dict[str, _LegLog] = {}
        self.intervals: list[LegInterval] = []
        for robot in scenario.robots:
            config_of = scenario.schema_config_of(robot.name)  # the preset, own speed if any
            controller = SchemaController(robot.name, config_of, self.field_server)
            controller.attach(bus)
            controller.add_to(executor)
            sequencer = PlanSequencer(
                robot.name,
                self.path_sequencer,
                config,
                np.random.default_rng(rng.integers(2**32)),
                traffic=True,
            )
            sequencer.attach(bus)
            sequencer.add_to(executor)
            self.controllers[robot.name] = controller
            self.sequencers[robot.name] = sequencer
            self.mission.add_robot(sequencer, self._starts[robot.name])
            self._legs[robot.name] = _LegLog(robot.name)
        self.mission.add_to(executor)
        self.traffic.abort_robot = lambda robot, reason: self.sequencers[robot].abort(reason)
        executor.add(self._watch_legs, rate_hz=50.0, name="leg-watch")
        self.activity = FleetActivity(self.sequencers)
        executor.add(self._sample_activity, rate_hz=ACTIVITY_HZ, name="activity")
        self.records: list[OrderRecord] = []
        self._pending: dict[str, deque[tuple[str, OrderRecord]]] = {}
        self._running: dict[str, OrderRecord] = {}  # robot -> its scenario order now open
        self._ready_s: dict[str, float] = {}
        self._where: dict[str, str] = {}  # robot -> where its last queued order ends
        executor.add(self.feed_orders, rate_hz=10.0, name="orders")
        self._reports: dict[int, OrderRecord] = {}
        self.mission.on_report.append(self._on_report)
        self.parking = FleetParking(
            self.mission,
            self.traffic,
            self.topology,
            scenario.time_limit_s,
            has_more=lambda robot: bool(self._pending.get(robot)),
        )
        self.parking.add_to(executor)

    # --- wiring helpers -------------------------------------------------------------------------

    def polyline(self, key_text: str) -> Points:
        """Return the centre line of a leg by its key text (overlaps included).

        Parameters
        ----------
        key_text : str
            ``str(LegKey)``, as the planners and the field server use it.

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

    def _station_tag(self, x_m: float, y_m: float) -> int | None:
        for tag in self.scenario.world.stations:
            if math.hypot(tag.x_m - x_m, tag.y_m - y_m) < START_ON_STATION_M:
                return tag.id
        return None

    def _start_location(self, robot: RobotSpec) -> int:
        """Return a robot's start tag: its station, else a start mark at its pose."""
        tag = self._station_tag(robot.x_m, robot.y_m)
        if tag is not None:
            return tag
        return self.topology.add_start_pose(robot.x_m, robot.y_m, robot.heading_rad)

    def _watch_legs(self) -> None:
        now = self.rig.clock.now_s()
        for name, log in self._legs.items():
            leg = self.sequencers[name].leg
            key = leg.key if leg is not None and self.sequencers[name].busy else None
            if key != log.current:
                self._close_leg(log, now)
                log.current, log.since_s = key, now

    def _close_leg(self, log: _LegLog, now: float) -> None:
        if log.current is not None and now > log.since_s:
            self.intervals.append(
                LegInterval(log.robot, log.since_s, now, self.polyline(log.current), log.current)
            )

    def _on_report(self, report: OrderReport) -> None:
        record = self._reports.get(report.order_id)
        if record is None:
            return
        record.status = report.status.value
        record.reason = report.reason
        if report.started_s >= 0:
            record.start_s = report.started_s
        if report.ended_s >= 0:
            record.end_s = report.ended_s
        if report.status.terminal and self._running.get(report.robot) is record:
            del self._running[report.robot]
            self._ready_s[report.robot] = self.rig.clock.now_s() + self.scenario.dwell_s

    def _sample_activity(self) -> None:
        self.activity.sample(
            self.rig.clock.now_s(),
            {
                name: activity_of(seq.busy, seq.waiting if seq.busy else "")
                for name, seq in self.sequencers.items()
            },
        )

    @property
    def parked(self) -> dict[str, str]:
        """Where each robot without orders stands or parks, and why (for the run log)."""
        return self.parking.parked

    @property
    def run_time_limit_s(self) -> float:
        """The run's time limit: the scenario's per order, times the most orders of one robot.

        Every order keeps the scenario's ``time_limit_s`` from its start; the run as a whole
        may last that long for each order of its busiest robot, so a full line shows up as
        lower throughput, not as orders cut by the clock. The run still ends as soon as every
        order has ended.
        """
        per_robot: dict[str, int] = {}
        for order in self.scenario.orders:
            per_robot[order.robot] = per_robot.get(order.robot, 0) + 1
        return self.scenario.time_limit_s * max((1, *per_robot.values()))

    # --- running --------------------------------------------------------------------------------

    def submit_orders(self) -> None:
        """Record every order of the scenario and hand each robot's first one to the planner.

        A robot's next order goes to the mission planner ``dwell_s`` after its previous one
        ended (:meth:`feed_orders`, 10 Hz), so it stays that long on the station.
        """
        world = self.scenario.world
        where: dict[str, str] = {}
        for robot in self.scenario.robots:
            tag = self._station_tag(robot.x_m, robot.y_m)
            label = world.tag(tag).station if tag is not None else None
            where[robot.name] = label or f"({robot.x_m:.2f}, {robot.y_m:.2f})"
        self._where = where
        for order in self.scenario.orders:
            self.add_order(order.robot, order.to)
        self.feed_orders()

    def add_order(self, robot: str, to: str) -> OrderRecord:
        """Queue one more order for ``robot`` after its others (open-ended runs add them so).

        Call after :meth:`submit_orders`; the order is handed to the mission planner once the
        robot's previous one ended and it dwelt (:meth:`feed_orders`).

        Parameters
        ----------
        robot : str
            A robot of the scenario.
        to : str
            Target station as written (an unknown one fails the order with the reason).

        Returns
        -------
        OrderRecord
            The order's record, updated as it runs.

        Raises
        ------
        InputError
            ``robot`` is not in the scenario.
        """
        if robot not in self.sequencers:
            raise InputError(
                f"scenario {self.scenario.name!r} has no robot {robot!r} "
                f"(robots: {', '.join(self.sequencers)})"
            )
        record = OrderRecord(robot, self._where[robot], to)
        self.records.append(record)
        self._pending.setdefault(robot, deque()).append((to, record))
        try:
            tag = self.path_sequencer.resolve(to)
            self._where[robot] = self.path_sequencer.station_name(tag)
        except PlanningError:
            pass  # the planner fails the order with the reason when it is submitted
        return record

    def feed_orders(self) -> None:
        """Submit each robot's next scenario order once its previous one ended and it dwelt."""
        now = self.rig.clock.now_s()
        for robot, pending in self._pending.items():
            while pending and robot not in self._running and now >= self._ready_s.get(robot, 0.0):
                self.parking.relocate(robot)
                to, record = pending.popleft()
                self._running[robot] = record
                report = self.mission.submit(robot, to)
                self._reports[report.order_id] = record
                self._on_report(report)

    def open_orders(self, robot: str) -> int:
        """Return how many scenario orders of ``robot`` are queued or running."""
        return sum(
            1
            for record in self.records
            if record.robot == robot and record.status not in ("succeeded", "failed")
        )

    def orders_ended(self) -> bool:
        """Return whether every scenario order has ended (parking moves do not count)."""
        return all(record.status in ("succeeded", "failed") for record in self.records)

    def states(self) -> dict[str, str]:
        """Return every robot's plan state, with its hold if any (for the video)."""
        out = {}
        for name, seq in self.sequencers.items():
            hold = seq.hold
            out[name] = f"{seq.state} ({hold})" if hold else seq.state
        return out

    # --- what watchers see (recorder, web view) ---------------------------------------------------

    def true_poses(self) -> dict[str, tuple[float, float, float]] | None:
        """Return every robot's true pose, or None before the simulator's first step.

        Returns
        -------
        dict or None
            Robot -> (x_m, y_m, heading_rad).
        """
        if not self.rig.driver.started:
            return None
        return {
            name: (float(x), float(y), float(th))
            for name, (x, y, th) in zip(
                self.rig.robot_names, self.rig.sim.true_pose.tolist(), strict=True
            )
        }

    def reservations(self) -> list[Reservation]:
        """Return the two-way spurs the traffic manager has granted, with their holders.

        Returns
        -------
        list of Reservation
        """
        return list(held_places(self.traffic))

    def scene(self) -> RecordingScene:
        """Return the world, route graph and robots of this run (for recordings and views).

        Returns
        -------
        RecordingScene
        """
        return RecordingScene(
            self.scenario.name, self.scenario.world, self.graph, tuple(self.rig.robot_names)
        )

    def recorder(
        self, outputs: Sequence[RecordingOutput], *, rate_hz: float = RECORD_RATE_HZ
    ) -> Recorder:
        """Return a recorder of this run, scheduled on its executor.

        Parameters
        ----------
        outputs : sequence of RecordingOutput
            Where to write (the caller closes the recorder after :meth:`run`).
        rate_hz : float
            Frames per second of simulated time.

        Returns
        -------
        Recorder
            True poses, every order (parking moves included), parking notes, spur
            reservations and collisions.
        """
        recorder = Recorder(
            self.rig.bus,
            self.scene(),
            outputs,
            poses=self.true_poses,
            orders=lambda: self.mission.orders,
            notes=lambda: self.parked,
            reservations=self.reservations,
            collisions=lambda: self.rig.driver.events,
            rate_hz=rate_hz,
        )
        recorder.add_to(self.rig.executor)
        return recorder

    def run(
        self, *, video: RunVideo | None = None, video_period_s: float = 0.5, progress: bool = False
    ) -> RunSummary:
        """Submit the orders, run to the end, and measure.

        Parameters
        ----------
        video : RunVideo or None
            Receives a frame every ``video_period_s`` simulated seconds.
        video_period_s : float
            Simulated seconds between frames.
        progress : bool
            Draw a progress bar on stderr.

        Returns
        -------
        RunSummary
        """
        self.submit_orders()
        limit_s = self.run_time_limit_s
        bar = ProgressBar(limit_s, self.scenario.name) if progress else None
        timing = self.rig.run(
            self.orders_ended,
            time_limit_s=limit_s,
            video=video,
            video_period_s=video_period_s,
            states=self.states,
            progress=bar,
        )
        return self.finish(timing.wall_time_s)

    def finish(self, wall_time_s: float) -> RunSummary:
        """End the run where the clock stands and measure it.

        Orders still queued or running fail (with the time-limit reason at the time limit,
        else "run stopped at T s"); the leg being driven is closed. :meth:`run` calls this; a
        caller that steps :attr:`rig`'s executor itself (the gymnasium environments, the live
        view) calls :meth:`submit_orders` first and this once at the end.

        Parameters
        ----------
        wall_time_s : float
            Real time the run took, seconds (for the real-time factor).

        Returns
        -------
        RunSummary
        """
        now = self.rig.clock.now_s()
        for record in self.records:
            if record.status in ("queued", "running"):
                record.reason = (
                    f"run time limit of {self.run_time_limit_s:g} s reached while {record.status}"
                    if now >= self.run_time_limit_s - 1e-6
                    else f"run stopped at {now:.1f} s while {record.status}"
                )
                if record.status == "running":
                    record.end_s = now
                record.status = "failed"
        for log in self._legs.values():
            self._close_leg(log, now)
            log.current = None
        return self._summary(now, wall_time_s)

    def _summary(self, sim_time_s: float, wall_time_s: float) -> RunSummary:
        tracks = self.rig.tracks()
        by_robot = {t.robot: t for t in tracks}
        for record in self.records:
            if not math.isfinite(record.start_s):
                continue
            end = record.end_s if math.isfinite(record.end_s) else math.inf
            legs = [
                LegInterval(i.robot, max(i.start_s, record.start_s), min(i.end_s, end), i.centre_m)
                for i in self.intervals
                if i.robot == record.robot and i.end_s > record.start_s and i.start_s < end
            ]
            stats = cross_track(by_robot[record.robot], legs).stats()
            record.mean_xte_mm, record.max_xte_mm = stats.mean_mm, stats.max_mm
        busy: dict[str, list[tuple[float, float]]] = {}
        for record in self.records:
            if math.isfinite(record.start_s):
                end = record.end_s if math.isfinite(record.end_s) else sim_time_s
                busy.setdefault(record.robot, []).append((record.start_s, end))
        loop = LoopCoordinate(concatenate(self.graph.graph, list(self.graph.loop)))
        overtake_list = passes(tracks, loop)
        config = self.scenario.sim.config
        noise = config.noise
        perception = self.scenario.schema_config.perception
        pose = (
            "fused odometry + tracking fixes"
            if perception.odometry_between_fixes
            else "latest tracking fix"
        ) + f" at {config.rates.tracking_hz:g} Hz"
        noise_text = (
            f"fixes sd {1000 * noise.pose_fix_sd_m:g} mm / {noise.pose_fix_heading_sd_rad:g} rad, "
            f"ring sd {noise.ring_sd_ticks:g} ticks, wheel slip sd {noise.wheel_slip_sd:g}, "
            f"log sd {1000 * noise.tracking_log_sd_m:g} mm"
            if noise.enabled
            else "off"
        )
        sc = self.scenario.schema_config
        rates = (
            f"sim step {1000 * config.rates.step_s:g} ms; move-robot {1 / sc.move_robot.period_s:g}"
            f" Hz, move-to-target {1 / sc.move_to_target.period_s:g} Hz, stay-on-path "
            f"{1 / sc.stay_on_path.period_s:g} Hz, plan sequencer 10 Hz"
        )
        return RunSummary(
            scenario=self.scenario.name,
            orders=self.records,
            collisions=len(self.rig.driver.events),
            min_separation_m=min_separation_m(tracks),
            queue_waits=len(queue_waits(tracks, busy)),
            overtakes=len(overtake_list),
            passes=overtake_list,
            activity=self.activity.seconds,
            parked=dict(self.parking.parked),
            time_limit_s=self.run_time_limit_s,
            deadlocks=self.traffic.wait_for.counts(),
            sim_time_s=sim_time_s,
            wall_time_s=wall_time_s,
            pose_source=pose,
            noise=noise_text,
            rates=rates,
            events=[
                {"time_s": e.time_s, "kind": e.kind, "robots": list(e.robots), "other": e.other}
                for e in self.rig.driver.events
            ],
        )
