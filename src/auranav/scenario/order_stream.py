"""Open-ended transport orders: a seeded stream at a stated rate, for long runs and soaks.

Orders arrive fleet-wide as a Poisson process of ``rate_per_hour`` (simulated time). Each goes
to the robot with the fewest open orders (ties drawn at random), to a station drawn at random
other than where that robot's last order ends. Unlike a scenario's fixed rounds
(:mod:`~auranav.scenario.order_generator`), the stream never ends: a rate below the line's
saturation keeps every robot's queue short; above it the queues grow, and
:meth:`OrderStream.backlog` shows it.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np

from auranav.bus.clock import Clock
from auranav.bus.executor import Executor, Job
from auranav.errors import InputError

TICK_HZ = 1.0
"""Rate at which the stream draws its arrivals."""


class OrderStream:
    """A seeded stream of orders (see the module docstring).

    Parameters
    ----------
    clock : Clock
        The run's clock (arrivals are drawn on its time).
    starts : mapping of str to str or None
        Robot -> the station it starts on (None: on the line).
    stations : sequence of str
        Target stations, at least two.
    add_order : callable
        ``add_order(robot, station)`` queues one order (e.g. :meth:`FleetRun.add_order`).
    open_orders : callable
        ``open_orders(robot)``: how many orders of that robot are queued or running.
    rate_per_hour : float
        Mean orders per simulated hour, fleet-wide, > 0.
    rng : numpy.random.Generator
        Draws arrivals, ties and stations.
    """

    def __init__(
        self,
        clock: Clock,
        starts: Mapping[str, str | None],
        stations: Sequence[str],
        add_order: Callable[[str, str], object],
        open_orders: Callable[[str], int],
        rate_per_hour: float,
        rng: np.random.Generator,
    ) -> None:
        if not starts:
            raise InputError("an order stream needs at least one robot")
        if len(set(stations)) < 2:
            raise InputError(f"an order stream needs at least 2 stations, got {list(stations)}")
        if type(rate_per_hour) not in (int, float) or not rate_per_hour > 0:
            raise InputError(f"order rate must be a number > 0 per hour, got {rate_per_hour!r}")
        self.clock = clock
        self.stations = tuple(dict.fromkeys(stations))
        self.add_order = add_order
        self.open_orders = open_orders
        self.rate_per_hour = float(rate_per_hour)
        self.rng = rng
        self._ends: dict[str, str | None] = dict(starts)
        self._last_s: float | None = None
        self.submitted = 0
        """Orders the stream has queued so far."""

    def tick(self) -> None:
        """Draw the arrivals since the last tick and queue each one."""
        now = self.clock.now_s()
        if self._last_s is None:
            self._last_s = now
            return
        elapsed = now - self._last_s
        self._last_s = now
        for _ in range(int(self.rng.poisson(self.rate_per_hour * elapsed / 3600.0))):
            self._dispatch()

    def _dispatch(self) -> None:
        robots = sorted(self._ends)
        load = np.array([self.open_orders(robot) for robot in robots])
        idle = np.flatnonzero(load == load.min())
        robot = robots[int(idle[self.rng.integers(idle.size)])]
        choices = [s for s in self.stations if s != self._ends[robot]]
        station = choices[int(self.rng.integers(len(choices)))]
        self.add_order(robot, station)
        self._ends[robot] = station
        self.submitted += 1

    def backlog(self) -> int:
        """Return the orders queued or running, fleet-wide."""
        return sum(self.open_orders(robot) for robot in self._ends)

    def add_to(self, executor: Executor) -> Job:
        """Schedule :meth:`tick` at :data:`TICK_HZ` on ``executor``.

        Parameters
        ----------
        executor : Executor
            The run's executor.

        Returns
        -------
        Job
        """
        return executor.add(self.tick, rate_hz=TICK_HZ, name="order-stream")
