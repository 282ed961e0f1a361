"""Clocks: where the bus and its components get the time from.

Time is counted in integer nanoseconds (``now_ns``) so that rates on a common grid never drift
through float accumulation; ``now_s`` is the same instant in seconds for component code.

- :class:`SimClock` only moves when told (by the executor's ``run_until``): deterministic.
- :class:`WallClock` follows ``time.monotonic_ns`` (the only place in auranav that reads real
  time), optionally sped up by a factor, for the distributed real-time mode. Both start at 0.
"""

from __future__ import annotations

import time
from typing import Protocol, runtime_checkable

NS_PER_S = 1_000_000_000
"""Nanoseconds per second."""


def seconds_to_ns(t_s: float) -> int:
    """Return ``t_s`` seconds as the nearest integer nanosecond count.

    Parameters
    ----------
    t_s : float
        A time or duration in seconds.

    Returns
    -------
    int
        Nanoseconds.
    """
    return round(t_s * NS_PER_S)


@runtime_checkable
class Clock(Protocol):
    """What every clock offers: the current time."""

    def now_ns(self) -> int:
        """Return the current time in integer nanoseconds since the clock's start."""
        ...

    def now_s(self) -> float:
        """Return the current time in seconds since the clock's start."""
        ...


class SimClock:
    """A simulated clock: stands still until advanced; starts at ``start_s``.

    Parameters
    ----------
    start_s : float
        The initial time, in seconds (default 0).
    """

    def __init__(self, start_s: float = 0.0) -> None:
        if start_s < 0:
            raise ValueError(f"start_s must be >= 0, got {start_s!r}")
        self._now_ns = seconds_to_ns(start_s)

    def now_ns(self) -> int:
        """Return the current simulated time in nanoseconds.

        Returns
        -------
        int
            Nanoseconds since 0.
        """
        return self._now_ns

    def now_s(self) -> float:
        """Return the current simulated time in seconds.

        Returns
        -------
        float
            Seconds since 0.
        """
        return self._now_ns / NS_PER_S

    def advance_to_ns(self, t_ns: int) -> None:
        """Move the clock to ``t_ns`` (the executor does this; components never should).

        Parameters
        ----------
        t_ns : int
            The new time in nanoseconds, not earlier than now.

        Raises
        ------
        ValueError
            If ``t_ns`` lies in the past: simulated time never runs backwards.
        """
        if t_ns < self._now_ns:
            raise ValueError(
                f"a SimClock cannot go back in time: now {self._now_ns} ns, asked {t_ns} ns"
            )
        self._now_ns = int(t_ns)

    def __repr__(self) -> str:
        return f"SimClock(now_s={self.now_s()!r})"


class WallClock:
    """Real time from ``time.monotonic_ns``, starting at 0 when built, optionally sped up.

    Parameters
    ----------
    speed : float
        Clock seconds per real second (1 = real time, 10 = ten times faster).
    start_ns : int or None
        The ``time.monotonic_ns()`` reading that counts as clock time 0; default: now. Processes
        on one machine that are given the same ``start_ns`` (and ``speed``) show the same time,
        so their message stamps compare. Read it from :attr:`start_ns` to hand it on.
    """

    def __init__(self, speed: float = 1.0, *, start_ns: int | None = None) -> None:
        if not speed > 0:
            raise ValueError(f"speed must be > 0, got {speed!r}")
        self.speed = float(speed)
        self.start_ns = time.monotonic_ns() if start_ns is None else int(start_ns)
        self._start_real_ns = self.start_ns

    def now_ns(self) -> int:
        """Return the clock time in nanoseconds.

        Returns
        -------
        int
            Clock nanoseconds since construction (real nanoseconds times ``speed``).
        """
        real_ns = time.monotonic_ns() - self._start_real_ns
        return real_ns if self.speed == 1.0 else round(real_ns * self.speed)

    def now_s(self) -> float:
        """Return the clock time in seconds.

        Returns
        -------
        float
            Clock seconds since construction.
        """
        return self.now_ns() / NS_PER_S

    def real_seconds_until(self, t_ns: int) -> float:
        """Return how many real seconds remain until the clock shows ``t_ns`` (0 if passed).

        Parameters
        ----------
        t_ns : int
            A clock time in nanoseconds.

        Returns
        -------
        float
            Real seconds to wait, >= 0.
        """
        return max(0.0, (t_ns - self.now_ns()) / self.speed / NS_PER_S)

    def __repr__(self) -> str:
        return f"WallClock(speed={self.speed!r})"


@runtime_checkable
class RealTimeClock(Clock, Protocol):
    """A clock that runs by itself (the executor waits for it instead of advancing it)."""

    def real_seconds_until(self, t_ns: int) -> float:
        """Return the real seconds until the clock shows ``t_ns`` (0 if already passed)."""
        ...
