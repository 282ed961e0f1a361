"""Parking: robots without orders go where they block no one (in-process runner and runtime).

The traffic manager's policy decides; this class carries it out through the mission planner.
Every second (:meth:`FleetParking.tick`) each robot without orders is looked at:

- on a one-way side loop's station that no running order goes to, it stays;
- on a spur (a two-way dead end) or a station another running order needs, it gets a parking
  order to a one-way side loop's station nobody needs: the nearest one ahead that nobody stands
  on or parks on, else the one with the fewest robots (it then waits behind the robot standing
  there, on the side track, off the loop; at most :data:`PARKERS_PER_STATION` per station);
- a robot whose order failed is first re-localised from its live pose (a start mark on the
  loop: it may stand well past its last waypoint) and parked the same way, so it leaves the
  loop clear instead of standing where it failed. Off the loop (a side track, out of the band)
  it keeps its last waypoint.

When no station is left the robot drives a lap of the loop (moving traffic, followed, blocking
no one) and is looked at again when it is back. :attr:`FleetParking.parked` says where each
robot parked and why, for the run log.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable

from auranav.bus.executor import Executor, Job
from auranav.planning.messages import OrderReport, OrderStatus
from auranav.planning.mission_planner import MissionPlanner
from auranav.planning.traffic_manager import TrafficManager
from auranav.planning.world_topology import WorldTopology
from auranav.services.topology import TagRole

_log = logging.getLogger(__name__)

PARKERS_PER_STATION = 2
"""Most robots parked on one one-way station's side track (one on it, one waiting behind)."""
PARK_CHECK_HZ = 1.0
"""Rate at which robots without orders are checked for parking."""


class FleetParking:
    """Send robots without orders off spurs, off needed stations, and off the loop.

    Parameters
    ----------
    mission : MissionPlanner
        Receives the parking orders; its reports say which orders run and which failed.
    traffic : TrafficManager
        The policy (stay or not), the map, the robots' live poses.
    topology : WorldTopology
        For start marks at live poses.
    time_limit_s : float
        Time limit of a parking order, seconds.
    has_more : callable or None
        ``has_more(robot)``: True while the robot still has orders to come that the mission
        planner does not know yet (a scenario's next order, after its dwell); such a robot
        is not parked.
    """

    def __init__(
        self,
        mission: MissionPlanner,
        traffic: TrafficManager,
        topology: WorldTopology,
        time_limit_s: float,
        has_more: Callable[[str], bool] | None = None,
    ) -> None:
        self.mission = mission
        self.traffic = traffic
        self.topology = topology
        self.path_sequencer = mission.path_sequencer
        self.time_limit_s = time_limit_s
        self.has_more = has_more or (lambda robot: False)
        self._parking: dict[str, int] = {}  # robot -> its parking order (-1: never retried)
        self._lost: set[str] = set()  # robots whose order failed: re-localised before the next
        self._open: dict[int, OrderReport] = {}
        self.parked: dict[str, str] = {}
        """Where each robot without orders stands or parks, and why (for the run log)."""
        mission.on_report.append(self._on_report)

    def _on_report(self, report: OrderReport) -> None:
        if report.status.terminal:
            self._open.pop(report.order_id, None)
        else:
            self._open[report.order_id] = report
        if report.status.terminal and self._parking.get(report.robot) == report.order_id:
            if report.status is OrderStatus.SUCCEEDED:
                del self._parking[report.robot]  # parked; checked again if its station is needed
            else:
                self._parking[report.robot] = -1  # never retried
                self.parked[report.robot] = f"parking failed: {report.reason}"
        elif report.status is OrderStatus.FAILED and report.started_s >= 0:
            self._lost.add(report.robot)  # it stands where it failed, not at its last tag
        self.traffic.needed_stations = self.needed()

    def add_to(self, executor: Executor) -> Job:
        """Schedule :meth:`tick` at :data:`PARK_CHECK_HZ` on ``executor``.

        Parameters
        ----------
        executor : Executor
            The executor of the mission planner's bus.

        Returns
        -------
        Job
        """
        return executor.add(self.tick, rate_hz=PARK_CHECK_HZ, name="parking")

    def relocate(self, robot: str) -> None:
        """Plan a robot whose order failed from its live pose, if it stands on the loop.

        Its last waypoint may lie well behind it (it failed between tags); a start mark at
        its pose makes the next plan start where it stands. Off the loop (a side track, out of
        the band) it keeps its last waypoint.
        """
        if robot not in self._lost or not self.mission.idle(robot):
            return
        self._lost.discard(robot)
        pose = self.traffic.pose(robot)
        if pose is None:
            return
        x, y, heading = pose
        _, off = self.traffic.map.loop_position((x, y))
        if off > self.traffic.config.on_loop_m:
            _log.info("%s failed off the loop at (%.2f, %.2f): not re-localised", robot, x, y)
            return
        self.mission.relocate(robot, self.topology.add_start_pose(x, y, heading))

    def tick(self) -> None:
        """Send robots without orders off spurs and off stations that other orders need.

        The traffic manager decides whether a robot may stay (a one-way side loop's station no
        running order goes to); otherwise the robot gets a parking order to such a station:
        the nearest one ahead that nobody stands on or parks on, else the one with the fewest
        robots (it then waits behind the robot standing there, on the side track, off the
        loop; at most :data:`PARKERS_PER_STATION` robots per station). Robots on the loop stay
        where they are (transit traffic overtakes them). When no station is left the robot
        stays, and :attr:`parked` says so.
        """
        traffic_map = self.traffic.map
        for name in self.mission.robots:
            busy = not self.mission.idle(name) or self.has_more(name)
            if busy or name in self._parking:
                continue
            failed = name in self._lost
            self.relocate(name)
            at = self.mission.location(name)
            if at is None:
                continue
            info = self.topology.tags.get(at)
            if info is None or (info.role is not TagRole.STATION and not failed):
                continue
            needed = self.needed()
            self.traffic.needed_stations = needed
            if info.role is TagRole.STATION:
                choice = self.traffic.parking(name, at, needed)
                station = self.path_sequencer.station_name(at)
                if choice.stay:
                    self.parked[name] = choice.reason
                    continue
                why = "a spur" if self._spur(at) else "needed by another order"
            else:
                pose = self.traffic.position(name) or (math.nan, math.nan)
                station = f"({pose[0]:.2f}, {pose[1]:.2f})"
                why = "where its order failed"
            users: dict[int, int] = {}
            for other in self.mission.robots:
                where = self._parking_target(other)
                if where is None and other != name and self.mission.idle(other):
                    where = self.mission.location(other)
                if where is not None and other != name:
                    users[where] = users.get(where, 0) + 1
            here, _ = traffic_map.loop_position(
                traffic_map.tags_m.get(at) or self.traffic.position(name) or (0.0, 0.0)
            )
            free = [
                track
                for track in traffic_map.side_tracks
                if not track.two_way
                and track.station_tag not in needed
                and users.get(track.station_tag, 0) < PARKERS_PER_STATION
            ]
            if not free:
                self._circulate(name, at, station, why)
                continue
            best = min(
                free,
                key=lambda t: (
                    users.get(t.station_tag, 0),
                    traffic_map.behind_m(
                        here, traffic_map.loop_position(traffic_map.tags_m[t.descent_tag])[0]
                    ),
                    t.station_tag,
                ),
            )
            self.traffic.unpark(name)
            report = self.mission.submit(name, best.station_tag, time_limit_s=self.time_limit_s)
            if report.status is OrderStatus.FAILED:
                self._parking[name] = -1  # never retried
                self.parked[name] = f"stays on {station}: parking failed ({report.reason})"
                continue
            self._parking[name] = report.order_id
            self.parked[name] = f"parks on {best.station} ({station} is {why})"
            if users.get(best.station_tag, 0):
                self.parked[name] += ", behind the robot standing there"

    def _circulate(self, robot: str, at: int, where: str, why: str) -> None:
        """No station to park on: drive a lap (moving traffic blocks no one), then look again.

        The lap ends on the station the robot stands on; from a start mark (where an order
        failed) it ends on the first station ahead.
        """
        info = self.topology.tags.get(at)
        on_station = info is not None and info.role is TagRole.STATION
        target = at if on_station else self._station_ahead(robot)
        if target is None:
            self.parked[robot] = f"stays at {where} ({why}): no station to park on or lap to"
            return
        report = self.mission.submit(robot, target, time_limit_s=self.time_limit_s)
        if report.status is OrderStatus.FAILED:
            self._parking[robot] = -1  # never retried
            self.parked[robot] = f"stays at {where}: no free station, lap failed ({report.reason})"
            return
        self._parking[robot] = report.order_id
        station = self.path_sequencer.station_name(target)
        text = f"laps the loop to {station} ({where} is {why}, no one-way station free)"
        if self.parked.get(robot) != text:
            _log.info("%s %s", robot, text)
        self.parked[robot] = text

    def _station_ahead(self, robot: str) -> int | None:
        """Return the station whose descent fork comes first ahead of ``robot`` (None)."""
        traffic_map = self.traffic.map
        here_m = self.traffic.position(robot)
        if here_m is None or not traffic_map.side_tracks:
            return None
        here, _ = traffic_map.loop_position(here_m)
        track = min(
            traffic_map.side_tracks,
            key=lambda t: traffic_map.behind_m(
                here, traffic_map.loop_position(traffic_map.tags_m[t.descent_tag])[0]
            ),
        )
        return track.station_tag

    def _parking_target(self, robot: str) -> int | None:
        order_id = self._parking.get(robot, -1)
        if order_id < 0:
            return None
        return self.mission.status(order_id).target_tag

    def needed(self) -> set[int]:
        """Return the station tags that running transport orders go to.

        Queued orders do not count (a robot parked on such a station leaves when the order
        starts, checked every second, long before the other robot arrives), nor do parking
        orders (a parking robot waits behind one standing there).

        Returns
        -------
        set of int
        """
        parking = set(self._parking.values())
        return {
            r.target_tag
            for r in self._open.values()
            if r.status is OrderStatus.RUNNING and r.order_id not in parking
        }

    def _spur(self, station_tag: int) -> bool:
        return any(t.two_way for t in self.traffic.map.side_tracks if t.station_tag == station_tag)
