"""The ``auranav ros bridge`` process: a ROS 1 node between an auranav fleet and a ROS master.

Two questions decide what one bridge process runs: the **mode** (what lives in ROS) and **where
the fleet lives** (:class:`BridgeHost`).

- Mode ``sim``: auranav's simulated robots appear in ROS
  (:class:`~auranav.ros.sim_bridge.SimBridge`), with ``/use_sim_time`` set and the fleet's
  clock on ``/clock``. The bridge takes no orders of its own: ROS clients submit them
  (``/mission/submit``) or drive the schemas (``/R/call_<schema>``).
- Mode ``robot``: auranav's schema controllers and plan sequencers drive robots that live in
  ROS (:class:`~auranav.ros.robot_bridge.RobotBridge`); on SIGTERM the last thing the bridge
  does on the ROS side is a zero Twist to every robot.
- **Attached** (``--attach``, :func:`zenoh_host`): the fleet runs over zenoh, each component an
  ``auranav node`` process (``auranav launch``); the bridge is one more member of that zenoh
  network (node ``ros_bridge``, liveliness token ``_fleet/ros_bridge``) and translates between
  the fleet's zenoh topics, actions and services (DESIGN.md's names, the runtime's codec) and
  ROS. Mode sim: the fleet's ``sim`` node is the simulator; mode robot: the fleet has no sim
  node and the bridge publishes the ROS robots' sensors on zenoh for its ``controller`` and
  ``planner``/``sequencer`` nodes. ``/clock`` is then the fleet's wall clock (the machine's
  monotonic clock times ``speed``, the stamps of every node).
- **In-process** (the default): the bridge hosts the fleet itself, for a fleet of one process:
  mode sim the scenario's simulator, schema controllers, plan sequencers and mission planner
  (:func:`fleet_host`, a simulated clock paced to the wall clock times ``speed``); mode robot
  the controllers, sequencers and planner without a simulator (:func:`robot_stack_host`, the
  wall clock).

Loopback by default: the ROS master is ``$ROS_MASTER_URI`` or ``http://127.0.0.1:11311`` and
this node advertises ``$ROS_IP`` or ``127.0.0.1`` (ROS 1 has no authentication); zenoh as every
fleet command (``--hub``, default ``tcp/127.0.0.1:7477``). SIGTERM or SIGINT stops the process.
It prints ``READY ros_bridge pid N`` once it serves.
"""

from __future__ import annotations

import logging
import os
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from functools import partial
from typing import Any

from auranav.errors import InputError
from auranav.ros.debian_ros import module
from auranav.ros.mapping import RosMapping, TimeMap
from auranav.ros.ros_modules import load_ros_modules
from auranav.ros.schema_actions import ACCEPT_TIMEOUT_S
from auranav.runtime.stop_signals import stopped_by_signals

DEFAULT_MASTER_URI = "http://127.0.0.1:11311"
"""The ROS master auranav talks to unless ``$ROS_MASTER_URI`` says otherwise."""
LOOPBACK = "127.0.0.1"
"""The address this node advertises unless ``$ROS_IP`` or ``$ROS_HOSTNAME`` is set."""
NODE_NAME = "auranav_bridge"
"""The bridge's ROS node name."""
PACE_SLEEP_S = 0.002
"""Real seconds the paced loop sleeps between catching up with the wall clock."""
MODES = ("sim", "robot")
"""The modes of the bridge."""
BRIDGE_NODE = "ros_bridge"
"""The bridge's node name on the bus (zenoh sender, liveliness token ``_fleet/ros_bridge``)."""

_log = logging.getLogger(__name__)


@dataclass(frozen=True)
class BridgeSpec:
    """What one bridge process runs.

    Parameters
    ----------
    mode : str
        ``sim`` or ``robot``.
    scenario : str
        Built-in scenario name or YAML file (world, robots and their start poses, preset).
    robots : tuple of str
        Robots to bridge (empty: every robot of the scenario).
    robot_count : int or None
        Robots ``amiro1..N`` instead of the scenario's.
    speed : float
        Mode sim: simulated seconds per real second.
    seed : int or None
        Override the scenario's seed.
    rfid : bool
        Mode robot: the robots publish ``/R/rfid_tag_list``; False: tag reads are derived from
        the map pose (the tags within reading range), so legs switch by position.
    pose_source : str
        Mode robot: ``topic`` (``/R/pose``, geometry_msgs/PoseStamped in ``map``) or ``tf``
        (the transform ``map`` -> ``R/base_link``).
    attach : bool
        Join a fleet running over zenoh instead of hosting one here; ``speed`` is then the
        fleet's wall-clock speed factor (as ``auranav node --speed``).
    """

    mode: str
    scenario: str = "default"
    robots: tuple[str, ...] = ()
    robot_count: int | None = None
    speed: float = 1.0
    seed: int | None = None
    rfid: bool = True
    pose_source: str = "topic"
    attach: bool = False

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise InputError(f"unknown bridge mode {self.mode!r}; modes: {', '.join(MODES)}")
        if not (0 < self.speed <= 100):
            raise InputError(f"speed must be in (0, 100], got {self.speed!r}")
        if self.pose_source not in ("topic", "tf"):
            raise InputError(f"pose source must be 'topic' or 'tf', got {self.pose_source!r}")

    def load_scenario(self) -> Any:
        """Return the scenario (robots and seed applied, without orders).

        Returns
        -------
        Scenario
        """
        from auranav.scenario.spec import load_scenario, with_robot_count

        scenario = load_scenario(self.scenario)
        if self.seed is not None:
            scenario = replace(scenario, sim=replace(scenario.sim, seed=self.seed))
        if self.robot_count is not None:
            scenario = with_robot_count(scenario, self.robot_count)
        return replace(scenario, orders=())

    def bridged_robots(self, scenario: Any) -> tuple[str, ...]:
        """Return the robots to bridge, checked against the scenario's.

        Parameters
        ----------
        scenario : Scenario
            The loaded scenario.

        Returns
        -------
        tuple of str
        """
        names = tuple(r.name for r in scenario.robots)
        for robot in self.robots:
            if robot not in names:
                raise InputError(
                    f"unknown robot {robot!r}; robots of the scenario: {', '.join(names)}"
                )
        return self.robots or names


def ros_environment() -> None:
    """Default the ROS network settings to loopback (``ROS_MASTER_URI``, ``ROS_IP``)."""
    os.environ.setdefault("ROS_MASTER_URI", DEFAULT_MASTER_URI)
    if not os.environ.get("ROS_HOSTNAME"):
        os.environ.setdefault("ROS_IP", LOOPBACK)


def init_ros_node(use_sim_time: bool) -> tuple[Any, Any]:
    """Connect to the ROS master as :data:`NODE_NAME` (signals left to us).

    Parameters
    ----------
    use_sim_time : bool
        Set ``/use_sim_time`` first (ROS time from our ``/clock``).

    Returns
    -------
    tuple of module
        ``(rospy, actionlib)``.
    """
    ros_environment()
    rospy = module("rospy")
    actionlib = module("actionlib")
    rosgraph = module("rosgraph")
    master = rosgraph.Master(f"/{NODE_NAME}")
    try:
        master.getPid()
    except Exception as error:
        raise InputError(
            f"no ROS master at {os.environ['ROS_MASTER_URI']} ({error}); start one with "
            "`roscore -p PORT` and set ROS_MASTER_URI=http://127.0.0.1:PORT"
        ) from None
    if use_sim_time:
        master.setParam("/use_sim_time", True)
    level = logging.getLogger().level
    rospy.init_node(NODE_NAME, anonymous=False, disable_signals=True)
    from auranav.runtime.node_host import configure_logging

    configure_logging(level)  # rospy took the root logger for its log file: ours again
    return rospy, actionlib


@dataclass
class BridgeHost:
    """Where the bridged fleet lives: its bus and executor, how to run them, how to end.

    Parameters
    ----------
    bus : Bus
        The bus the bridge joins (in-process, or this process's member of the zenoh network).
    executor : Executor
        The executor of that bus (the bridge adds its jobs).
    spin : callable
        ``spin(stop)`` runs the executor until the event ``stop`` is set.
    close : callable
        Releases what the host opened (the zenoh session), after the bridge closed.
    where : str
        What the host is, for the log.
    accept_timeout_s : float
        Bus seconds the schema controller gets to accept a goal sent from ROS.
    """

    bus: Any
    executor: Any
    spin: Callable[[threading.Event], None]
    close: Callable[[], None]
    where: str
    accept_timeout_s: float = ACCEPT_TIMEOUT_S


def fleet_host(spec: BridgeSpec, scenario: Any) -> BridgeHost:
    """Host mode sim's fleet here: the scenario's whole stack on a paced simulated clock.

    Parameters
    ----------
    spec : BridgeSpec
        ``speed``: simulated seconds per real second.
    scenario : Scenario
        The scenario (without orders: ROS clients give them).

    Returns
    -------
    BridgeHost
    """
    from auranav.planning.mission_planner import serve_mission_planner
    from auranav.scenario.runner import FleetRun

    fleet = FleetRun(scenario)
    bus, executor = fleet.rig.bus, fleet.rig.executor
    for job in executor.jobs:  # robots without orders stand still: ROS clients decide
        if job.name == "parking":
            executor.remove(job)
    serve_mission_planner(bus, fleet.mission)
    return BridgeHost(
        bus,
        executor,
        lambda stop: pace(executor, spec.speed, stop),
        lambda: None,
        f"in-process simulator at {spec.speed:g} x real time",
    )


def robot_stack_host(scenario: Any, robots: tuple[str, ...]) -> BridgeHost:
    """Host mode robot's controllers, sequencers and planner here, on the wall clock.

    Parameters
    ----------
    scenario : Scenario
        World, robots and preset.
    robots : tuple of str
        The robots driven.

    Returns
    -------
    BridgeHost
    """
    from auranav.ros.robot_stack import RobotStack

    stack = RobotStack(scenario, robots)
    return BridgeHost(
        stack.bus,
        stack.executor,
        partial(spin_wall_clock, stack.executor),
        lambda: None,
        "in-process controllers and planner",
    )


def zenoh_host(spec: BridgeSpec, settings: Any) -> BridgeHost:
    """Join a fleet running over zenoh as node :data:`BRIDGE_NODE` (``--attach``).

    Parameters
    ----------
    spec : BridgeSpec
        ``speed``: the fleet's wall-clock speed factor.
    settings : ZenohSettings
        How to reach the fleet's hub.

    Returns
    -------
    BridgeHost
        Its bus is this process's member of the fleet's zenoh network (the runtime's codec,
        the fleet's clock); ``close`` leaves the network.
    """
    from auranav.runtime.node_host import NodeHost
    from auranav.runtime.nodes import REMOTE_ACCEPT_TIMEOUT_S

    host = NodeHost(BRIDGE_NODE, settings, speed=spec.speed)
    return BridgeHost(
        host.bus,
        host.executor,
        partial(spin_wall_clock, host.executor),
        host.transport.close,
        f"attached to the zenoh fleet at {settings.hub} ({spec.speed:g} x real time)",
        accept_timeout_s=REMOTE_ACCEPT_TIMEOUT_S,
    )


def spin_wall_clock(executor: Any, stop: threading.Event) -> None:
    """Run a wall-clock executor until ``stop`` is set (checked at least once a second).

    Parameters
    ----------
    executor : Executor
        An executor on a wall clock.
    stop : threading.Event
        Ends the loop.
    """
    while not stop.is_set():
        executor.run_until_done(stop.is_set, timeout_s=1.0)


def pace(executor: Any, speed: float, stop: threading.Event) -> None:
    """Run a simulated-clock executor at ``speed`` times the wall clock until ``stop`` is set.

    Parameters
    ----------
    executor : Executor
        An executor on a :class:`~auranav.bus.clock.SimClock`.
    speed : float
        Simulated seconds per real second.
    stop : threading.Event
        Ends the loop.
    """
    start_bus_s = executor.clock.now_s()
    start_wall_s = time.monotonic()
    while not stop.is_set():
        target_s = start_bus_s + (time.monotonic() - start_wall_s) * speed
        if target_s > executor.clock.now_s():
            executor.run_until(target_s)
        stop.wait(PACE_SLEEP_S)


def _print_ready() -> None:
    print(f"READY {BRIDGE_NODE} pid {os.getpid()}", flush=True)


def run_bridge(
    spec: BridgeSpec,
    settings: Any = None,
    *,
    ready: Callable[[], None] | None = None,
) -> int:
    """Run the bridge until SIGTERM/SIGINT (mode robot: a zero Twist to every robot last).

    Parameters
    ----------
    spec : BridgeSpec
        What to run.
    settings : ZenohSettings or None
        With ``spec.attach``: how to reach the fleet (None: ``$AURANAV_ZENOH_HUB`` or the
        default hub).
    ready : callable or None
        Called once the bridge serves (default: print the READY line).

    Returns
    -------
    int
        Exit code 0.
    """
    from auranav.ros.robot_bridge import RobotBridge
    from auranav.ros.sim_bridge import SimBridge

    scenario = spec.load_scenario()
    robots = spec.bridged_robots(scenario)
    ros = load_ros_modules()
    if spec.attach:
        from auranav.bus.zenoh_config import ZenohSettings

        host = zenoh_host(spec, settings if settings is not None else ZenohSettings.from_env())
    elif spec.mode == "sim":
        host = fleet_host(spec, scenario)
    else:
        host = robot_stack_host(scenario, robots)
    stop = threading.Event()  # set by SIGTERM or SIGINT
    try:
        with stopped_by_signals(stop.set):
            rospy, actionlib = init_ros_node(use_sim_time=spec.mode == "sim")
            mapping = RosMapping(ros, TimeMap(0.0))
            bridge: SimBridge | RobotBridge
            if spec.mode == "sim":
                bridge = SimBridge(
                    host.bus,
                    robots,
                    mapping,
                    rospy,
                    actionlib,
                    accept_timeout_s=host.accept_timeout_s,
                )
                bridge.publish_clock()
            else:
                bridge = RobotBridge(
                    host.bus,
                    robots,
                    mapping,
                    rospy,
                    tags=scenario.world.tags,
                    rfid=spec.rfid,
                    pose_source=spec.pose_source,
                )
            bridge.add_to(host.executor)
            if spec.attach:
                from auranav.bus.zenoh_liveliness import FLEET, ComponentId

                host.bus.transport.declare_alive(ComponentId(FLEET, BRIDGE_NODE))
            (ready or _print_ready)()
            _log.info(
                "ROS bridge (%s): %s, %s, master %s",
                spec.mode,
                ", ".join(robots),
                host.where,
                os.environ["ROS_MASTER_URI"],
            )
            if isinstance(bridge, RobotBridge):
                _log.info(
                    "pose from %s, %s",
                    spec.pose_source,
                    "RFID from the robots" if spec.rfid else "tag reads from the map pose",
                )
            host.spin(stop)
            if isinstance(bridge, RobotBridge):
                bridge.stop_robots()
            bridge.close()
            rospy.signal_shutdown("auranav bridge stopped")
    finally:
        host.close()
    return 0
