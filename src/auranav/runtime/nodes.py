"""The node kinds: which components one ``auranav node KIND`` process runs.

=============  =========================================================================
kind           components (liveliness tokens)
=============  =========================================================================
``hub``        the zenoh router of the machine; logs components appearing and vanishing
``sim``        the simulator and its bus driver on the wall clock (``_fleet/simulator``)
``controller`` a robot's schema controller: all five motor schemas, or ``--schemas`` a
               subset, e.g. one schema per process as in the thesis (``R/<schema>`` each)
``planner``    mission planner (orders in the store of ``--data-dir``), every robot's plan
               sequencer and schema guard, beacon and traffic manager
               (``_fleet/mission_planner``, ``R/plan_sequencer``)
=============  =========================================================================

Every process of a fleet loads the same scenario (``--scenario``, ``--robots``, ``--seed``), so
all agree on the world, the robots and their start poses without any exchange. The plan
sequencers run in the planner's process because the mission planner drives them by method
calls (``start(plan, on_finished)``, ``abort``), not over the bus; splitting them off needs an
action between the two (reported to the planning helper).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from auranav.bus.zenoh_config import ZenohSettings
from auranav.bus.zenoh_liveliness import FLEET, AliveEvent, ComponentId
from auranav.errors import InputError
from auranav.planning.config import PlanningConfig, TrafficConfig
from auranav.planning.messages import PlanState, plan_state_topic
from auranav.planning.mission_planner import MissionPlanner
from auranav.planning.path_sequencer import PathSequencer
from auranav.planning.plan_sequencer import PlanSequencer
from auranav.planning.progress import Progress, ProgressMonitor
from auranav.planning.traffic_manager import TrafficManager, serve_traffic
from auranav.planning.traffic_map import traffic_map_from_graph
from auranav.planning.world_topology import WorldTopology
from auranav.runtime.node_host import NodeHost
from auranav.runtime.order_store import OrderStore
from auranav.runtime.persistent_planner import PersistentMissionPlanner
from auranav.runtime.processes import check_niceness
from auranav.runtime.schema_guard import GUARD_RATE_HZ, SchemaGuard
from auranav.scenario.spec import Scenario, load_scenario, with_robot_count
from auranav.schemas.controller import SchemaController
from auranav.schemas.ids import SchemaId
from auranav.services.beacon import Beacon, serve_beacon
from auranav.services.field_server import FieldServer, LegFields
from auranav.sim.driver import SimDriver
from auranav.sim.simulator import AmiroSim
from auranav.world.leg_fields import LegFieldCache
from auranav.world.route_graph import build_route_graph

REALTIME_SCENARIO = Path(__file__).parent / "launch" / "realtime.yaml"
"""The default scenario with sensor-age limits for components in separate processes."""
NODE_KINDS = ("hub", "sim", "controller", "planner")
"""The kinds ``auranav node`` accepts."""
MAX_CATCH_UP_S = 0.5
"""Most simulated time the simulator node steps in one tick to catch up with the wall clock."""
LAG_WARNING_S = 0.25
"""The simulator node warns when it falls this far (simulated seconds) behind the wall clock."""
PLAN_STATE_REPEAT_HZ = 2.0
"""The planner republishes every robot's plan state this often (for late listeners)."""
START_ON_STATION_M = 0.02
"""A robot starting this close to a station tag starts on that station."""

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

    def __post_init__(self) -> None:
        if self.kind not in NODE_KINDS:
            raise InputError(f"unknown node kind {self.kind!r}; kinds: {', '.join(NODE_KINDS)}")
        if self.kind == "controller" and not self.robot:
            raise InputError("a controller node needs --robot")
        known = {s.value for s in SchemaId}
        for schema in self.schemas:
            if schema not in known:
                raise InputError(f"unknown schema {schema!r}; schemas: {', '.join(sorted(known))}")
        if not (math.isfinite(self.speed) and 0 < self.speed <= 100):
            raise InputError(f"speed must be in (0, 100], got {self.speed!r}")
        if self.nice is not None:
            check_niceness(self.nice)

    @property
    def node_name(self) -> str:
        """The node's name on the bus."""
        if self.name:
            return self.name
        if self.kind == "controller":
            part = "_".join(self.schemas) if self.schemas else "controller"
            return f"{self.robot}_{part}"
        return self.kind

    def load_scenario(self) -> Scenario:
        """Return the scenario with ``robots`` and ``seed`` applied.

        Returns
        -------
        Scenario
            The scenario every process of the fleet agrees on.
        """
        from dataclasses import replace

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
    else:
        _planner(host, scenario, spec.data_dir)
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
    cache = LegFieldCache(build_route_graph(scenario.world))
    served: dict[str, LegFields] = {}

    def leg_fields(key_text: str) -> LegFields:
        found = served.get(key_text)
        if found is None:
            fields = cache.get(key_text)
            found = LegFields(fields.along, fields.toward, fields.key.band_m)
            served[key_text] = found
        return found

    return FieldServer(leg_fields)


def _controller(host: NodeHost, scenario: Scenario, robot: str, schemas: tuple[str, ...]) -> None:
    names = [r.name for r in scenario.robots]
    if robot not in names:
        raise InputError(f"unknown robot {robot!r}; robots of the scenario: {', '.join(names)}")
    hosted = [SchemaId(s) for s in schemas] if schemas else list(SchemaId)
    controller = SchemaSubset(
        robot, scenario.schema_config_of(robot), _field_server(scenario), hosted
    )
    controller.attach(host.bus)
    controller.add_to(host.executor)
    for schema_id in hosted:
        host.declare_alive(ComponentId(robot, schema_id.value))
    _log.info("%s: motor schemas %s", robot, ", ".join(s.value for s in hosted))


# --- planner --------------------------------------------------------------------------------------


@dataclass
class PlannerParts:
    """The planner process's components (for tests and the status command).

    Parameters
    ----------
    mission : PersistentMissionPlanner
        The mission planner with its store.
    sequencers : dict
        Robot -> plan sequencer.
    guards : dict
        Robot -> schema guard.
    """

    mission: PersistentMissionPlanner
    sequencers: dict[str, PlanSequencer]
    guards: dict[str, SchemaGuard]


def _planner(host: NodeHost, scenario: Scenario, data_dir: Path) -> PlannerParts:
    bus, executor = host.bus, host.executor
    world = scenario.world
    graph = build_route_graph(world)
    topology = WorldTopology(graph)
    serve_beacon(bus, Beacon(topology))
    path_sequencer = PathSequencer(topology)
    config = PlanningConfig(time_limit_s=scenario.time_limit_s)
    robots = [robot.name for robot in scenario.robots]
    traffic = TrafficManager(traffic_map_from_graph(graph), TrafficConfig(), bus.clock)
    traffic.attach(bus, robots)
    traffic.add_to(executor)
    serve_traffic(bus, traffic)
    store = OrderStore.in_directory(data_dir)
    locations, lost = PersistentMissionPlanner.start_locations(store, bus.clock.now_s())
    planner = MissionPlanner(path_sequencer, bus.clock, config)
    rng = np.random.default_rng(scenario.seed + 1)
    sequencers: dict[str, PlanSequencer] = {}
    guards: dict[str, SchemaGuard] = {}
    for robot in scenario.robots:
        sequencer = PlanSequencer(
            robot.name,
            path_sequencer,
            config,
            np.random.default_rng(rng.integers(2**32)),
            traffic=True,
        )
        sequencer.attach(bus)
        sequencer.add_to(executor)
        sequencers[robot.name] = sequencer
        location: int | None
        if robot.name in lost:
            location = None
            _log.warning("%s: its order was cut by the restart; position unknown", robot.name)
        elif robot.name in locations:
            location = locations[robot.name]
        else:
            location = _start_location(world, topology, robot)
        planner.add_robot(sequencer, location)
        guard = SchemaGuard(bus, host.transport, robot.name)
        executor.add(guard.tick, rate_hz=GUARD_RATE_HZ, name=f"{robot.name}/guard")
        _wait_while_down(sequencer, guard)
        guards[robot.name] = guard
        host.declare_alive(ComponentId(robot.name, "plan_sequencer"))
    planner.add_to(executor)
    traffic.abort_robot = lambda robot, reason: sequencers[robot].abort(reason)
    mission = PersistentMissionPlanner(planner, store)
    mission.serve(bus)
    mission.restore()
    publishers = {r: bus.publisher(plan_state_topic(r), PlanState) for r in sequencers}

    def republish() -> None:
        for name, sequencer in sequencers.items():
            publishers[name].publish(sequencer.plan_state())

    executor.add(republish, rate_hz=PLAN_STATE_REPEAT_HZ, name="plan-states")
    host.declare_alive(ComponentId(FLEET, "mission_planner"))
    _log.info("mission planner: robots %s, orders in %s", ", ".join(robots), store.path)
    return PlannerParts(mission, sequencers, guards)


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
        """Observe as the base class, waiting also while a schema of the guard is down."""
        return super().observe(t_s, position_m, waiting=waiting or bool(self.guard.down))


def _wait_while_down(sequencer: PlanSequencer, guard: SchemaGuard) -> None:
    # The plan sequencer has no public way to suspend its stall watch (requested from the
    # planning helper: e.g. PlanSequencer.progress_monitor or a hold that does not publish
    # traffic feedback); until then its monitor is replaced by the guarded one.
    monitor = sequencer._monitor
    sequencer._monitor = _GuardedProgress(monitor.stall_window_s, monitor.stall_distance_m, guard)


def _start_location(world, topology: WorldTopology, robot) -> int:  # type: ignore[no-untyped-def]
    for tag in world.stations:
        if math.hypot(tag.x_m - robot.x_m, tag.y_m - robot.y_m) < START_ON_STATION_M:
            return int(tag.id)
    return topology.add_start_pose(robot.x_m, robot.y_m, robot.heading_rad)
