"""The path sequencer (thesis 4.2.2): a transport order becomes the route's legs.

The legs come from the route graph through the :class:`~auranav.services.topology.Topology`
interface (the same one the beacon answers from), so the plan sequencer, the beacon and the
field server agree on every leg and its key.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass

from auranav.errors import InputError
from auranav.services.topology import TagRole, Topology
from auranav.world.leg_kind import LegKind
from auranav.world.world import normalise_station_name


class PlanningError(InputError):
    """An order that cannot be planned (unknown station, no route); keeps its data.

    Parameters
    ----------
    message : str
        What went wrong, for humans.
    station : str
        The station as asked for ("" if not about a station).
    """

    def __init__(self, message: str, station: str = "") -> None:
        self.station = station
        super().__init__(message)


@dataclass(frozen=True)
class PlannedLeg:
    """One leg of a plan.

    Parameters
    ----------
    kind : LegKind
        What the leg does (station to gateway, along the loop, down to the station).
    start_tag, end_tag : int
        Waypoint tags at the ends.
    key : str
        Text form of the leg key (the field server's key).
    """

    kind: LegKind
    start_tag: int
    end_tag: int
    key: str


@dataclass(frozen=True)
class Plan:
    """A route as the plan sequencer drives it.

    Parameters
    ----------
    start_tag : int
        Where the route starts (a station, or the last waypoint passed on a re-plan).
    target_tag : int
        The target station's tag.
    legs : tuple of PlannedLeg
        In driving order; never empty.
    """

    start_tag: int
    target_tag: int
    legs: tuple[PlannedLeg, ...]

    def __post_init__(self) -> None:
        if not self.legs:
            raise PlanningError(f"a plan needs legs: route {self.start_tag} -> {self.target_tag}")

    def index_after(self, last_tag: int | None) -> int:
        """Return the index of the leg driven after passing waypoint ``last_tag``.

        Parameters
        ----------
        last_tag : int or None
            The last waypoint passed; None at the start.

        Returns
        -------
        int
            Leg index.
        """
        if last_tag is None:
            return 0
        for index, leg in enumerate(self.legs):
            if leg.start_tag == last_tag:
                return index
        raise PlanningError(f"tag {last_tag} starts no leg of the route {self.describe()}")

    def describe(self) -> str:
        """Return ``"1000 -LEAVE-> 1002 -TRANSIT-> 21 -DESCEND-> 20"``."""
        parts = [str(self.legs[0].start_tag)]
        for leg in self.legs:
            parts.append(f"-{leg.kind.name}-> {leg.end_tag}")
        return " ".join(parts)


class PathSequencer:
    """Turn ``robot -> station`` into a :class:`Plan` over the route graph.

    Parameters
    ----------
    topology : Topology
        Tag table and routes (``legs(start_tag, target_tag)``).
    """

    def __init__(self, topology: Topology) -> None:
        self.topology = topology

    def stations(self) -> Mapping[str, int]:
        """Return station name -> tag id, in tag-table order.

        Returns
        -------
        mapping of str to int
        """
        return {
            info.station: tag_id
            for tag_id, info in self.topology.tags.items()
            if info.role is TagRole.STATION
        }

    def resolve(self, station: str | int) -> int:
        """Return the tag of ``station`` (a name in any case, spaces/``_``/``-`` alike, or an id).

        Parameters
        ----------
        station : str or int
            ``"Stock 1"``, ``"stock_1"``, ``1000`` or ``"1000"``.

        Returns
        -------
        int
            The station's tag id.

        Raises
        ------
        PlanningError
            Unknown station; the message lists the valid ones.
        """
        stations = self.stations()
        text = str(station).strip()
        if re.fullmatch(r"\d+", text):
            if int(text) in stations.values():
                return int(text)
        else:
            wanted = normalise_station_name(text)
            for name, tag_id in stations.items():
                if normalise_station_name(name) == wanted:
                    return tag_id
        valid = ", ".join(f"{name} ({tag})" for name, tag in stations.items()) or "none"
        raise PlanningError(f"unknown station {text!r}; stations: {valid}", text)

    def station_name(self, tag_id: int) -> str:
        """Return the station name of tag ``tag_id`` (the id as text if it is no station).

        Parameters
        ----------
        tag_id : int
            A tag id.

        Returns
        -------
        str
        """
        info = self.topology.tags.get(tag_id)
        if info is not None and info.role is TagRole.STATION and info.station:
            return info.station
        return f"tag {tag_id}"

    def plan(self, start_tag: int, target_tag: int) -> Plan:
        """Return the plan from tag ``start_tag`` to station ``target_tag``.

        Parameters
        ----------
        start_tag : int
            A station, or a waypoint on the line (a re-plan from where the robot is).
        target_tag : int
            The target station's tag.

        Returns
        -------
        Plan

        Raises
        ------
        PlanningError
            Unknown tags or no route.
        """
        for tag_id in (start_tag, target_tag):
            if tag_id not in self.topology.tags:
                raise PlanningError(f"unknown tag {tag_id}")
        if self.topology.tags[target_tag].role is not TagRole.STATION:
            raise PlanningError(f"tag {target_tag} is not a station")
        legs = tuple(
            PlannedLeg(leg.kind, leg.start_tag, leg.end_tag, leg.key_text)
            for leg in self.topology.legs(start_tag, target_tag)
        )
        if not legs:
            raise PlanningError(
                f"no route from {self.station_name(start_tag)} to {self.station_name(target_tag)}"
            )
        return Plan(start_tag, target_tag, legs)
