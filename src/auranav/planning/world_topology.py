"""A world's route graph as the :class:`~auranav.services.topology.Topology` of the planners.

The beacon, the path sequencer and the plan sequencer share it.

Routes come from :func:`auranav.world.routes.route` and are cached per ``(start, target)``
(the beacon asks at every tag read). A route may start at a station or at any other tag on the
line (a re-plan from the last waypoint passed): it is then routed from the tag's position.
A robot that starts on the line between tags (``--robots N`` beyond the stations) gets a
*start mark* (:meth:`WorldTopology.add_start_pose`): a negative id no RFID tag carries, routed
from the robot's pose and heading, so its first leg starts where it stands. The id encodes the
pose (:mod:`auranav.planning.start_mark`), so every process with the same world, a restarted one
too, reads the same pose from it: no table of marks is kept.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterator, Mapping, Sequence

from auranav.errors import InputError
from auranav.planning.start_mark import decode_start_mark, encode_start_mark, is_start_mark
from auranav.services.topology import LegView, SimpleLeg, TagInfo, TagRole
from auranav.world.leg_kind import LegKind
from auranav.world.route_graph import RouteGraph
from auranav.world.routes import RouteParams, route
from auranav.world.track_parameters import derive_track_parameters

MARK_ROUTES_KEPT = 256
"""Routes from start marks kept (every re-plan from a pose has a mark of its own; the routes
between tags are few and all kept)."""


class WorldTopology:
    """Tags and routes of a world's route graph.

    Parameters
    ----------
    graph : RouteGraph
        The world's route graph.
    params : RouteParams or None
        Overlap and band widths of the legs (default: derived from the world's geometry,
        :func:`auranav.world.track_parameters.derive_track_parameters`; the AAL's values on
        the AAL and on any roomier world).
    """

    def __init__(self, graph: RouteGraph, params: RouteParams | None = None) -> None:
        self.graph = graph
        self.params = params or derive_track_parameters(graph).route_params()
        self._routes: dict[tuple[int, int], tuple[SimpleLeg, ...]] = {}
        self._mark_routes: deque[tuple[int, int]] = deque()  # routes from marks, oldest first
        forks: dict[int, str] = {}
        for station in graph.world.stations:
            assert station.station is not None
            for leg in self.legs(station.id, station.id):  # a lap: gateway and descent forks
                if leg.kind is LegKind.LEAVE:
                    forks[leg.end_tag] = station.station
                if leg.kind is LegKind.DESCEND:
                    forks[leg.start_tag] = station.station
        tags: dict[int, TagInfo] = {}
        for tag in graph.world.tags:
            if tag.station is not None:
                tags[tag.id] = TagInfo(tag.id, TagRole.STATION, tag.station)
            elif tag.id in forks:
                tags[tag.id] = TagInfo(tag.id, TagRole.FORK, forks[tag.id])
            else:
                tags[tag.id] = TagInfo(tag.id, TagRole.LINE, "")
        self._tags = _TagTable(tags)

    @property
    def tags(self) -> Mapping[int, TagInfo]:
        """The tag table by id (iterates over the RFID tags; every start mark is in it too)."""
        return self._tags

    def add_start_pose(self, x_m: float, y_m: float, heading_rad: float) -> int:
        """Return the start mark of a pose on the line: a negative id, alike in every process.

        Parameters
        ----------
        x_m, y_m : float
            Position on the line, world metres.
        heading_rad : float
            Heading (picks the travel direction of the line there).

        Returns
        -------
        int
            The mark's id, usable as a start tag of :meth:`legs` (never as a target).

        Raises
        ------
        InputError
            A pose off the world's frame.
        """
        return encode_start_mark(self.graph.world.frame, x_m, y_m, heading_rad)

    def start_pose(self, mark: int) -> tuple[float, float, float] | None:
        """Return the pose ``(x_m, y_m, heading_rad)`` of start mark ``mark`` (None: no mark).

        Parameters
        ----------
        mark : int
            An id from :meth:`add_start_pose` (any other tag gives None).

        Returns
        -------
        tuple of float or None
            The centre of the mark's cell (within 1 mm of the pose on the Assembly Line).
        """
        return decode_start_mark(self.graph.world.frame, mark) if is_start_mark(mark) else None

    def legs(self, start_tag: int, target_tag: int) -> Sequence[LegView]:
        """Return the legs from tag ``start_tag`` to station ``target_tag`` (() if none).

        Parameters
        ----------
        start_tag : int
            A station, or any tag on the line.
        target_tag : int
            A station.

        Returns
        -------
        sequence of LegView
        """
        key = (start_tag, target_tag)
        if key not in self._routes:
            if is_start_mark(start_tag):
                self._mark_routes.append(key)
                if len(self._mark_routes) > MARK_ROUTES_KEPT:
                    self._routes.pop(self._mark_routes.popleft(), None)
            self._routes[key] = self._route(start_tag, target_tag)
        return self._routes[key]

    def _route(self, start_tag: int, target_tag: int) -> tuple[SimpleLeg, ...]:
        world = self.graph.world
        pose = self.start_pose(start_tag)
        try:
            goal = world.tag(target_tag)
            if pose is not None:
                found = route(self.graph, pose, goal, self.params)
                return tuple(
                    SimpleLeg(
                        leg.kind,
                        leg.start_tag.id if leg.start_tag is not None else start_tag,
                        leg.end_tag.id,
                        str(leg.key),
                    )
                    for leg in found.legs
                )
            start = world.tag(start_tag)
            found = route(
                self.graph, start if start.station else start.position_m, goal, self.params
            )
        except InputError:
            return ()
        legs = list(found.legs)
        if start.station is None:  # from a pose: drive from the leg that leaves this tag
            starting = [
                i for i, leg in enumerate(legs) if leg.start_tag and leg.start_tag.id == start_tag
            ]
            legs = legs[starting[0] :] if starting else legs
        out = []
        for i, leg in enumerate(legs):
            first = leg.start_tag.id if leg.start_tag is not None else start_tag
            kind = leg.kind
            if i == 0 and start.station is None and kind is LegKind.LEAVE:
                kind = LegKind.TRANSIT  # a pose on the loop does not leave a station
            out.append(SimpleLeg(kind, first if i else start_tag, leg.end_tag.id, str(leg.key)))
        return tuple(out)


class _TagTable(Mapping[int, TagInfo]):
    """The RFID tags by id, and every start mark (a line tag) looked up by its id."""

    def __init__(self, tags: dict[int, TagInfo]) -> None:
        self._tags = tags

    def __getitem__(self, tag_id: int) -> TagInfo:
        info = self._tags.get(tag_id)
        if info is not None:
            return info
        if isinstance(tag_id, int) and is_start_mark(tag_id):
            return TagInfo(tag_id, TagRole.LINE, "")
        raise KeyError(tag_id)

    def __iter__(self) -> Iterator[int]:
        return iter(self._tags)

    def __len__(self) -> int:
        return len(self._tags)
