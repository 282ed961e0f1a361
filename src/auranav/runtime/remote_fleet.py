"""A running distributed fleet seen from outside: bus observer, order poller, scene, snapshots.

A :class:`RemoteFleet` joins the fleet's hub as a client (:class:`~auranav.runtime.client.
FleetClient`), loads the same scenario as every node of the fleet (so it knows the world, the
route graph and the robots without asking), watches every robot's topics
(:class:`~auranav.scenario.fleet_observer.FleetObserver`: plan states, motor actions, feedback,
odometry, sensor readings; poses from the tracking fixes ``/R/pose``) and follows the orders
(:class:`~auranav.runtime.order_poller.OrderPoller`). ``auranav record`` records it,
``auranav view`` shows it. The traffic manager's reservations come from the planner's
``/traffic/reservations`` topic (:mod:`auranav.planning.reservation_feed`).
"""

from __future__ import annotations

from collections.abc import Mapping

from auranav.bus.zenoh_config import ZenohSettings
from auranav.planning.messages import TRAFFIC_RESERVATIONS, Reservation, TrafficReservations
from auranav.runtime.client import FleetClient
from auranav.runtime.order_poller import OrderPoller
from auranav.scenario.fleet_frame import FleetFrame
from auranav.scenario.fleet_observer import FleetObserver, Pose
from auranav.scenario.recorder import RecordingScene
from auranav.scenario.spec import Scenario
from auranav.world.route_graph import build_route_graph

RESERVATIONS_MAX_AGE_S = 10.0
"""Reservations older than this (bus seconds) are not shown: the planner is gone or starved."""


class RemoteFleet:
    """A client of a running fleet that keeps its latest state.

    Parameters
    ----------
    settings : ZenohSettings
        How to reach the hub.
    scenario : Scenario
        The scenario the fleet runs (world and robots).
    speed : float
        The fleet's wall-clock speed factor.
    name : str
        Node name of the client.
    """

    def __init__(
        self, settings: ZenohSettings, scenario: Scenario, *, speed: float = 1.0, name: str
    ) -> None:
        self.scenario = scenario
        self.client = FleetClient(settings, name=name, speed=speed)
        self.bus = self.client.bus
        self.executor = self.client.executor
        robots = tuple(robot.name for robot in scenario.robots)
        self.scene = RecordingScene(
            scenario.name, scenario.world, build_route_graph(scenario.world), robots
        )
        self.observer = FleetObserver(self.bus, robots)
        self.orders = OrderPoller(self.bus)
        self.orders.add_to(self.executor)
        self._reservations = self.bus.latest(TRAFFIC_RESERVATIONS, TrafficReservations)

    def poses(self) -> Mapping[str, Pose] | None:
        """Return the latest tracking fix of every robot heard (None before the first).

        Returns
        -------
        dict or None
        """
        out = {}
        for robot in self.scene.robots:
            pose = self.observer.fix_pose(robot)
            if pose is not None:
                out[robot] = pose
        return out or None

    def reservations(self) -> tuple[Reservation, ...]:
        """Return the places the traffic manager holds, from its latest fresh message.

        Returns
        -------
        tuple of Reservation
            Empty before the first message or when the latest is older than
            :data:`RESERVATIONS_MAX_AGE_S`.
        """
        latest = self._reservations.fresh(RESERVATIONS_MAX_AGE_S)
        return () if latest is None else latest.held

    def snapshot(self) -> FleetFrame | None:
        """Return the fleet now (None before any robot's pose was heard).

        Returns
        -------
        FleetFrame or None
        """
        poses = self.poses()
        if poses is None:
            return None
        return self.observer.snapshot(
            poses, orders=self.orders.orders(), reservations=self.reservations()
        )

    def close(self) -> None:
        """Leave the fleet."""
        self.client.close()
