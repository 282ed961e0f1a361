"""The AMiRo ROS floor-sensor PID line follower: the baseline our schemas are measured against.

A controller on the bus, like a schema controller, but without fields or a map: it reads the
two front floor sensors and steers to keep the line between them (DESIGN.md section 4). Every
``period_s`` (10 Hz):

- ``error = FRONT_RIGHT - FRONT_LEFT``: the raw floor values (ticks) of sensors 0 and 3, each
  averaged over the last ``samples`` readings received on ``/R/proximity_floor/values``;
- ``omega = omega_scale * (kp e + ki sum(e) + kd (e - e_prev))``: a discrete PID over the
  control ticks (sum and difference per tick, as the original), in rad/s;
- ``v = max(v_min, v_nom - speed_slope |omega|)``, in m/s;

and it publishes ``/R/cmd_vel``. Drifting right of the line puts FRONT_RIGHT on white (high)
and FRONT_LEFT on black (low): ``e > 0`` turns left (counter-clockwise), back onto the line.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, replace

from auranav.bus import topics
from auranav.bus.bus import Bus, Publisher
from auranav.bus.messages import DriveCommand, FloorValues
from auranav.errors import InputError

FRONT_RIGHT = 0
"""Floor sensor index of FRONT_RIGHT (44.5, -3.5) mm."""
FRONT_LEFT = 3
"""Floor sensor index of FRONT_LEFT (44.5, +3.5) mm."""


@dataclass(frozen=True)
class LineFollowerConfig:
    """Gains and speeds of the PID line follower (AMiRo ROS values in simulation).

    Parameters
    ----------
    kp, ki, kd : float
        PID gains on the error in ticks (per control tick for ``ki`` and ``kd``).
    omega_scale : float
        rad/s per unit of the PID output (1e-5).
    nominal_speed_mps : float
        v_nom, the speed on a straight line, in m/s (0.07).
    min_speed_mps : float
        Lower limit of the forward speed, in m/s (0.02).
    speed_slope : float
        Slow-down per rad/s of turn, in m/s per rad/s (0.25).
    period_s : float
        Control period, in seconds (0.1: 10 Hz).
    samples : int
        Floor readings averaged per sensor (4).
    """

    kp: float = 2.1
    ki: float = 0.2
    kd: float = 5.0
    omega_scale: float = 1e-5
    nominal_speed_mps: float = 0.07
    min_speed_mps: float = 0.02
    speed_slope: float = 0.25
    period_s: float = 0.1
    samples: int = 4

    def __post_init__(self) -> None:
        for name in ("kp", "ki", "kd", "speed_slope", "min_speed_mps"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise InputError(f"LineFollowerConfig.{name} must be a number >= 0, got {value!r}")
        for name in ("omega_scale", "nominal_speed_mps", "period_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise InputError(
                    f"LineFollowerConfig.{name} must be a positive number, got {value!r}"
                )
        if not isinstance(self.samples, int) or self.samples < 1:
            raise InputError(
                f"LineFollowerConfig.samples must be an integer >= 1, got {self.samples!r}"
            )

    @classmethod
    def preset(cls, name: str) -> LineFollowerConfig:
        """Return the gains of the AMiRo ROS code: ``simulation`` (2.1, 0.2, 5) or ``robot``.

        Parameters
        ----------
        name : str
            ``simulation`` or ``robot`` (2, 0.1, 5 on the real robot).

        Returns
        -------
        LineFollowerConfig
        """
        key = name.strip().lower()
        if key == "simulation":
            return cls()
        if key == "robot":
            return cls(kp=2.0, ki=0.1, kd=5.0)
        raise InputError(f"unknown line follower preset {name!r}; expected simulation or robot")

    def at_speed(self, nominal_speed_mps: float) -> LineFollowerConfig:
        """Return a copy driving at ``nominal_speed_mps`` (the gains unchanged).

        Parameters
        ----------
        nominal_speed_mps : float
            New v_nom, in m/s.

        Returns
        -------
        LineFollowerConfig
        """
        return replace(self, nominal_speed_mps=nominal_speed_mps)


class PidLineFollower:
    """Follow the drawn line with the two front floor sensors (the AMiRo ROS baseline).

    Parameters
    ----------
    robot : str
        Robot name (topic prefix).
    config : LineFollowerConfig
        Gains and speeds.

    Notes
    -----
    Run it with ``executor.add(follower, rate_hz=1 / config.period_s)``; it publishes nothing
    until the first floor reading arrives. ``state_name`` is ``"line following"`` for videos.
    """

    state_name = "line following"

    def __init__(self, robot: str, config: LineFollowerConfig | None = None) -> None:
        self.robot = topics.validate_segment(robot, what="robot name")
        self.config = config if config is not None else LineFollowerConfig()
        self._right: deque[int] = deque(maxlen=self.config.samples)
        self._left: deque[int] = deque(maxlen=self.config.samples)
        self._sum = 0.0
        self._previous: float | None = None
        self._bus: Bus | None = None
        self._cmd: Publisher[DriveCommand] | None = None
        self.last_command: DriveCommand | None = None
        self.last_error = 0.0

    def setup(self, bus: Bus) -> None:
        """Subscribe to the floor sensors and publish drive commands on ``bus``.

        Parameters
        ----------
        bus : Bus
            The robot's bus.
        """
        if self._bus is not None:
            raise RuntimeError(f"line follower of {self.robot} is already set up")
        self._bus = bus
        bus.subscribe(topics.proximity_floor(self.robot), FloorValues, self._on_floor)
        self._cmd = bus.publisher(topics.cmd_vel(self.robot), DriveCommand)

    def _on_floor(self, message: FloorValues) -> None:
        self._right.append(message.ticks[FRONT_RIGHT])
        self._left.append(message.ticks[FRONT_LEFT])

    def command(self, error: float) -> tuple[float, float]:
        """Advance the PID by one control tick on ``error`` and return ``(v_mps, omega_radps)``.

        Parameters
        ----------
        error : float
            FRONT_RIGHT - FRONT_LEFT, averaged raw ticks.

        Returns
        -------
        tuple of float
            Forward speed in m/s and turn rate in rad/s.
        """
        c = self.config
        self._sum += error
        derivative = 0.0 if self._previous is None else error - self._previous
        self._previous = error
        omega = c.omega_scale * (c.kp * error + c.ki * self._sum + c.kd * derivative)
        v = max(c.min_speed_mps, c.nominal_speed_mps - c.speed_slope * abs(omega))
        return v, omega

    def tick(self) -> None:
        """Publish one drive command from the averaged front floor readings."""
        if self._bus is None or self._cmd is None:
            raise RuntimeError(f"line follower of {self.robot} is not set up (call setup(bus))")
        if not self._right:
            return
        error = sum(self._right) / len(self._right) - sum(self._left) / len(self._left)
        self.last_error = error
        v, omega = self.command(error)
        message = DriveCommand(v, omega, self._bus.clock.now_s())
        self.last_command = message
        self._cmd.publish(message)
