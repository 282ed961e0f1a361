"""The node kinds: which components one ``auranav node KIND`` process runs.

=============  =========================================================================
kind           components (liveliness tokens)
=============  =========================================================================
``hub``        the zenoh router of the machine; logs components appearing and vanishing
``sim``        the simulator and its bus driver on the wall clock (``_fleet/simulator``)
``controller`` a robot's schema controller: all five motor schemas, or ``--schemas`` a
               subset, e.g. one schema per process as in the thesis (``R/<schema>`` each)
``planner``    mission planner (orders in the store of ``--data-dir``), beacon, traffic
               manager (its reservations on ``/traffic/reservations``) and parking (as in
               the in-process runner); every robot's plan
               sequencer and schema guard too, unless ``--remote-sequencers``
               (``_fleet/mission_planner``, ``R/plan_sequencer``)
``sequencer``  one robot's plan sequencer and schema guard and a beacon replica, driven by
               the planner over ``/R/drive_plan`` (``R/plan_sequencer``): a planner that
               dies leaves the robot driving its plan
=============  =========================================================================

Every process of a fleet loads the same scenario (``--scenario``, ``--robots``, ``--seed``), so
all agree on the world, the robots and their start poses without any exchange. A launch file
with ``sequencer`` nodes starts its planner with ``--remote-sequencers``
(:mod:`auranav.runtime.remote_sequencer`).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from dataclasses import fields as dataclass_fields
from functools import partial
from pathlib import Path

import numpy as np

from auranav.bus import topics
from auranav.bus.bus import Latest
from auranav.bus.messages import (
    Feedback,
    FloorValues,
    Message,
    Odometry,
    Pose2D,
    PoseFix,
    RfidReading,
    RingValues,
)
from auranav.bus.zenoh_config import ZenohSettings
from auranav.bus.zenoh_liveliness import FLEET, AliveEvent, ComponentId
from auranav.errors import InputError
from auranav.planning.config import PlanningConfig, TrafficConfig
from auranav.planning.messages import (
    TRAFFIC_SENDER,
    PermitKind,
    PermitRequest,
    PlanState,
    plan_state_topic,
)
from auranav.planning.mission_planner import MissionPlanner, PlanDriver
from auranav.planning.parking import FleetParking
from auranav.planning.path_sequencer import PathSequencer
from auranav.planning.plan_sequencer import PlanSequencer
from auranav.planning.progress import Progress, ProgressMonitor
from auranav.planning.reservation_feed import publish_reservations
from auranav.planning.traffic_manager import TrafficManager, serve_traffic
from auranav.planning.traffic_map import traffic_map_from_graph
from auranav.planning.world_topology import WorldTopology
from auranav.runtime.node_host import NodeHost
from auranav.runtime.order_store import OrderStore
from auranav.runtime.persistent_planner import PersistentMissionPlanner
from auranav.runtime.processes import check_niceness
from auranav.runtime.remote_sequencer import PlanServer, RemoteSequencer, plan_action
from auranav.runtime.schema_guard import GUARD_RATE_HZ, SchemaGuard
from auranav.scenario.spec import Scenario, load_scenario, with_robot_count
from auranav.schemas.config import PerceptionConfig
from auranav.schemas.controller import SchemaController
from auranav.schemas.ids import SchemaId
from auranav.services.beacon import Beacon, serve_beacon
from auranav.services.field_server import FieldServer
from auranav.sim.driver import SimDriver
from auranav.sim.simulator import AmiroSim
from auranav.world.leg_fields import LegFieldCache
from auranav.world.route_graph import build_route_graph
from auranav.world.track_parameters import derive_track_parameters
from auranav.world.world import World

REALTIME_SCENARIO = Path(__file__).parent / "launch" / "realtime.yaml"
"""The default scenario with sensor-age limits for components in separate processes."""
NODE_KINDS = ("hub", "sim", "controller", "planner", "sequencer")
"""The kinds ``auranav node`` accepts."""
MAX_CATCH_UP_S = 0.5
"""Most simulated time the simulator node steps in one tick to catch up with the wall clock."""
LAG_WARNING_S = 0.25
"""The simulator node warns when it falls this far (simulated seconds) behind the wall clock."""
PLAN_STATE_REPEAT_HZ = 2.0
"""The planner republishes every robot's plan state this often (for late listeners)."""
ON_STATION_M = 0.06
"""A robot this close to a station tag stands on that station (a robot that arrived stops with
its wheels on the crossbar, a few centimetres from the tag; RFID reads within 0.10 m)."""
STEP_RECORD_HZ = 10.0
"""Rate at which the planner stores the steps of the running orders."""
REMOTE_SERVICE_TIMEOUT_S = 5.0
"""Least timeout (bus seconds) of a schema's beacon calls: the beacon runs in the planner's
process, and a process on a loaded machine may wait seconds for a core (0.5 s in one process;
a whole fleet stood still for 7 s with load 47 on 2 cores)."""
REMOTE_ACCEPT_TIMEOUT_S = 10.0
"""Least time (bus seconds) a plan sequencer gives a schema process to accept a goal."""
REMOTE_TRAFFIC_TIMEOUT_S = 2.0
"""Least timeout (bus seconds) of a permit request (unanswered: the robot holds, asks again)."""

_log = logging.getLogger(__name__)


@dataclass(frozen=True)
class NodeSpec:
    """What one node process runs.

    Parameters
    ----------
    kind : str
        One of :data:`NODE_KINDS`.
    scenario : str
        Built-in scenario name or YAML file (world, robots, presets).
    robots : int or None
        Robots ``amiro1..N`` instead of the scenario's (as ``auranav run --robots``).
    seed : int or None
        Override the scenario's seed.
    robot : str or None
        The robot of a ``controller``.
    schemas : tuple of str
        Schema ids a ``controller`` hosts (empty: all five).
    speed : float
        Wall-clock speed factor.
    data_dir : Path
        Where the ``planner`` keeps its order store.
    name : str or None
        Node name (default from kind, robot and schemas).
    nice : int or None
        Niceness a launcher starts the process at (None: inherited). Not used by the node.
    outage_limit_s : float
        ``planner``: bus seconds a robot's motor schemas may be unreachable (a dead process,
        a lost link between machines) before its running order fails; 0: no limit (the
        order's time limit ends it). ``sequencer``: the same, for its robot.
    remote_sequencers : bool
        ``planner``: the plan sequencers run as ``sequencer`` nodes (driven over the bus).
    parking : bool
        ``planner``: robots without orders leave spurs and stations a running order needs
        (:class:`~auranav.planning.parking.FleetParking`, as in-process); False: every robot
        stays where its last order left it.
    """

    kind: str
    scenario: str = "default"
    robots: int | None = None
    seed: int | None = None
    robot: str | None = None
    schemas: tuple[str, ...] = field(default=())
    speed: float = 1.0
    data_dir: Path = Path("data")
    name: str | None = None
    nice: int | None = None
    outage_limit_s: float = 0.0
    remote_sequencers: bool = False
    parking: bool = True

    def __post_init__(self) -> None:
        if self.kind not in NODE_KINDS:
            raise InputError(f"unknown node kind {self.kind!r}; kinds: {', '.join(NODE_KINDS)}")
        if self.kind in ("controller", "sequencer") and not self.robot:
            raise InputError(f"a {self.kind} node needs --robot")
        known = {s.value for s in SchemaId}
        for schema in self.schemas:
            if schema not in known:
                raise InputError(f"unknown schema {schema!r}; schemas: {', '.join(sorted(known))}")
        if not (math.isfinite(self.speed) and 0 < self.speed <= 100):
            raise InputError(f"speed must be in (0, 100], got {self.speed!r}")
        if self.nice is not None:
            check_niceness(self.nice)
        if not (math.isfinite(self.outage_limit_s) and self.outage_limit_s >= 0):
            raise InputError(f"outage_limit_s must be >= 0 s, got {self.outage_limit_s!r}")

    @property
    def node_name(self) -> str:
        """The node's name on the bus."""
        if self.name:
            return self.name
        if self.kind == "controller":
            part = "_".join(self.schemas) if self.schemas else "controller"
            return f"{self.robot}_{part}"
        if self.kind == "sequencer":
            return f"{self.robot}_sequencer"
        return self.kind

    def load_scenario(self) -> Scenario:
        """Return the scenario with ``robots`` and ``seed`` applied.

        Returns
        -------
        Scenario
            The scenario every process of the fleet agrees on.
        """
        scenario = load_scenario(self.scenario)
        if self.seed is not None:
            scenario = replace(scenario, sim=replace(scenario.sim, seed=self.seed))
        if self.robots is not None:
            scenario = with_robot_count(scenario, self.robots)
        return scenario


def build_node(spec: NodeSpec, settings: ZenohSettings) -> NodeHost:
    """Build the process of ``spec`` (ready for :meth:`NodeHost.run`).

    Parameters
    ----------
    spec : NodeSpec
        What to run.
    settings : ZenohSettings
        How to join the zenoh network (a ``hub`` node takes the hub role itself).

    Returns
    -------
    NodeHost
        The host with its components added and liveliness tokens declared.
    """
    if spec.kind == "hub":
        return _hub(spec, settings.with_role("hub"))
    scenario = spec.load_scenario()
    host = NodeHost(spec.node_name, settings, speed=spec.speed)
    if spec.kind == "sim":
        _sim(host, scenario)
    elif spec.kind == "controller":
        assert spec.robot is not None
        _controller(host, scenario, spec.robot, spec.schemas)
    elif spec.kind == "sequencer":
        assert spec.robot is not None
        _sequencer(host, scenario, spec.robot, spec.outage_limit_s or None)
    else:
        _planner(
            host,
            scenario,
            spec.data_dir,
            spec.outage_limit_s or None,
            remote_sequencers=spec.remote_sequencers,
            parking=spec.parking,
        )
    return host


# --- hub ------------------------------------------------------------------------------------------


def _hub(spec: NodeSpec, settings: ZenohSettings) -> NodeHost:
    host = NodeHost(spec.node_name, settings, speed=spec.speed)

    def log_event(event: AliveEvent) -> None:
        what = "up" if event.alive else "DOWN"
        _log.info("component %s %s", event.component, what)

    host.transport.watch_alive(log_event)
    return host


# --- simulator ------------------------------------------------------------------------------------


def _sim(host: NodeHost, scenario: Scenario) -> None:
    world = scenario.world
    sim = AmiroSim(
        world,
        scenario.robots,
        tags=world.tags,
        obstacles=scenario.sim.obstacles,
        config=scenario.sim.config,
    )
    driver = SimDriver(sim, host.bus, seed=scenario.seed)
    host.executor.add(WallClockStepper(driver).tick, rate_hz=driver.rate_hz, name="sim")
    host.declare_alive(ComponentId(FLEET, "simulator"))
    _log.info(
        "simulator: %d robot(s) at %g x real time: %s",
        len(scenario.robots),
        host.clock.speed,
        ", ".join(r.name for r in scenario.robots),
    )


class WallClockStepper:
    """Step a :class:`~auranav.sim.driver.SimDriver` so that simulated time keeps up with the clock.

    The driver advances one fixed step per tick and stamps its messages with its start time
    plus the simulated time. On the wall clock an executor that falls behind skips the ticks it
    missed, so a simulator process that waits for a core (a loaded machine) would fall behind
    the wall clock for good, a little more at every stall, and every sensor message would look
    that much older to the schemas (until they fail the order for stale inputs). This stepper
    runs as many steps as the clock says are due (at most :data:`MAX_CATCH_UP_S` of simulated
    time per tick, the rest at the next ticks), as a real robot keeps moving while its
    controller waits; it warns when it is more than :data:`LAG_WARNING_S` behind.

    Parameters
    ----------
    driver : SimDriver
        The driver (its bus clock is the wall clock of the node).
    """

    def __init__(self, driver: SimDriver) -> None:
        self.driver = driver
        self.step_s = 1.0 / driver.rate_hz
        self.max_steps = max(1, round(MAX_CATCH_UP_S / self.step_s))
        self.caught_up_steps = 0
        """Steps run beyond one per tick, so far."""
        self.max_lag_s = 0.0
        """The largest lag seen before catching up, simulated seconds."""
        self._t0_s = 0.0
        self._lagging = False

    def tick(self) -> None:
        """Run the simulator steps due by now (schedule at ``driver.rate_hz``)."""
        driver = self.driver
        if not driver.started:
            self._t0_s = driver.bus.clock.now_s()
            driver.tick()  # starts the driver: readings at time 0
            return
        due = round((driver.bus.clock.now_s() - self._t0_s) / self.step_s)
        behind = due - driver.sim.steps
        lag_s = (behind - 1) * self.step_s
        self.max_lag_s = max(self.max_lag_s, lag_s)
        if lag_s > LAG_WARNING_S and not self._lagging:
            _log.warning("simulator %.3f s behind the wall clock: catching up", lag_s)
        self._lagging = lag_s > LAG_WARNING_S
        steps = min(behind, self.max_steps)
        self.caught_up_steps += max(0, steps - 1)
        for _ in range(steps):
            driver.tick()


# --- schema controller ----------------------------------------------------------------------------


class SchemaSubset(SchemaController):
    """A schema controller that serves and ticks only some of its schemas.

    It keeps only the hosted schemas in ``schemas``; the base class attaches and schedules
    exactly those.

    Parameters
    ----------
    robot : str
        Robot name.
    config : SchemaConfig
        All schema settings of the robot.
    fields : FieldSource
        The field server.
    hosted : iterable of SchemaId
        The schemas this process runs.
    """

    def __init__(self, robot, config, fields, hosted: Iterable[SchemaId]) -> None:  # type: ignore[no-untyped-def]
        super().__init__(robot, config, fields)
        hosted = frozenset(hosted)
        self.schemas = {i: s for i, s in self.schemas.items() if i in hosted}


def _field_server(scenario: Scenario) -> FieldServer:
    return FieldServer.of_cache(LegFieldCache(build_route_graph(scenario.world)))


def _controller(host: NodeHost, scenario: Scenario, robot: str, schemas: tuple[str, ...]) -> None:
    names = [r.name for r in scenario.robots]
    if robot not in names:
        raise InputError(f"unknown robot {robot!r}; robots of the scenario: {', '.join(names)}")
    hosted = [SchemaId(s) for s in schemas] if schemas else list(SchemaId)
    config = scenario.schema_config_of(robot)
    config = replace(
        config, service_timeout_s=max(config.service_timeout_s, REMOTE_SERVICE_TIMEOUT_S)
    )
    controller = SchemaSubset(robot, config, _field_server(scenario), hosted)
    controller.attach(host.bus)
    controller.add_to(host.executor)
    for schema_id in hosted:
        host.declare_alive(ComponentId(robot, schema_id.value))
    _wait_for_inputs(host, robot, config.perception)
    _log.info("%s: motor schemas %s", robot, ", ".join(s.value for s in hosted))


def _wait_for_inputs(host: NodeHost, robot: str, perception: PerceptionConfig) -> None:
    """Make a controller ready only once every sensor topic of its robot is fresh.

    A restarted schema process that accepted the goals the schema guard sends again before its
    first messages arrived would fail them as stale; so its liveliness tokens (which make the
    guard send them) appear only once it has heard, within its own age limits, each topic.
    """
    inputs: dict[str, tuple[type[Message], float]] = {
        topics.pose(robot): (PoseFix, perception.max_fix_age_s),
        topics.odom(robot): (Odometry, perception.max_odom_age_s),
        topics.proximity_ring(robot): (RingValues, perception.max_ring_age_s),
        topics.proximity_floor(robot): (FloorValues, perception.max_floor_age_s),
        topics.rfid_tag_list(robot): (RfidReading, perception.max_rfid_age_s),
    }
    latest: list[tuple[Latest[Message], float]] = [
        (host.bus.latest(topic, kind), age_s) for topic, (kind, age_s) in inputs.items()
    ]
    host.ready_when(
        lambda: all(x.fresh(age_s) is not None for x, age_s in latest),
        "fresh messages on " + ", ".join(inputs),
    )


# --- planner --------------------------------------------------------------------------------------


@dataclass
class PlannerParts:
    """The planner process's components (for tests and the status command).

    Parameters
    ----------
    mission : PersistentMissionPlanner
        The mission planner with its store.
    sequencers : dict
        Robot -> plan sequencer (or handle on a remote one).
    guards : dict
        Robot -> schema guard (none with remote sequencers: they keep their own).
    """

    mission: PersistentMissionPlanner
    sequencers: dict[str, PlanDriver]
    guards: dict[str, SchemaGuard]


def _planner(
    host: NodeHost,
    scenario: Scenario,
    data_dir: Path,
    outage_limit_s: float | None = None,
    *,
    remote_sequencers: bool = False,
    parking: bool = True,
) -> PlannerParts:
    bus, executor = host.bus, host.executor
    world = scenario.world
    graph = build_route_graph(world)
    track = derive_track_parameters(graph)  # bands, overlaps, traffic distances
    topology = WorldTopology(graph, track.route_params())
    serve_beacon(bus, Beacon(topology))
    path_sequencer = PathSequencer(topology)
    config = remote_planning_config(PlanningConfig(time_limit_s=scenario.time_limit_s))
    robots = [robot.name for robot in scenario.robots]
    traffic = TrafficManager(
        traffic_map_from_graph(graph),
        TrafficConfig(**track.traffic_values([f.name for f in dataclass_fields(TrafficConfig)])),
        bus.clock,
    )
    traffic.attach(bus, robots)
    traffic.add_to(executor)
    serve_traffic(bus, traffic)
    publish_reservations(bus, traffic, executor)  # for auranav view and record
    store = OrderStore.in_directory(data_dir)
    planner = MissionPlanner(path_sequencer, bus.clock, config)
    mission = PersistentMissionPlanner(planner, store)
    sequencers: dict[str, PlanDriver] = {}
    guards: dict[str, SchemaGuard] = {}
    for robot in scenario.robots:
        if remote_sequencers:
            sequencers[robot.name] = RemoteSequencer(
                bus, robot.name, topology, accept_timeout_s=config.accept_timeout_s
            )
            continue
        sequencer = _guarded_sequencer(host, scenario, robot.name, path_sequencer, config)
        guard = _schema_guard(host, sequencer, outage_limit_s)
        guard.on_outage.append(partial(_fail_running, planner, robot.name))
        sequencers[robot.name] = sequencer
        guards[robot.name] = guard
    traffic.abort_robot = lambda robot, reason: sequencers[robot].abort(reason)
    poses = {name: bus.latest(topics.pose(name), PoseFix) for name in robots}
    releases = {name: bus.publisher(topics.feedback(name), Feedback) for name in robots}

    def relocalise() -> bool:
        fixes = {name: latest.fresh(config.pose_max_age_s) for name, latest in poses.items()}
        if any(fix is None for fix in fixes.values()):
            return False
        for name, fix in fixes.items():
            assert fix is not None
            location = relocalised_tag(world, topology, fix.pose)
            _log.info(
                "%s: re-localised at (%.3f, %.3f) m: %s",
                name,
                fix.pose.x_m,
                fix.pose.y_m,
                path_sequencer.station_name(location) if location >= 0 else "on the line",
            )
            planner.add_robot(sequencers[name], location)
        for name, fix in fixes.items():  # spurs held before the restart are held again
            assert fix is not None
            _hold_spur_again(traffic, name, (fix.pose.x_m, fix.pose.y_m))
        for name in robots:  # a hold of a planner that died ends; the new one holds anew
            releases[name].publish(Feedback(TRAFFIC_SENDER, None, 1.0, bus.clock.now_s()))
        planner.locate = partial(_locate, world, topology, poses, config.pose_max_age_s)
        planner.add_to(executor)
        if parking:  # robots without orders leave spurs and needed stations, as in-process
            # (the parking orders go to the planner directly: they are not kept in the store)
            parker = FleetParking(planner, traffic, topology, scenario.time_limit_s)
            parker.add_to(executor)
            executor.add(partial(_log_parking, parker, {}), rate_hz=1.0, name="parking-log")
        mission.serve(bus)
        mission.restore()
        executor.add(mission.record_steps, rate_hz=STEP_RECORD_HZ, name="order-steps")
        return True

    host.ready_when(relocalise, "a live pose of every robot (re-localisation)")
    if not remote_sequencers:
        _republish_plan_states(
            host, [s for s in sequencers.values() if isinstance(s, PlanSequencer)]
        )
    host.declare_alive(ComponentId(FLEET, "mission_planner"))
    _log.info("mission planner: robots %s, orders in %s", ", ".join(robots), store.path)
    return PlannerParts(mission, sequencers, guards)


def _log_parking(parking: FleetParking, logged: dict[str, str]) -> None:
    """Log where each robot without orders parks or stays, once per change (the run log)."""
    for robot, note in parking.parked.items():
        if logged.get(robot) != note:
            logged[robot] = note
            _log.info("parking: %s %s", robot, note)


def _hold_spur_again(traffic: TrafficManager, robot: str, position_m: tuple[float, float]) -> None:
    """Give a robot standing in a two-way spur that spur's reservation (a planner restart).

    The reservation is asked for as the robot's plan sequencer would have at the descent fork
    (``ENTER_SPUR``): nobody holds it after a restart, so the robot inside gets it, and a robot
    that waited for the spur before the restart is held again when its resumed plan asks.
    """
    traffic.update_pose(robot, position_m)
    margin = traffic.config.spur_region_margin_m
    for track in traffic.map.side_tracks:
        if track.two_way and traffic.map.inside(track, position_m, margin):
            answer = traffic.permit(PermitRequest(robot, PermitKind.ENTER_SPUR, track.descent_tag))
            _log.info(
                "%s stands in the spur of %s: reservation %s",
                robot,
                track.station,
                "held again" if answer.granted else f"not granted ({answer.reason})",
            )


def _guarded_sequencer(
    host: NodeHost,
    scenario: Scenario,
    robot: str,
    path_sequencer: PathSequencer,
    config: PlanningConfig,
) -> PlanSequencer:
    """Build, attach and schedule one robot's plan sequencer (its escape noise seeded per robot)."""
    names = [r.name for r in scenario.robots]
    seed = np.random.default_rng(scenario.seed + 1).integers(2**32, size=len(names))
    sequencer = PlanSequencer(
        robot,
        path_sequencer,
        config,
        np.random.default_rng(seed[names.index(robot)]),
        traffic=True,
    )
    sequencer.attach(host.bus)
    sequencer.add_to(host.executor)
    host.declare_alive(ComponentId(robot, "plan_sequencer"))
    return sequencer


def _schema_guard(
    host: NodeHost, sequencer: PlanSequencer, outage_limit_s: float | None
) -> SchemaGuard:
    """Put a schema guard beside a plan sequencer: it holds the robot while a schema is down."""
    robot = sequencer.robot
    guard = SchemaGuard(host.bus, host.transport, robot, outage_limit_s=outage_limit_s)
    host.executor.add(guard.tick, rate_hz=GUARD_RATE_HZ, name=f"{robot}/guard")
    _wait_while_down(sequencer, guard)
    guard.on_back.append(partial(_hold_again, sequencer))
    return guard


def _republish_plan_states(host: NodeHost, sequencers: list[PlanSequencer]) -> None:
    """Publish every sequencer's plan state at :data:`PLAN_STATE_REPEAT_HZ` (late listeners)."""
    publishers = [(s, host.bus.publisher(plan_state_topic(s.robot), PlanState)) for s in sequencers]

    def republish() -> None:
        for sequencer, publisher in publishers:
            publisher.publish(sequencer.plan_state())

    host.executor.add(republish, rate_hz=PLAN_STATE_REPEAT_HZ, name="plan-states")


# --- plan sequencer -------------------------------------------------------------------------------


def _sequencer(
    host: NodeHost, scenario: Scenario, robot: str, outage_limit_s: float | None
) -> PlanSequencer:
    names = [r.name for r in scenario.robots]
    if robot not in names:
        raise InputError(f"unknown robot {robot!r}; robots of the scenario: {', '.join(names)}")
    bus = host.bus
    topology = WorldTopology(build_route_graph(scenario.world))
    serve_beacon(bus, Beacon(topology))  # a replica: the schemas' calls outlive the planner
    config = remote_planning_config(PlanningConfig(time_limit_s=scenario.time_limit_s))
    sequencer = _guarded_sequencer(host, scenario, robot, PathSequencer(topology), config)
    guard = _schema_guard(host, sequencer, outage_limit_s)
    guard.on_outage.append(sequencer.abort)
    PlanServer(bus, sequencer, topology)
    _republish_plan_states(host, [sequencer])
    pose = bus.latest(topics.pose(robot), PoseFix)
    host.ready_when(
        lambda: pose.fresh(config.pose_max_age_s) is not None, f"a live pose on {pose.topic}"
    )
    _log.info("%s: plan sequencer (guard, beacon replica) on %s", robot, plan_action(robot))
    return sequencer


def _fail_running(planner: MissionPlanner, robot: str, reason: str) -> None:
    """Fail ``robot``'s running order (its schemas stayed unreachable too long)."""
    order_id = planner.running(robot) if robot in planner.robots else None
    if order_id is not None:
        planner.fail(order_id, reason)


def _hold_again(sequencer: PlanSequencer, schema: str) -> None:
    """Send a returning schema process the traffic hold its robot is under (if it is)."""
    if sequencer.hold:
        bus = sequencer.bus
        bus.publisher(topics.feedback(sequencer.robot), Feedback).publish(
            Feedback(TRAFFIC_SENDER, None, 0.0, bus.clock.now_s())
        )


def _locate(
    world: World,
    topology: WorldTopology,
    poses: dict[str, Latest[PoseFix]],
    max_age_s: float,
    robot: str,
) -> int | None:
    """Return where ``robot`` stands by its live pose (None without a fresh one)."""
    fix = poses[robot].fresh(max_age_s)
    return None if fix is None else relocalised_tag(world, topology, fix.pose)


def relocalised_tag(world: World, topology: WorldTopology, pose: Pose2D) -> int:
    """Return where a robot at ``pose`` starts its next plan: a station, or a start mark.

    Parameters
    ----------
    world : World
        The world.
    topology : WorldTopology
        The planner's topology (a start mark is added to it).
    pose : Pose2D
        The robot's live pose (a tracking fix).

    Returns
    -------
    int
        The tag of the station it stands on (within :data:`ON_STATION_M`), else the id of a
        new start mark at the pose (routes start there).
    """
    for tag in world.stations:
        if math.hypot(tag.x_m - pose.x_m, tag.y_m - pose.y_m) < ON_STATION_M:
            return int(tag.id)
    return topology.add_start_pose(pose.x_m, pose.y_m, pose.theta_rad)


def remote_planning_config(config: PlanningConfig) -> PlanningConfig:
    """Return ``config`` with the timeouts of calls that cross processes at least the remote ones.

    Parameters
    ----------
    config : PlanningConfig
        The planning settings of one process.

    Returns
    -------
    PlanningConfig
        ``accept_timeout_s`` at least :data:`REMOTE_ACCEPT_TIMEOUT_S`, ``traffic_timeout_s``
        at least :data:`REMOTE_TRAFFIC_TIMEOUT_S`.
    """
    return replace(
        config,
        accept_timeout_s=max(config.accept_timeout_s, REMOTE_ACCEPT_TIMEOUT_S),
        traffic_timeout_s=max(config.traffic_timeout_s, REMOTE_TRAFFIC_TIMEOUT_S),
    )


class _GuardedProgress(ProgressMonitor):
    """A plan sequencer's progress monitor that counts time with a motor schema down as waiting.

    The guard stops the robot while a schema process is down; without this the plan sequencer
    would call it stalled after ``stall_window_s`` (6 s) and re-plan, sending goals to the dead
    server, and fail the order ("no server ... accepted the goal"), although the robot resumes
    when the process returns (a restart on a loaded machine can take longer than the window).
    """

    def __init__(self, window_s: float, distance_m: float, guard: SchemaGuard) -> None:
        super().__init__(window_s, distance_m)
        self.guard = guard

    def observe(
        self, t_s: float, position_m: tuple[float, float] | None, *, waiting: bool
    ) -> Progress:
        """Observe as the base class, waiting also while a schema is down or the pose missing.

        A missing pose is the simulator's (or the link's) outage, not the robot's stall: the
        schemas fail on stale inputs by their own limits if it lasts.
        """
        held = waiting or bool(self.guard.down) or position_m is None
        return super().observe(t_s, position_m, waiting=held)


def _wait_while_down(sequencer: PlanSequencer, guard: SchemaGuard) -> None:
    # The plan sequencer has no public way to suspend its stall watch (requested from the
    # planning helper: e.g. PlanSequencer.progress_monitor or a hold that does not publish
    # traffic feedback); until then its monitor is replaced by the guarded one.
    monitor = sequencer._monitor
    sequencer._monitor = _GuardedProgress(monitor.stall_window_s, monitor.stall_distance_m, guard)
