"""Where each robot's time goes: moving, following, queued, held, parked (the fleet summary).

Sampled on the bus clock at a fixed rate from the plan sequencers' own view:

parked
    No order running (dwelling on a station between orders, parked, or done).
held
    An order runs and the traffic manager holds the robot (a spur, a merge).
queued
    wait-for-obstacle stops it (a queue before a station or on a side track).
following
    avoid-obstacle's car-following slows or stops it behind the robot ahead.
moving
    An order runs and nothing of the above holds it back.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

ACTIVITIES = ("moving", "following", "queued", "held", "parked")
"""The categories, in the order the summary prints them."""


def activity_of(busy: bool, waiting: str) -> str:
    """Return the category of one robot at one moment.

    Parameters
    ----------
    busy : bool
        True while an order runs.
    waiting : str
        The plan sequencer's reason to wait: "" (none), ``queue``, ``following`` or a traffic
        hold's reason.

    Returns
    -------
    str
        One of :data:`ACTIVITIES`.
    """
    if not busy:
        return "parked"
    if not waiting:
        return "moving"
    if waiting == "queue":
        return "queued"
    if waiting == "following":
        return "following"
    return "held"


@dataclass
class FleetActivity:
    """Seconds per robot and category, accumulated sample by sample.

    Parameters
    ----------
    robots : iterable of str
        Robot names.
    """

    robots: Iterable[str]
    seconds: dict[str, dict[str, float]] = field(init=False)
    _last_s: float | None = field(init=False, default=None)

    def __post_init__(self) -> None:
        self.seconds = {robot: dict.fromkeys(ACTIVITIES, 0.0) for robot in self.robots}

    def sample(self, now_s: float, activities: Mapping[str, str]) -> None:
        """Count the time since the last sample in each robot's current category.

        Parameters
        ----------
        now_s : float
            Bus time, seconds.
        activities : mapping of str to str
            Robot -> category (:func:`activity_of`).
        """
        if self._last_s is not None and now_s > self._last_s:
            step = now_s - self._last_s
            for robot, activity in activities.items():
                self.seconds[robot][activity] += step
        self._last_s = now_s
