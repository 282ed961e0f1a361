"""Liveliness keys: "this component is alive", as zenoh liveliness tokens.

Every auranav process declares one token per component it runs, under
``auranav/alive/<robot>/<component>``; fleet-wide components (the simulator, the mission planner)
use the robot segment :data:`FLEET`. A token vanishes when its process ends, is killed or loses
the network (after the link lease), so a watcher sees components appear and disappear without
any heartbeat code of our own. :class:`~auranav.bus.zenoh_transport.ZenohTransport` declares
and watches tokens; this module only spells the keys.
"""

from __future__ import annotations

from dataclasses import dataclass

from auranav.bus.topics import validate_segment

ALIVE_PREFIX = "auranav/alive"
"""Key prefix of every liveliness token."""
FLEET = "_fleet"
"""Robot segment of the components that serve the whole fleet."""


@dataclass(frozen=True, order=True)
class ComponentId:
    """One running component: its robot (or :data:`FLEET`) and its name.

    Parameters
    ----------
    robot : str
        Robot name, or :data:`FLEET` for fleet-wide components.
    component : str
        Component name, e.g. ``"move_robot"`` or ``"mission_planner"``.
    """

    robot: str
    component: str

    def __post_init__(self) -> None:
        validate_segment(self.robot, what="robot name")
        validate_segment(self.component, what="component name")

    @property
    def key(self) -> str:
        """The liveliness key expression, ``auranav/alive/<robot>/<component>``."""
        return f"{ALIVE_PREFIX}/{self.robot}/{self.component}"

    @classmethod
    def from_key(cls, key: str) -> ComponentId | None:
        """Return the component of a liveliness key, or ``None`` if it is not one of ours.

        Parameters
        ----------
        key : str
            A key expression.

        Returns
        -------
        ComponentId or None
            The parsed id.
        """
        prefix = ALIVE_PREFIX + "/"
        if not key.startswith(prefix):
            return None
        parts = key[len(prefix) :].split("/")
        if len(parts) != 2:
            return None
        try:
            return cls(parts[0], parts[1])
        except ValueError:
            return None

    def __str__(self) -> str:
        return f"{self.robot}/{self.component}"


def watch_key(robot: str | None = None) -> str:
    """Return the key expression matching every token of ``robot`` (all robots if ``None``).

    Parameters
    ----------
    robot : str or None
        A robot name, :data:`FLEET`, or ``None`` for everything.

    Returns
    -------
    str
        E.g. ``auranav/alive/amiro1/*``.
    """
    if robot is None:
        return f"{ALIVE_PREFIX}/*/*"
    return f"{ALIVE_PREFIX}/{validate_segment(robot, what='robot name')}/*"


@dataclass(frozen=True)
class AliveEvent:
    """A component appeared (``alive`` True) or disappeared.

    Parameters
    ----------
    component : ComponentId
        Which component.
    alive : bool
        True when its token appeared, False when it vanished.
    """

    component: ComponentId
    alive: bool
