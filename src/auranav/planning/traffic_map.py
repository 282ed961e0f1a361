"""The geometry the traffic manager decides on: the transit loop, its forks and side tracks.

:class:`TrafficMap` turns a world position into loop coordinates (arc length ``s`` along the
travel direction, signed offset ``d`` from the centre line, positive to the left), knows every
station's side track (descent fork, gateway, one-way side loop or two-way spur) and where robots
may park on the loop. :func:`traffic_map_from_graph` builds it from a world's route graph, so
nothing in it is tuned to one layout. The policy lives in
:mod:`auranav.planning.traffic_manager`.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from auranav.errors import InputError
from auranav.fields.polyline import Polyline
from auranav.planning.config import TrafficConfig
from auranav.types import Points

if TYPE_CHECKING:
    from auranav.world.route_graph import RouteGraph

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


@dataclass(frozen=True)
class Capacity:
    """How many robots a world holds at the headway used (``auranav world check``).

    Parameters
    ----------
    loop : int
        Robots on the transit loop, one per ``headway_m`` of its length.
    stations : int
        One robot on each station.
    parking : int
        Parking spots off the loop (sidings, spots between tags): none yet besides stations.
    headway_m : float
        The headway counted with, metres.
    loop_length_m : float
        Length of the transit loop, metres.
    """

    loop: int
    stations: int
    parking: int
    headway_m: float
    loop_length_m: float

    @property
    def total(self) -> int:
        """Robots the world holds in all."""
        return self.loop + self.stations + self.parking

    def describe(self) -> str:
        """Return the capacity in one line, for humans."""
        return (
            f"capacity: {self.total} robots ({self.loop} on the {self.loop_length_m:.2f} m loop "
            f"at a {self.headway_m:.2f} m headway, {self.stations} on stations, "
            f"{self.parking} parking spots)"
        )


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
        self.loop = Polyline(loop, closed=True)
        """The loop's centre line: the one arclength coordinate the metrics use too."""
        self.loop_m = self.loop.vertices
        self.length_m = self.loop.length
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
        s, d = self.loop_coordinates(point_m)
        return (s, abs(d))

    def loop_coordinates(self, point_m: tuple[float, float]) -> tuple[float, float]:
        """Return ``(s, d)``: arc length of the nearest loop point and the signed offset.

        Parameters
        ----------
        point_m : tuple of float
            World (x, y) in metres.

        Returns
        -------
        tuple of float
            ``s`` in [0, length) metres along the travel direction; ``d`` in metres, positive
            to the left of the travel direction.
        """
        key = (float(point_m[0]), float(point_m[1]))
        found = self._positions.get(key)
        if found is not None:
            return found
        found = self.loop.locate(*key)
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
        x, y = self.loop.point_at(s_m)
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

    def capacity(self, config: TrafficConfig) -> Capacity:
        """Return how many robots this world holds at ``config.headway_m``.

        Parameters
        ----------
        config : TrafficConfig
            ``headway_m``.

        Returns
        -------
        Capacity
        """
        loop = int(self.length_m // config.headway_m)
        return Capacity(loop, len(self.side_tracks), 0, config.headway_m, self.length_m)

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
    from auranav.world.leg_kind import LegKind
    from auranav.world.route_graph import concatenate
    from auranav.world.routes import route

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
