"""wait-for-obstacle's decision: stop when the gap closes, release with hysteresis."""

from __future__ import annotations

from collections.abc import Sequence

from auranav.schemas.config import WaitForObstacleConfig


class ObstacleGate:
    """Two-threshold latch over the watched front ring sensors.

    Closed (stop) as soon as any watched reading is at or above ``stop_ticks``; open again
    (release) when every watched reading is below ``release_ticks`` and the robot has stood
    for at least ``min_hold_s``.

    Parameters
    ----------
    config : WaitForObstacleConfig
        Sensors, thresholds and hold time.
    """

    def __init__(self, config: WaitForObstacleConfig) -> None:
        self.config = config
        self.blocked = False
        self.blocked_since_s: float | None = None

    def reset(self) -> None:
        """Open the gate (a fresh start)."""
        self.blocked = False
        self.blocked_since_s = None

    def update(self, ring_ticks: Sequence[float], now_s: float) -> bool:
        """Feed one ring reading; return True while the robot must wait.

        Parameters
        ----------
        ring_ticks : sequence of 8 float
            Raw ring readings, index 0..7 (DESIGN.md section 4).
        now_s : float
            Bus time of the reading, in seconds.

        Returns
        -------
        bool
            The new state: True = blocked.
        """
        if len(ring_ticks) != 8:
            raise ValueError(f"ring values must have 8 entries, got {len(ring_ticks)}")
        watched = [float(ring_ticks[i]) for i in self.config.sensors]
        if not self.blocked:
            if max(watched) >= self.config.stop_ticks:
                self.blocked = True
                self.blocked_since_s = now_s
        else:
            held_s = now_s - (self.blocked_since_s if self.blocked_since_s is not None else now_s)
            if max(watched) < self.config.release_ticks and held_s >= self.config.min_hold_s:
                self.blocked = False
                self.blocked_since_s = None
        return self.blocked
