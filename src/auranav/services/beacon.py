"""The beacon: topology questions answered from the route graph (the thesis's beacon_node).

Three questions, each a pure method of :class:`Beacon` and a bus service served by
:func:`serve_beacon` (requests, answers and service names in
:mod:`auranav.services.beacon_messages`):

- ``identify``: what is tag ``t`` (station, fork, line; which station)?
- ``leg``: on the route ``initial -> target``, having last passed waypoint ``last`` (None at the
  start), which leg is driven now and under which key are its fields?
- ``waypoint``: the robot reads tag ``t`` on that leg: what does it mean? START (the initial
  station, not yet left), ASCEND (reached the gateway: switch to the transit leg), DESCEND
  (reached the descent fork: switch to the side track), STOP (reached the target station),
  TRANSIT (any other known tag: keep going). ``reached`` says whether a waypoint was reached.

Unknown tags and routes are errors (the service reports them to the caller), never a guess.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from auranav.bus.bus import Bus
from auranav.errors import InputError
from auranav.services.beacon_messages import (
    BEACON_IDENTIFY,
    BEACON_LEG,
    BEACON_WAYPOINT,
    LegAnswer,
    LegQuery,
    TagAnswer,
    TagQuery,
    Waypoint,
    WaypointAnswer,
    WaypointQuery,
)
from auranav.services.topology import LegView, TagInfo, Topology
from auranav.world.leg_kind import LegKind

if TYPE_CHECKING:
    from auranav.bus.services import ServiceServer


class UnknownTag(InputError):
    """A tag id that is not in the tag table.

    Parameters
    ----------
    tag_id : int
        The id asked for.
    """

    def __init__(self, tag_id: int) -> None:
        self.tag_id = tag_id
        super().__init__(f"unknown RFID tag {tag_id}")


# --- the answers ----------------------------------------------------------------------------------


class Beacon:
    """Answer topology questions from a :class:`~auranav.services.topology.Topology`.

    Parameters
    ----------
    topology : Topology
        Tag table and routes.
    """

    def __init__(self, topology: Topology) -> None:
        self.topology = topology

    def identify(self, tag_id: int) -> TagInfo:
        """Return what tag ``tag_id`` is.

        Parameters
        ----------
        tag_id : int
            An RFID id.

        Returns
        -------
        TagInfo
        """
        info = self.topology.tags.get(tag_id)
        if info is None:
            raise UnknownTag(tag_id)
        return info

    def _legs(self, initial_tag: int, target_tag: int) -> list[LegView]:
        self.identify(initial_tag)
        self.identify(target_tag)
        legs = list(self.topology.legs(initial_tag, target_tag))
        if not legs:
            raise InputError(f"no route from tag {initial_tag} to tag {target_tag}")
        return legs

    def leg(self, initial_tag: int, target_tag: int, last_tag: int | None) -> LegAnswer:
        """Return the leg driven after passing waypoint ``last_tag`` (None: the first leg).

        Parameters
        ----------
        initial_tag, target_tag : int
            The route's ends.
        last_tag : int or None
            The last waypoint passed: the start tag of the leg now driven.

        Returns
        -------
        LegAnswer
        """
        legs = self._legs(initial_tag, target_tag)
        index = self._leg_index(legs, initial_tag, target_tag, last_tag)
        leg = legs[index]
        return LegAnswer(
            leg_key=leg.key_text,
            kind=leg.kind.name,
            start_tag=leg.start_tag,
            end_tag=leg.end_tag,
            index=index,
            count=len(legs),
        )

    @staticmethod
    def _leg_index(
        legs: list[LegView], initial_tag: int, target_tag: int, last_tag: int | None
    ) -> int:
        if last_tag is None:
            return 0
        for index, leg in enumerate(legs):
            if leg.start_tag == last_tag:
                return index
        starts = [leg.start_tag for leg in legs]
        raise InputError(
            f"tag {last_tag} is not a waypoint of the route {initial_tag} -> {target_tag} "
            f"(its legs start at {starts})"
        )

    def waypoint(
        self, initial_tag: int, target_tag: int, last_tag: int | None, tag_id: int
    ) -> WaypointAnswer:
        """Return what reading ``tag_id`` means on the current leg.

        Parameters
        ----------
        initial_tag, target_tag : int
            The route's ends.
        last_tag : int or None
            The last waypoint passed (None at the start).
        tag_id : int
            The tag just read.

        Returns
        -------
        WaypointAnswer
        """
        self.identify(tag_id)
        legs = self._legs(initial_tag, target_tag)
        index = self._leg_index(legs, initial_tag, target_tag, last_tag)
        leg = legs[index]
        if tag_id == leg.end_tag and not (index == 0 and tag_id == leg.start_tag):
            if index == len(legs) - 1:
                return WaypointAnswer(tag_id, Waypoint.STOP, True, None)
            following = legs[index + 1]
            event = {LegKind.TRANSIT: Waypoint.ASCEND, LegKind.DESCEND: Waypoint.DESCEND}.get(
                following.kind, Waypoint.TRANSIT
            )
            return WaypointAnswer(tag_id, event, True, following.key_text)
        if tag_id == initial_tag and index == 0:
            return WaypointAnswer(tag_id, Waypoint.START, False, None)
        return WaypointAnswer(tag_id, Waypoint.TRANSIT, False, None)


# --- the bus services -------------------------------------------------------------------------


def serve_beacon(bus: Bus, beacon: Beacon) -> list[ServiceServer[Any, Any]]:
    """Serve the beacon's three questions on ``bus``.

    Parameters
    ----------
    bus : Bus
        The bus of the beacon's node.
    beacon : Beacon
        The answers.

    Returns
    -------
    list of ServiceServer
        The three servers (``close()`` them to stop).
    """

    def identify(q: TagQuery) -> TagAnswer:
        info = beacon.identify(q.tag_id)
        return TagAnswer(info.tag_id, info.role, info.station)

    return [
        bus.serve(BEACON_IDENTIFY, TagQuery, TagAnswer, identify),
        bus.serve(
            BEACON_LEG,
            LegQuery,
            LegAnswer,
            lambda q: beacon.leg(q.initial_tag, q.target_tag, q.last_tag),
        ),
        bus.serve(
            BEACON_WAYPOINT,
            WaypointQuery,
            WaypointAnswer,
            lambda q: beacon.waypoint(q.initial_tag, q.target_tag, q.last_tag, q.tag_id),
        ),
    ]
