"""The escape behaviour: a noise vector for a while, to shake a robot out of a local minimum.

The schema layer has no escape schema of its own, so the plan sequencer adds one the way a motor
schema would: a motor action from sender :data:`~auranav.planning.messages.ESCAPE_SENDER` on
``/R/interconnection``, summed by move-robot with the other schemas' vectors. The direction is
drawn from ``rng`` every ``period_s``; the action is re-sent at every tick so it stays inside
move-robot's window.
"""

from __future__ import annotations

import math

import numpy as np

from auranav.bus import topics
from auranav.bus.bus import Bus
from auranav.bus.messages import ActionKind, MotorAction
from auranav.planning.messages import ESCAPE_SENDER


class Escape:
    """Publish a random motor action for ``duration_s`` once started.

    Parameters
    ----------
    robot : str
        Robot name.
    bus : Bus
        The robot's bus.
    rng : numpy.random.Generator
        Source of the noise directions.
    speed_mps : float
        Length of the noise vector, in m/s.
    duration_s : float
        How long one escape lasts, in seconds.
    period_s : float
        How often a new direction is drawn, in seconds.
    """

    def __init__(
        self,
        robot: str,
        bus: Bus,
        rng: np.random.Generator,
        *,
        speed_mps: float,
        duration_s: float,
        period_s: float,
    ) -> None:
        self._bus = bus
        self._rng = rng
        self._actions = bus.publisher(topics.interconnection(robot), MotorAction)
        self.speed_mps = speed_mps
        self.duration_s = duration_s
        self.period_s = period_s
        self._until_s = -math.inf
        self._next_draw_s = -math.inf
        self._vector = (0.0, 0.0)
        self.count = 0
        """Escapes started so far."""

    @property
    def running(self) -> bool:
        """Whether an escape is under way."""
        return self._bus.clock.now_s() < self._until_s

    def start(self) -> None:
        """Begin an escape now."""
        now = self._bus.clock.now_s()
        self._until_s = now + self.duration_s
        self._next_draw_s = now
        self.count += 1

    def stop(self) -> None:
        """End an escape early."""
        self._until_s = -math.inf

    def tick(self) -> None:
        """Send the current noise vector while running (call at move-robot's rate or faster)."""
        now = self._bus.clock.now_s()
        if now >= self._until_s:
            return
        if now >= self._next_draw_s:
            angle = float(self._rng.uniform(-math.pi, math.pi))
            self._vector = (self.speed_mps * math.cos(angle), self.speed_mps * math.sin(angle))
            self._next_draw_s = now + self.period_s
        x, y = self._vector
        self._actions.publish(MotorAction(ESCAPE_SENDER, x, y, ActionKind.COMMON, now))
