"""Progress monitoring: tell a stalled robot from one that waits in a queue.

A robot progresses while it covers ``stall_distance_m`` within every ``stall_window_s``. Time
spent waiting (wait-for-obstacle holding it in a queue, or a traffic hold) does not count: each
wait restarts the window, so a robot is only stalled after a full window of not waiting and not
moving. A missing pose counts as no progress (and the verdict says so).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass


class Progress(enum.Enum):
    """The monitor's verdict after one observation."""

    MOVING = "moving"
    WAITING = "waiting"
    STALLED = "stalled"


@dataclass
class ProgressMonitor:
    """Watch one robot's positions over time.

    Parameters
    ----------
    stall_window_s : float
        Window in seconds.
    stall_distance_m : float
        Least distance covered within a window, in metres.
    """

    stall_window_s: float
    stall_distance_m: float

    def __post_init__(self) -> None:
        self.reset(None, None)

    def reset(self, t_s: float | None, position_m: tuple[float, float] | None) -> None:
        """Restart the window at ``t_s`` from ``position_m`` (None: at the next observation).

        Parameters
        ----------
        t_s : float or None
            Bus time in seconds.
        position_m : tuple of float or None
            World (x, y) in metres.
        """
        self._anchor_t_s = t_s
        self._anchor_m = position_m
        self.last_position_m: tuple[float, float] | None = position_m
        self.pose_missing = False

    def observe(
        self, t_s: float, position_m: tuple[float, float] | None, *, waiting: bool
    ) -> Progress:
        """Record one observation and return the verdict.

        Parameters
        ----------
        t_s : float
            Bus time in seconds.
        position_m : tuple of float or None
            World (x, y) in metres; None when no fresh pose is available.
        waiting : bool
            True while the robot is held on purpose (queue or traffic).

        Returns
        -------
        Progress
            WAITING, MOVING, or STALLED once a whole window passed without progress.
        """
        self.pose_missing = position_m is None
        if position_m is not None:
            self.last_position_m = position_m
        if waiting:
            self.reset(t_s, position_m)
            return Progress.WAITING
        if self._anchor_t_s is None:
            self.reset(t_s, position_m)
            return Progress.MOVING
        if position_m is not None:
            if self._anchor_m is None:
                self._anchor_m = position_m
            moved = math.dist(position_m, self._anchor_m)
            if moved >= self.stall_distance_m:
                self._anchor_t_s, self._anchor_m = t_s, position_m
                return Progress.MOVING
        if t_s - self._anchor_t_s >= self.stall_window_s:
            return Progress.STALLED
        return Progress.MOVING

    def describe(self) -> str:
        """Return why the robot counts as stalled, for the failure reason."""
        if self.pose_missing or self.last_position_m is None:
            return f"no fresh pose fix for {self.stall_window_s:g} s"
        x, y = self.last_position_m
        return (
            f"moved less than {self.stall_distance_m:g} m in {self.stall_window_s:g} s "
            f"at ({x:.3f}, {y:.3f}) m"
        )
