"""Fleet traffic management: two-way spurs, merges at gateways, parking (deterministic).

The plan sequencers ask (:class:`~auranav.planning.messages.PermitRequest`, service
``/traffic/permit`` or :meth:`TrafficManager.permit` directly); the manager grants or holds.
It knows every robot's position from ``/R/pose`` and decides from the route graph's geometry
(:class:`TrafficMap`) only, with ties broken by request order and robot name, so a run with
the same inputs gives the same decisions.

- **Spurs** (two-way dead ends, Stock 1 and 2): one robot at a time. ``ENTER_SPUR`` at the
  descent fork is granted when nobody is inside and nobody asked earlier; the others hold where
  they asked, on the loop just before the descent fork: upstream of the spur's gateway, so the
  robot leaving the spur never meets them head-on, and transit traffic overtakes them on the wide
  transit band. The holder releases the spur at its gateway (``RELEASE``). One-way side loops
  need no permit (wait-for-obstacle queues robots before their station).
- **Merges**: a robot within ``merge_approach_m`` of its gateway may join the loop only when no
  moving robot on the loop is within ``merge_window_m`` behind the merge point (or
  ``merge_ahead_m`` past it): its front sensors (+-67.5 deg) cannot see traffic from behind.
  Robots that are stopped (holding for a spur, parked, queued) do not count, so a robot waiting
  at the descent fork can never lock the spur's leaving robot in. A granted merge stays granted
  until ``RELEASE`` at the gateway.
- **Parking**: a robot without orders stays on its station if that is a one-way side loop's
  station no other order needs; otherwise it gets a spot on the loop at least
  ``fork_clearance_m`` (along the loop) from every fork, spots ``parking_spacing_m`` apart.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Iterable, Mapping
from dataclasses import dataclass, field
from functools import partial
from typing import TYPE_CHECKING, Any

import numpy as np

from auranav.bus import topics
from auranav.bus.bus import Bus
from auranav.bus.clock import Clock
from auranav.bus.messages import PoseFix
from auranav.errors import InputError
from auranav.planning.config import TrafficConfig
from auranav.planning.messages import TRAFFIC_PERMIT, PermitAnswer, PermitKind, PermitRequest
from auranav.types import Points

if TYPE_CHECKING:
    from auranav.bus.services import ServiceServer
    from auranav.world.route_graph import RouteGraph

STATIONARY_S = 1.0
"""A robot that moved less than ``STATIONARY_M`` for this long counts as stopped."""
STATIONARY_M = 0.01
POSITION_MEMO_SIZE = 4096
"""Points whose loop position a :class:`TrafficMap` remembers (then it starts afresh)."""


@dataclass(frozen=True)
class SideTrack:
    """A station's side track between its descent fork and its gateway.

    Parameters
    ----------
    station : str
        Station name.
    station_tag, descent_tag, gateway_tag : int
        Tags of the station, of the fork where routes leave the loop for it, and of the fork
        where routes from it join the loop.
    two_way : bool
        True for a dead-end spur driven both ways (the robot turns round at the station).
    centre_m : (N, 2) float64 array
        Points of the side track's centre line (world metres), for "is a robot inside".
    """

    station: str
    station_tag: int
    descent_tag: int
    gateway_tag: int
    two_way: bool
    centre_m: Points = field(repr=False)


@dataclass(frozen=True)
class ParkingChoice:
    """Where a robot without orders parks.

    Parameters
    ----------
    stay : bool
        True: it stays where it is (its station).
    position_m : tuple of float
        The spot (world metres); the robot's station position when ``stay``.
    reason : str
        Why, for humans.
    """

    stay: bool
    position_m: tuple[float, float]
    reason: str


class TrafficMap:
    """The geometry the traffic manager decides on.

    Parameters
    ----------
    loop_m : (N, 2) float array
        Closed centre line of the transit loop in travel order (last point may repeat the first).
    tags_m : mapping of int to (x, y)
        Position of every tag, metres.
    side_tracks : iterable of SideTrack
        One per station.
    """

    def __init__(
        self,
        loop_m: Points,
        tags_m: Mapping[int, tuple[float, float]],
        side_tracks: Iterable[SideTrack],
    ) -> None:
        loop = np.asarray(loop_m, dtype=np.float64)
        if loop.ndim != 2 or loop.shape[1] != 2 or len(loop) < 3:
            raise InputError(f"loop_m must be (N >= 3, 2) points, got shape {loop.shape}")
        if np.allclose(loop[0], loop[-1]):
            loop = loop[:-1]
        self.loop_m = loop
        seg = np.roll(loop, -1, axis=0) - loop
        self._seg = seg
        self._seg_len = np.hypot(seg[:, 0], seg[:, 1])
        self._s0 = np.concatenate([[0.0], np.cumsum(self._seg_len)[:-1]])
        self._seg_len_sq = np.maximum(self._seg_len**2, 1e-18)
        self.length_m = float(self._seg_len.sum())
        self._positions: dict[tuple[float, float], tuple[float, float]] = {}
        """Memo of :meth:`loop_position` (a robot's position is asked about until it moves)."""
        self.tags_m = dict(tags_m)
        self.side_tracks = tuple(side_tracks)
        for track in self.side_tracks:
            for tag in (track.station_tag, track.descent_tag, track.gateway_tag):
                if tag not in self.tags_m:
                    raise InputError(f"side track of {track.station}: tag {tag} has no position")

    def loop_position(self, point_m: tuple[float, float]) -> tuple[float, float]:
        """Return ``(s, d)``: arc length of the nearest loop point and the distance to it.

        Parameters
        ----------
        point_m : tuple of float
            World (x, y) in metres.

        Returns
        -------
        tuple of float
            ``s`` in [0, length) metres along the travel direction, ``d`` in metres.
        """
        key = (float(point_m[0]), float(point_m[1]))
        found = self._positions.get(key)
        if found is not None:
            return found
        p = np.asarray(key, dtype=np.float64)
        rel = p - self.loop_m
        t = np.clip(np.einsum("ij,ij->i", rel, self._seg) / self._seg_len_sq, 0.0, 1.0)
        nearest = self.loop_m + t[:, None] * self._seg
        dist = np.hypot(*(p - nearest).T)
        i = int(np.argmin(dist))
        found = (float(self._s0[i] + t[i] * self._seg_len[i]), float(dist[i]))
        if len(self._positions) >= POSITION_MEMO_SIZE:
            self._positions.clear()
        self._positions[key] = found
        return found

    def point_at(self, s_m: float) -> tuple[float, float]:
        """Return the loop point at arc length ``s_m`` (taken modulo the loop length).

        Parameters
        ----------
        s_m : float
            Arc length in metres.

        Returns
        -------
        tuple of float
            World (x, y) in metres.
        """
        s = s_m % self.length_m
        i = int(np.searchsorted(self._s0, s, side="right") - 1)
        t = (s - self._s0[i]) / self._seg_len[i] if self._seg_len[i] > 0 else 0.0
        x, y = self.loop_m[i] + t * self._seg[i]
        return (float(x), float(y))

    def behind_m(self, s_from: float, s_to: float) -> float:
        """Return how far ``s_from`` lies behind ``s_to`` in the travel direction, in [0, L).

        Parameters
        ----------
        s_from, s_to : float
            Arc lengths in metres.

        Returns
        -------
        float
        """
        return (s_to - s_from) % self.length_m

    def track_by(
        self, *, descent: int | None = None, gateway: int | None = None
    ) -> SideTrack | None:
        """Return the side track with that descent or gateway tag (None if there is none).

        Parameters
        ----------
        descent, gateway : int or None
            The tag to look for.

        Returns
        -------
        SideTrack or None
        """
        for track in self.side_tracks:
            if descent is not None and track.descent_tag == descent:
                return track
            if gateway is not None and track.gateway_tag == gateway:
                return track
        return None

    def inside(self, track: SideTrack, point_m: tuple[float, float], margin_m: float) -> bool:
        """Return whether ``point_m`` is on ``track`` (near its centre line, off the loop).

        Parameters
        ----------
        track : SideTrack
            The side track.
        point_m : tuple of float
            World (x, y) in metres.
        margin_m : float
            Distance from the centre line that still counts as on it.

        Returns
        -------
        bool
        """
        p = np.asarray(point_m, dtype=np.float64)
        near = float(np.min(np.hypot(*(track.centre_m - p).T))) <= margin_m
        return near and self.loop_position(point_m)[1] > margin_m

    def parking_spots(self, config: TrafficConfig) -> tuple[tuple[float, float], ...]:
        """Return the parking spots on the loop, best first (largest clearance from forks).

        Parameters
        ----------
        config : TrafficConfig
            ``fork_clearance_m`` and ``parking_spacing_m``.

        Returns
        -------
        tuple of (x, y)
            World metres.
        """
        forks = sorted(
            {t for track in self.side_tracks for t in (track.descent_tag, track.gateway_tag)}
        )
        fork_s = np.array([self.loop_position(self.tags_m[t])[0] for t in forks])
        samples = np.arange(0.0, self.length_m, 0.01)
        if len(fork_s):
            gap = np.abs(samples[:, None] - fork_s[None, :])
            clearance = np.min(np.minimum(gap, self.length_m - gap), axis=1)
        else:
            clearance = np.full(len(samples), np.inf)
        order = np.lexsort((samples, -np.round(clearance, 6)))
        chosen: list[float] = []
        for i in order:
            if clearance[i] < config.fork_clearance_m:
                break
            s = float(samples[i])
            if all(
                min(abs(s - c), self.length_m - abs(s - c)) >= config.parking_spacing_m
                for c in chosen
            ):
                chosen.append(s)
        return tuple(self.point_at(s) for s in chosen)


def traffic_map_from_graph(graph: RouteGraph) -> TrafficMap:
    """Build the :class:`TrafficMap` of a world's route graph (loop, forks, spurs).

    Parameters
    ----------
    graph : RouteGraph
        From :func:`auranav.world.route_graph.build_route_graph`.

    Returns
    -------
    TrafficMap
    """
    from auranav.world.route_graph import concatenate
    from auranav.world.routes import LegKind, route

    world = graph.world
    loop = concatenate(graph.graph, [*graph.loop, graph.loop[0]])
    tracks = []
    for station in world.stations:
        lap = route(graph, station, station)
        leave = next(leg for leg in lap.legs if leg.kind is LegKind.LEAVE)
        descend = next(leg for leg in reversed(lap.legs) if leg.kind is LegKind.DESCEND)
        assert descend.start_tag is not None and station.station is not None
        node = graph.tag_nodes[station.id]
        two_way = any(
            bool(graph.graph.edges[u, node].get("two_way", False))
            for u in graph.graph.predecessors(node)
        )
        centre = np.concatenate([leave.polyline_m, descend.polyline_m])
        tracks.append(
            SideTrack(
                station.station,
                station.id,
                descend.start_tag.id,
                leave.end_tag.id,
                two_way,
                centre,
            )
        )
    return TrafficMap(loop, {t.id: t.position_m for t in world.tags}, tracks)


@dataclass
class _Seen:
    position_m: tuple[float, float]
    moved_s: float
    anchor_m: tuple[float, float]


class TrafficManager:
    """Grant or hold the plan sequencers' permits (one manager for the fleet).

    Parameters
    ----------
    traffic_map : TrafficMap
        The geometry.
    config : TrafficConfig
        Windows, clearances.
    clock : Clock
        The bus clock (for "stopped" and logs).
    """

    def __init__(self, traffic_map: TrafficMap, config: TrafficConfig, clock: Clock) -> None:
        self.map = traffic_map
        self.config = config
        self.clock = clock
        self._seen: dict[str, _Seen] = {}
        self._spur_holder: dict[int, str] = {}
        self._spur_waiting: dict[int, list[str]] = {}
        self._merging: dict[int, str] = {}
        self._parked: dict[str, ParkingChoice] = {}
        self.spots = traffic_map.parking_spots(config)
        self.needed_stations: set[int] = set()
        """Station tags that queued or running orders go to (kept up to date by the caller)."""
        self.decisions: list[tuple[float, str, str, int, bool, str]] = []
        """Every decision ``(t_s, robot, kind, tag, granted, reason)``, in order."""

    # --- positions ------------------------------------------------------------------------------

    def attach(self, bus: Bus, robots: Iterable[str]) -> None:
        """Follow ``/R/pose`` of every robot in ``robots`` on ``bus``.

        Parameters
        ----------
        bus : Bus
            The bus the tracking fixes arrive on.
        robots : iterable of str
            Robot names.
        """
        for robot in robots:
            bus.subscribe(topics.pose(robot), PoseFix, partial(self._on_fix, robot))

    def _on_fix(self, robot: str, fix: PoseFix) -> None:
        self.update_pose(robot, (fix.pose.x_m, fix.pose.y_m))

    def update_pose(self, robot: str, position_m: tuple[float, float]) -> None:
        """Record where ``robot`` is now.

        Parameters
        ----------
        robot : str
            Robot name.
        position_m : tuple of float
            World (x, y) in metres.
        """
        now = self.clock.now_s()
        seen = self._seen.get(robot)
        if seen is None or math.dist(position_m, seen.anchor_m) >= STATIONARY_M:
            self._seen[robot] = _Seen(position_m, now, position_m)
        else:
            seen.position_m = position_m

    def position(self, robot: str) -> tuple[float, float] | None:
        """Return the last known position of ``robot`` (None if never seen)."""
        seen = self._seen.get(robot)
        return seen.position_m if seen else None

    def _stopped(self, robot: str) -> bool:
        seen = self._seen[robot]
        return self.clock.now_s() - seen.moved_s >= STATIONARY_S

    # --- permits --------------------------------------------------------------------------------

    def permit(self, request: PermitRequest) -> PermitAnswer:
        """Answer one request.

        Parameters
        ----------
        request : PermitRequest
            Who asks for what.

        Returns
        -------
        PermitAnswer
            Granted, or held with the reason.
        """
        if request.kind is PermitKind.ENTER_SPUR:
            answer = self._enter_spur(request.robot, request.tag_id)
        elif request.kind is PermitKind.MERGE:
            answer = self._merge(request.robot, request.tag_id)
        elif request.kind is PermitKind.RELEASE:
            answer = self._release(request.robot, request.tag_id)
        else:
            choice = self.parking(request.robot, request.tag_id, self.needed_stations)
            x, y = choice.position_m
            answer = PermitAnswer(True, choice.reason, x, y, choice.stay)
        self.decisions.append(
            (
                self.clock.now_s(),
                request.robot,
                request.kind.value,
                request.tag_id,
                answer.granted,
                answer.reason,
            )
        )
        return answer

    def _occupants(self, track: SideTrack) -> list[str]:
        margin = self.config.spur_region_margin_m
        return sorted(
            robot
            for robot, seen in self._seen.items()
            if self.map.inside(track, seen.position_m, margin)
        )

    def _enter_spur(self, robot: str, descent_tag: int) -> PermitAnswer:
        track = self.map.track_by(descent=descent_tag)
        if track is None or not track.two_way:
            return PermitAnswer(True)
        holder = self._spur_holder.get(track.station_tag)
        if holder == robot:
            return PermitAnswer(True)
        waiting = self._spur_waiting.setdefault(track.station_tag, [])
        if robot not in waiting:
            waiting.append(robot)
        where = f"spur of {track.station}"
        if holder is not None:
            return PermitAnswer(False, f"{where} held by {holder}")
        inside = [r for r in self._occupants(track) if r != robot]
        if inside:
            return PermitAnswer(False, f"{where} occupied by {', '.join(inside)}")
        if waiting[0] != robot:
            return PermitAnswer(False, f"{where}: {waiting[0]} asked first")
        waiting.pop(0)
        self._spur_holder[track.station_tag] = robot
        return PermitAnswer(True)

    def _merge(self, robot: str, gateway_tag: int) -> PermitAnswer:
        if self._merging.get(gateway_tag) == robot:
            return PermitAnswer(True)
        here = self.position(robot)
        gate_m = self.map.tags_m.get(gateway_tag)
        if gate_m is None:
            return PermitAnswer(False, f"unknown gateway tag {gateway_tag}")
        if here is None:
            return PermitAnswer(False, f"no pose of {robot} yet")
        if math.dist(here, gate_m) > self.config.merge_approach_m:
            return PermitAnswer(True)  # not near the merge yet: drive on, ask again
        other = self._merging.get(gateway_tag)
        if other is not None:
            return PermitAnswer(False, f"{other} is merging at {gateway_tag}")
        s_gate, _ = self.map.loop_position(gate_m)
        waiting = {r for queue in self._spur_waiting.values() for r in queue}
        for name in sorted(self._seen):
            if name == robot or name in waiting or name in self._parked or self._stopped(name):
                continue
            s, d = self.map.loop_position(self._seen[name].position_m)
            if d > self.config.on_loop_m:
                continue
            behind = self.map.behind_m(s, s_gate)
            if behind <= self.config.merge_window_m:
                return PermitAnswer(
                    False, f"yielding to {name}, {behind:.2f} m behind the merge at {gateway_tag}"
                )
            if self.map.length_m - behind <= self.config.merge_ahead_m:
                return PermitAnswer(False, f"yielding to {name} beside the merge at {gateway_tag}")
        self._merging[gateway_tag] = robot
        return PermitAnswer(True)

    def _release(self, robot: str, gateway_tag: int) -> PermitAnswer:
        if self._merging.get(gateway_tag) == robot:
            del self._merging[gateway_tag]
        track = self.map.track_by(gateway=gateway_tag)
        if track is not None and self._spur_holder.get(track.station_tag) == robot:
            del self._spur_holder[track.station_tag]
        self._parked.pop(robot, None)
        return PermitAnswer(True)

    def spur_holder(self, station_tag: int) -> str | None:
        """Return the robot that holds the spur of ``station_tag`` (None if free)."""
        return self._spur_holder.get(station_tag)

    # --- parking --------------------------------------------------------------------------------

    def parking(self, robot: str, at_tag: int, needed: Collection[int]) -> ParkingChoice:
        """Choose where ``robot`` (without orders, standing at tag ``at_tag``) parks.

        Parameters
        ----------
        robot : str
            Robot name.
        at_tag : int
            The station it stands on (or last waypoint).
        needed : collection of int
            Station tags other robots' orders go to.

        Returns
        -------
        ParkingChoice
            Stay on a one-way side loop's station nobody needs; else the free loop spot
            nearest ahead of the robot.
        """
        track = next((t for t in self.map.side_tracks if t.station_tag == at_tag), None)
        if track is not None and not track.two_way and at_tag not in needed:
            choice = ParkingChoice(True, self.map.tags_m[at_tag], f"stays on {track.station}")
            self._parked[robot] = choice
            return choice
        taken = {c.position_m for r, c in self._parked.items() if r != robot and not c.stay}
        free = [spot for spot in self.spots if spot not in taken]
        if not free:
            raise InputError(
                f"no free parking spot for {robot}: {len(self.spots)} spots, all taken"
            )
        here = self.position(robot) or self.map.tags_m.get(at_tag) or free[0]
        s_here, _ = self.map.loop_position(here)
        spot = min(free, key=lambda p: (self.map.behind_m(s_here, self.map.loop_position(p)[0]), p))
        why = "in a spur" if track is not None and track.two_way else "its station is needed"
        if track is None:
            why = "not on a station"
        choice = ParkingChoice(
            False, spot, f"parks on the loop at ({spot[0]:.2f}, {spot[1]:.2f}): {why}"
        )
        self._parked[robot] = choice
        return choice

    def unpark(self, robot: str) -> None:
        """Forget ``robot``'s parking spot (it has a new order)."""
        self._parked.pop(robot, None)


def serve_traffic(bus: Bus, manager: TrafficManager) -> ServiceServer[Any, Any]:
    """Serve ``/traffic/permit`` on ``bus``.

    Parameters
    ----------
    bus : Bus
        The manager's bus.
    manager : TrafficManager
        The manager.

    Returns
    -------
    ServiceServer
    """
    return bus.serve(TRAFFIC_PERMIT, PermitRequest, PermitAnswer, manager.permit)
