"""The small view of the world the beacon needs: a tag table and routes made of legs.

The beacon answers from this interface, not from the world's classes, so it can run on a drawn
two-station world in tests; :mod:`auranav.world` provides it for real layouts.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from enum import Enum
from typing import Protocol

from auranav.world.leg_kind import LegKind


class TagRole(Enum):
    """What an RFID tag marks."""

    STATION = "station"
    """The end of a side track: a station (Stock 1, Assembly 2, ...)."""
    FORK = "fork"
    """A Y fork where a side track joins the transit loop (gateway or descent)."""
    LINE = "line"
    """A tag on a line that is neither (e.g. on the main line inside a side loop)."""


@dataclass(frozen=True)
class TagInfo:
    """One tag of the tag table.

    Parameters
    ----------
    tag_id : int
        The RFID id.
    role : TagRole
        What it marks.
    station : str
        Name of the station the tag belongs to (its own or the one whose side track it is on),
        "" if none.
    """

    tag_id: int
    role: TagRole
    station: str = ""


class LegView(Protocol):
    """A leg of a route: the part between two waypoint tags with one pair of fields.

    ``kind`` is :attr:`LegKind.LEAVE` (station to its gateway), :attr:`LegKind.TRANSIT` (along
    the loop) or :attr:`LegKind.DESCEND` (descent fork to the station); ``key_text`` is the
    stable string form of the leg key under which the field server holds the leg's fields.
    """

    @property
    def kind(self) -> LegKind:
        """What the leg does."""
        ...

    @property
    def start_tag(self) -> int:
        """The waypoint tag where the leg starts."""
        ...

    @property
    def end_tag(self) -> int:
        """The waypoint tag where the leg ends (the switch to the next leg)."""
        ...

    @property
    def key_text(self) -> str:
        """Stable string form of the leg key."""
        ...


class Topology(Protocol):
    """Tags and routes, as the beacon asks for them."""

    @property
    def tags(self) -> Mapping[int, TagInfo]:
        """The tag table by id."""
        ...

    def legs(self, start_tag: int, target_tag: int) -> Sequence[LegView]:
        """Return the legs of the route from ``start_tag`` to ``target_tag``, in order."""
        ...


@dataclass(frozen=True)
class SimpleLeg:
    """A plain :class:`LegView` (for hand-made topologies and adapters).

    Parameters
    ----------
    kind : LegKind
        What the leg does.
    start_tag, end_tag : int
        Waypoint tags at the ends.
    key_text : str
        Stable string form of the leg key.
    """

    kind: LegKind
    start_tag: int
    end_tag: int
    key_text: str

    def __post_init__(self) -> None:
        if not isinstance(self.kind, LegKind):
            raise TypeError(f"a leg's kind must be a LegKind, got {self.kind!r}")


class TableTopology:
    """A :class:`Topology` from explicit tables (hand-made worlds, tests, adapters).

    Parameters
    ----------
    tags : iterable of TagInfo
        The tag table.
    routes : mapping
        ``(start_tag, target_tag) -> legs`` for every route offered.
    """

    def __init__(
        self,
        tags: Sequence[TagInfo],
        routes: Mapping[tuple[int, int], Sequence[LegView]],
    ) -> None:
        self._tags = {t.tag_id: t for t in tags}
        if len(self._tags) != len(tags):
            raise ValueError("tag ids must be unique")
        self._routes = {k: tuple(v) for k, v in routes.items()}

    @property
    def tags(self) -> Mapping[int, TagInfo]:
        """The tag table by id."""
        return self._tags

    def legs(self, start_tag: int, target_tag: int) -> Sequence[LegView]:
        """Return the legs of the route ``start_tag -> target_tag`` ([] if there is none).

        Parameters
        ----------
        start_tag, target_tag : int
            The route's ends.

        Returns
        -------
        sequence of LegView
        """
        return self._routes.get((start_tag, target_tag), ())
