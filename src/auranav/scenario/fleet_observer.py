"""Watch every robot's motor actions on the bus, for the video (vectors) and the summary."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np
from numpy.typing import NDArray

from auranav.bus import topics
from auranav.bus.bus import Bus
from auranav.bus.messages import ActionKind, MotorAction
from auranav.viz.video import RobotFrame


class FleetObserver:
    """Keep the latest motor action of every schema of every robot.

    Parameters
    ----------
    bus : Bus
        The fleet's bus.
    robots : sequence of str
        Robot names.
    window_s : float
        An action older than this (bus time) no longer counts as active, seconds.
    """

    def __init__(self, bus: Bus, robots: Sequence[str], *, window_s: float = 0.1) -> None:
        self.bus = bus
        self.robots = tuple(robots)
        self.window_s = window_s
        self._latest: dict[str, dict[str, MotorAction]] = {r: {} for r in self.robots}
        for robot in self.robots:
            bus.subscribe(topics.interconnection(robot), MotorAction, self._handler(robot))

    def _handler(self, robot: str) -> Callable[[MotorAction], None]:
        latest = self._latest[robot]

        def on_action(message: MotorAction) -> None:
            latest[message.sender] = message

        return on_action

    def active_vectors(self, robot: str) -> list[tuple[str, float, float]]:
        """Return the active actions of ``robot`` as (sender, vx_mps, vy_mps), by sender name.

        Parameters
        ----------
        robot : str
            Robot name.

        Returns
        -------
        list of (str, float, float)
            An interrupt is drawn as a zero vector of its sender.
        """
        now = self.bus.clock.now_s()
        out = []
        for sender in sorted(self._latest[robot]):
            action = self._latest[robot][sender]
            if now - action.stamp_s > self.window_s:
                continue
            if action.kind is ActionKind.INTERRUPT:
                out.append((sender, 0.0, 0.0))
            else:
                out.append((sender, action.x_mps, action.y_mps))
        return out

    def frames(self, true_pose: NDArray[np.float64], states: Mapping[str, str]) -> list[RobotFrame]:
        """Return the video frames of every robot.

        Parameters
        ----------
        true_pose : (N, 3) float64 array
            True poses in the order of ``robots``.
        states : mapping
            Robot name -> plan state name.

        Returns
        -------
        list of RobotFrame
        """
        return [
            RobotFrame(
                name,
                float(x),
                float(y),
                float(th),
                self.active_vectors(name),
                states.get(name, ""),
            )
            for name, (x, y, th) in zip(self.robots, true_pose.tolist(), strict=True)
        ]
