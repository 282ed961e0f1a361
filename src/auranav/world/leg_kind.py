"""The kinds of leg a route is made of: one name per thing.

Inside the process a leg kind is a :class:`LegKind` member, from the route
(:mod:`auranav.world.routes`) through the beacon's topology to the path and plan sequencers.
Messages on the bus carry its ``name`` (``"LEAVE"``, ``"TRANSIT"``, ``"DESCEND"``: the beacon's
``LegAnswer.kind``, the plan state's ``leg_kind``), written once where the message is built.
"""

from __future__ import annotations

import enum


class LegKind(enum.Enum):
    """The plan states of the thesis's AAL plan (6.3)."""

    LEAVE = "leave"
    """From a station to its gateway fork on the transit loop."""
    TRANSIT = "transit"
    """Along the transit loop."""
    DESCEND = "descend"
    """From a descent fork down the side track to the station."""
