"""Mode robot's auranav side: schema controllers, plan sequencers, mission planner; no simulator.

The same components as :class:`~auranav.scenario.runner.FleetRun` wires around its simulator
(field server, beacon, path sequencer, traffic manager, mission planner with its services, one
schema controller and plan sequencer per robot), on one in-process bus on the wall clock. The
robots' hardware topics come from ROS (:class:`~auranav.ros.robot_bridge.RobotBridge`).

A robot comes under the mission planner with its first map pose (it is localised there: on a
station within 2 cm, else at that pose on the line); orders for it fail as "unknown robot"
until then. The scenario gives the world, the robots' names and the preset; its start poses are
not used (a real robot stands where it stands).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from auranav.bus import topics
from auranav.bus.bus import Bus
from auranav.bus.clock import WallClock
from auranav.bus.executor import Executor
from auranav.bus.messages import PoseFix
from auranav.planning.config import PlanningConfig, TrafficConfig
from auranav.planning.mission_planner import MissionPlanner, serve_mission_planner
from auranav.planning.path_sequencer import PathSequencer
from auranav.planning.plan_sequencer import PlanSequencer
from auranav.planning.traffic_manager import TrafficManager, serve_traffic
from auranav.planning.traffic_map import traffic_map_from_graph
from auranav.planning.world_topology import WorldTopology
from auranav.schemas.controller import SchemaController
from auranav.services.beacon import Beacon, serve_beacon
from auranav.services.field_server import FieldServer
from auranav.world.leg_fields import LegFieldCache
from auranav.world.route_graph import build_route_graph

START_ON_STATION_M = 0.02
"""A robot starting this close to a station tag starts on that station."""

_log = logging.getLogger(__name__)


class RobotStack:
    """auranav's deliberative and reactive layers for robots whose hardware is elsewhere.

    Parameters
    ----------
    scenario : Scenario
        World, robots (names and start poses: where the real robots stand) and preset.
    robots : sequence of str
        The robots driven.
    """

    def __init__(self, scenario: Any, robots: Sequence[str]) -> None:
        self.scenario = scenario
        self.clock = WallClock(1.0, start_ns=0)
        self.bus = Bus(clock=self.clock, node="ros_bridge")
        self.executor = Executor(self.bus)
        world = scenario.world
        self.graph = build_route_graph(world)
        self.topology = WorldTopology(self.graph)
        self.field_server = FieldServer.of_cache(LegFieldCache(self.graph))
        serve_beacon(self.bus, Beacon(self.topology))
        self.path_sequencer = PathSequencer(self.topology)
        config = PlanningConfig(time_limit_s=scenario.time_limit_s)
        self.traffic = TrafficManager(
            traffic_map_from_graph(self.graph), TrafficConfig(), self.bus.clock
        )
        self.traffic.attach(self.bus, list(robots))
        serve_traffic(self.bus, self.traffic)
        self.mission = MissionPlanner(self.path_sequencer, self.bus.clock, config)
        rng = np.random.default_rng(scenario.seed + 1)
        self.controllers: dict[str, SchemaController] = {}
        self.sequencers: dict[str, PlanSequencer] = {}
        self.localised: dict[str, int] = {}
        """Robot -> the tag it was localised at (station or start mark), from its first fix."""
        for name in robots:
            controller = SchemaController(name, scenario.schema_config_of(name), self.field_server)
            controller.attach(self.bus)
            controller.add_to(self.executor)
            sequencer = PlanSequencer(
                name,
                self.path_sequencer,
                config,
                np.random.default_rng(rng.integers(2**32)),
                traffic=True,
            )
            sequencer.attach(self.bus)
            sequencer.add_to(self.executor)
            self.controllers[name] = controller
            self.sequencers[name] = sequencer
            self.bus.subscribe(topics.pose(name), PoseFix, self._localiser(sequencer))
        self.mission.add_to(self.executor)
        serve_mission_planner(self.bus, self.mission)

    def _localiser(self, sequencer: PlanSequencer) -> Callable[[PoseFix], None]:
        def on_fix(fix: PoseFix) -> None:
            robot = sequencer.robot
            if robot in self.localised:
                return
            tag = self.start_location(fix)
            self.localised[robot] = tag
            self.mission.add_robot(sequencer, tag)
            _log.info(
                "%s localised at tag %d from its map pose (%.3f, %.3f) m",
                robot,
                tag,
                fix.pose.x_m,
                fix.pose.y_m,
            )

        return on_fix

    def start_location(self, fix: PoseFix) -> int:
        """Return the station under a map pose (within 2 cm), else a start mark at the pose.

        Parameters
        ----------
        fix : PoseFix
            A map pose.

        Returns
        -------
        int
            A tag the path sequencer plans from.
        """
        x, y, heading = fix.pose.x_m, fix.pose.y_m, fix.pose.theta_rad
        for tag in self.scenario.world.stations:
            if math.hypot(tag.x_m - x, tag.y_m - y) < START_ON_STATION_M:
                return int(tag.id)
        return int(self.topology.add_start_pose(x, y, heading))
