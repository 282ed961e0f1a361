"""The ``auranav ros bridge`` process: a ROS 1 node beside an auranav fleet.

Mode ``sim`` (:func:`run_sim_bridge`): the scenario's fleet runs in this process (simulator,
schema controllers, plan sequencers, mission planner, on a simulated clock paced to the wall
clock times ``speed``) and appears in ROS (:class:`~auranav.ros.sim_bridge.SimBridge`), with
``/use_sim_time`` set and the fleet's clock on ``/clock``. It takes no orders of its own: ROS
clients submit them (``/mission/submit``) or drive the schemas (``/R/call_<schema>``).

Mode ``robot`` (:func:`run_robot_bridge`): auranav's schema controllers, plan sequencers and
mission planner run here on the wall clock and drive robots that live in ROS
(:class:`~auranav.ros.robot_bridge.RobotBridge`).

Loopback by default: the ROS master is ``$ROS_MASTER_URI`` or ``http://127.0.0.1:11311`` and
this node advertises ``$ROS_IP`` or ``127.0.0.1`` (ROS 1 has no authentication). SIGTERM or
SIGINT stops the process; in mode robot the last thing it does on the ROS side is a zero Twist
to every robot. It prints ``READY ros_bridge pid N`` once it serves.
"""

from __future__ import annotations

import logging
import os
import signal
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from types import FrameType
from typing import Any

from auranav.errors import InputError
from auranav.ros.debian_ros import module
from auranav.ros.mapping import RosMapping, TimeMap
from auranav.ros.ros_modules import load_ros_modules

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
    """

    mode: str
    scenario: str = "default"
    robots: tuple[str, ...] = ()
    robot_count: int | None = None
    speed: float = 1.0
    seed: int | None = None
    rfid: bool = True
    pose_source: str = "topic"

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


class StopFlag:
    """Set by SIGTERM/SIGINT (installed by :meth:`install`, restored by :meth:`restore`)."""

    def __init__(self) -> None:
        self.event = threading.Event()
        self._previous: dict[int, Any] = {}

    def install(self) -> None:
        """Catch SIGTERM and SIGINT."""
        for signum in (signal.SIGTERM, signal.SIGINT):
            self._previous[signum] = signal.signal(signum, self._on_signal)

    def _on_signal(self, signum: int, frame: FrameType | None) -> None:
        self.event.set()

    def restore(self) -> None:
        """Put the previous handlers back."""
        for signum, handler in self._previous.items():
            signal.signal(signum, handler)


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


def run_sim_bridge(spec: BridgeSpec, *, ready: Callable[[], None] | None = None) -> int:
    """Run mode sim until SIGTERM/SIGINT.

    Parameters
    ----------
    spec : BridgeSpec
        What to run.
    ready : callable or None
        Called once the bridge serves (default: print the READY line).

    Returns
    -------
    int
        Exit code 0.
    """
    from auranav.planning.mission_planner import serve_mission_planner
    from auranav.ros.sim_bridge import SimBridge
    from auranav.scenario.runner import FleetRun

    scenario = spec.load_scenario()
    robots = spec.bridged_robots(scenario)
    ros = load_ros_modules()
    fleet = FleetRun(scenario)
    bus, executor = fleet.rig.bus, fleet.rig.executor
    for job in executor.jobs:  # robots without orders stand still: ROS clients decide
        if job.name == "parking":
            executor.remove(job)
    serve_mission_planner(bus, fleet.mission)
    stop = StopFlag()
    stop.install()
    try:
        rospy, actionlib = init_ros_node(use_sim_time=True)
        bridge = SimBridge(bus, robots, RosMapping(ros, TimeMap(0.0)), rospy, actionlib)
        bridge.add_to(executor)
        bridge.publish_clock()
        (ready or _print_ready)()
        _log.info(
            "ROS bridge (sim): %s at %g x real time, master %s",
            ", ".join(robots),
            spec.speed,
            os.environ["ROS_MASTER_URI"],
        )
        pace(executor, spec.speed, stop.event)
        bridge.close()
        rospy.signal_shutdown("auranav bridge stopped")
    finally:
        stop.restore()
    return 0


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
    print(f"READY ros_bridge pid {os.getpid()}", flush=True)


def run_robot_bridge(spec: BridgeSpec, *, ready: Callable[[], None] | None = None) -> int:
    """Run mode robot until SIGTERM/SIGINT; a zero Twist to every robot is the last act.

    Parameters
    ----------
    spec : BridgeSpec
        What to run.
    ready : callable or None
        Called once the bridge serves (default: print the READY line).

    Returns
    -------
    int
        Exit code 0.
    """
    from auranav.ros.robot_bridge import RobotBridge
    from auranav.ros.robot_stack import RobotStack

    scenario = spec.load_scenario()
    robots = spec.bridged_robots(scenario)
    ros = load_ros_modules()
    stack = RobotStack(scenario, robots)
    stop = StopFlag()
    stop.install()
    try:
        rospy, _ = init_ros_node(use_sim_time=False)
        bridge = RobotBridge(
            stack.bus,
            robots,
            RosMapping(ros, TimeMap(0.0)),
            rospy,
            tags=scenario.world.tags,
            rfid=spec.rfid,
            pose_source=spec.pose_source,
        )
        bridge.add_to(stack.executor)
        (ready or _print_ready)()
        _log.info(
            "ROS bridge (robot): %s, pose from %s, %s, master %s",
            ", ".join(robots),
            spec.pose_source,
            "RFID from the robots" if spec.rfid else "tag reads from the map pose",
            os.environ["ROS_MASTER_URI"],
        )
        while not stop.event.is_set():
            stack.executor.run_until_done(stop.event.is_set, timeout_s=1.0)
        bridge.stop_robots()
        bridge.close()
        rospy.signal_shutdown("auranav bridge stopped")
    finally:
        stop.restore()
    return 0
