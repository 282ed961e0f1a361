"""The executor: runs every component at its own rate on the bus's clock.

Sketch::

    executor = Executor(bus)
    executor.add(move_robot, rate_hz=25)          # an object with tick(), or a callable
    executor.add(sim_driver.step, rate_hz=100, phase_s=0.0)
    executor.run_until(60.0)                      # SimClock: as fast as the CPU allows

Tick times lie on an exact integer-nanosecond grid anchored at clock time 0:
``t_k = phase + floor(k * 1e9 / rate_hz)`` (the rate is taken as an exact fraction), so 100 Hz and
25 Hz jobs never drift apart however long the run, and two jobs of one rate always tick at the
same instants. One step at time ``t``: the clock moves to ``t``; pending messages are delivered and
timers due by ``t`` fire (:meth:`Bus.spin_once`); every job due at ``t`` ticks, in the order the
jobs were added; messages published by those ticks are delivered (the clock still at ``t``).

With a :class:`~auranav.bus.clock.SimClock` the executor advances the clock from event to event
(job ticks and bus timers). With a :class:`~auranav.bus.clock.WallClock` it waits (in the
transport's ``wait``, woken by arriving messages) until the next due time: no busy loop. A job
that falls behind real time skips the ticks it missed (counted in ``Job.missed``), never bursts.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Callable
from fractions import Fraction
from typing import Protocol, runtime_checkable

from auranav.bus.bus import Bus
from auranav.bus.clock import NS_PER_S, RealTimeClock, SimClock, seconds_to_ns

MAX_WAIT_S = 1.0
"""Longest single wait in real seconds while spinning with nothing due (re-checks ``stop``)."""


@runtime_checkable
class Tickable(Protocol):
    """A component the executor can run: ``tick()`` does one step and never blocks."""

    def tick(self) -> None:
        """Do one step."""
        ...


class Job:
    """One component on the executor's schedule (made by :meth:`Executor.add`).

    Parameters
    ----------
    name : str
        For messages and logs.
    step : callable
        Called once per tick.
    rate_hz : Fraction
        Exact rate in Hz.
    phase_ns : int
        Offset of the tick grid from clock time 0, in nanoseconds (0 <= phase < period).
    order : int
        Position in the tick order among jobs due at the same instant.
    """

    __slots__ = (
        "name",
        "step",
        "rate_hz",
        "phase_ns",
        "order",
        "_num",
        "_den_ns",
        "index",
        "ticks",
        "missed",
        "active",
    )

    def __init__(
        self, name: str, step: Callable[[], object], rate_hz: Fraction, phase_ns: int, order: int
    ) -> None:
        self.name = name
        self.step = step
        self.rate_hz = rate_hz
        self.phase_ns = phase_ns
        # the exact rate as integers: tick k at phase + floor(k * _den_ns / _num)
        self._num = rate_hz.numerator
        self._den_ns = NS_PER_S * rate_hz.denominator
        self.order = order
        self.index = 0
        """Grid index of the next tick."""
        self.ticks = 0
        """Ticks run so far."""
        self.missed = 0
        """Ticks skipped because the executor fell behind real time."""
        self.active = True

    def time_ns(self, index: int) -> int:
        """Return the clock time of grid tick ``index``, in nanoseconds.

        Parameters
        ----------
        index : int
            Grid index (tick ``k`` of the grid anchored at 0).

        Returns
        -------
        int
            ``phase + floor(index * 1e9 / rate)``.
        """
        return self.phase_ns + (index * self._den_ns) // self._num

    def first_index_at_or_after(self, t_ns: int) -> int:
        """Return the smallest grid index whose tick time is >= ``t_ns``.

        Parameters
        ----------
        t_ns : int
            A clock time in nanoseconds.

        Returns
        -------
        int
            The grid index.
        """
        span = t_ns - self.phase_ns
        if span <= 0:
            return 0
        # smallest k with floor(k * N / r) >= span  <=>  k * N * den >= span * num
        return -((-span * self._num) // self._den_ns)

    @property
    def next_ns(self) -> int:
        """Clock time of the next tick, in nanoseconds."""
        return self.time_ns(self.index)

    def __repr__(self) -> str:
        return f"Job({self.name!r}, rate_hz={float(self.rate_hz):g}, ticks={self.ticks})"


class Executor:
    """Runs jobs at their rates on the clock of ``bus`` and delivers the bus's messages.

    Parameters
    ----------
    bus : Bus
        The bus whose clock, messages and timers drive the run. Several buses on one
        transport (simulated processes) each get their own executor, or share one through
        ``extra_buses``.
    extra_buses : tuple of Bus
        Further buses (same clock) whose messages and timers this executor also processes.
    """

    def __init__(self, bus: Bus, extra_buses: tuple[Bus, ...] = ()) -> None:
        self.bus = bus
        self._buses = (bus, *extra_buses)
        for other in extra_buses:
            if other.clock is not bus.clock:
                raise ValueError(f"bus {other.node!r} runs on another clock than bus {bus.node!r}")
        self._heap: list[tuple[int, int, Job]] = []
        self._order = 0
        self._stop = False

    @property
    def clock(self) -> SimClock | RealTimeClock:
        """The clock of the bus."""
        clock = self.bus.clock
        if isinstance(clock, SimClock | RealTimeClock):
            return clock
        raise TypeError(f"the executor needs a SimClock or a real-time clock, got {clock!r}")

    # --- schedule -------------------------------------------------------------------------------

    def add(
        self,
        target: Tickable | Callable[[], object],
        rate_hz: float,
        phase_s: float = 0.0,
        *,
        name: str | None = None,
    ) -> Job:
        """Run ``target`` at ``rate_hz`` from the next grid tick on.

        Parameters
        ----------
        target : Tickable or callable
            An object with ``tick()``, or a function without arguments.
        rate_hz : float
            Ticks per second of the clock, > 0 (taken as the nearest fraction with a
            denominator up to 1e6, so ``rate_hz=1/3`` is exactly a third).
        phase_s : float
            Offset of the tick grid from time 0, in seconds, 0 <= phase_s < 1/rate_hz.
        name : str or None
            Name for messages; default the target's name.

        Returns
        -------
        Job
            Its ``ticks`` counts the runs; :meth:`remove` takes it off the schedule.
        """
        step: Callable[[], object]
        if isinstance(target, Tickable):
            step = target.tick
        elif callable(target):
            step = target
        else:
            raise TypeError(f"a job needs an object with tick() or a callable, got {target!r}")
        if not (math.isfinite(rate_hz) and rate_hz > 0):
            raise ValueError(f"rate_hz must be finite and > 0, got {rate_hz!r}")
        rate = Fraction(rate_hz).limit_denominator(1_000_000)
        period_s = 1 / float(rate)
        if not 0 <= phase_s < period_s:
            raise ValueError(
                f"phase_s must be in [0, {period_s:g}) for {rate_hz:g} Hz, got {phase_s!r}"
            )
        label = name or getattr(target, "__qualname__", None) or type(target).__name__
        self._order += 1
        job = Job(label, step, rate, seconds_to_ns(phase_s), self._order)
        job.index = job.first_index_at_or_after(self.bus.clock.now_ns())
        heapq.heappush(self._heap, (job.next_ns, job.order, job))
        return job

    def remove(self, job: Job) -> None:
        """Take ``job`` off the schedule (harmless if already removed).

        Parameters
        ----------
        job : Job
            A job from :meth:`add`.
        """
        job.active = False

    @property
    def jobs(self) -> tuple[Job, ...]:
        """The scheduled jobs, in tick order."""
        return tuple(j for _, _, j in sorted(self._heap) if j.active)

    def next_event_ns(self) -> int | None:
        """Return the clock time of the next job tick or bus timer (``None`` if neither).

        Returns
        -------
        int or None
            Nanoseconds.
        """
        while self._heap and not self._heap[0][2].active:
            heapq.heappop(self._heap)
        candidates = [t for b in self._buses if (t := b.next_timer_ns()) is not None]
        if self._heap:
            candidates.append(self._heap[0][0])
        return min(candidates) if candidates else None

    # --- running --------------------------------------------------------------------------------

    def run_until(self, t_s: float) -> None:
        """Run every tick and timer due up to and including clock time ``t_s``.

        With a SimClock the clock ends exactly at ``t_s``; with a wall clock this waits until
        the clock shows ``t_s``.

        Parameters
        ----------
        t_s : float
            Clock time in seconds, not before now.
        """
        end_ns = seconds_to_ns(t_s)
        if end_ns < self.bus.clock.now_ns():
            raise ValueError(
                f"cannot run until {t_s} s: the clock is at {self.bus.clock.now_s()} s"
            )
        self._run(end_ns, None)

    def run_for(self, duration_s: float) -> None:
        """Run for ``duration_s`` seconds of the clock from now (see :meth:`run_until`).

        Parameters
        ----------
        duration_s : float
            Seconds, >= 0.
        """
        self.run_until(self.bus.clock.now_s() + duration_s)

    def run_until_done(self, done: Callable[[], bool], *, timeout_s: float) -> bool:
        """Run until ``done()`` is true (checked after every step) or ``timeout_s`` passed.

        Parameters
        ----------
        done : callable
            E.g. ``future.done`` or ``goal_handle.done``.
        timeout_s : float
            Longest run in seconds of the clock.

        Returns
        -------
        bool
            Whether ``done()`` became true.
        """
        end_ns = self.bus.clock.now_ns() + seconds_to_ns(timeout_s)
        self._run(end_ns, done)
        return done()

    def spin(self) -> None:
        """Run until :meth:`stop` is called (with a SimClock: or until nothing is scheduled)."""
        self._run(None, None)

    def stop(self) -> None:
        """Make a running :meth:`spin` or ``run_*`` return after the current step.

        Safe from another thread or a signal handler. A stop requested before the run starts
        is kept: that run returns at once (the request is used up when a run returns).
        """
        self._stop = True
        self.bus.transport.wake()

    def _run(self, end_ns: int | None, done: Callable[[], bool] | None) -> None:
        try:
            if self._stop:
                return
            self._spin_buses()
            if done is not None and done():
                return
            clock = self.clock
            if isinstance(clock, SimClock):
                self._run_simulated(clock, end_ns, done)
            else:
                self._run_real_time(clock, end_ns, done)
        finally:
            self._stop = False

    def _run_simulated(
        self, clock: SimClock, end_ns: int | None, done: Callable[[], bool] | None
    ) -> None:
        while not self._stop:
            next_ns = self.next_event_ns()
            if next_ns is None or (end_ns is not None and next_ns > end_ns):
                break
            clock.advance_to_ns(max(next_ns, clock.now_ns()))
            self._step()
            if done is not None and done():
                return
        if end_ns is not None and not self._stop:
            clock.advance_to_ns(end_ns)
            self._spin_buses()

    def _run_real_time(
        self, clock: RealTimeClock, end_ns: int | None, done: Callable[[], bool] | None
    ) -> None:
        while not self._stop:
            self._step()
            if done is not None and done():
                return
            now_ns = clock.now_ns()
            if end_ns is not None and now_ns >= end_ns:
                return
            next_ns = self.next_event_ns()
            if end_ns is not None:
                next_ns = end_ns if next_ns is None else min(next_ns, end_ns)
            wait_s = (
                MAX_WAIT_S
                if next_ns is None
                else min(MAX_WAIT_S, clock.real_seconds_until(next_ns))
            )
            if wait_s > 0:
                self.bus.transport.wait(wait_s)

    def _step(self) -> None:
        """Deliver, fire timers, tick every job due by now, deliver again."""
        self._spin_buses()
        now_ns = self.bus.clock.now_ns()
        heap = self._heap
        pop, push = heapq.heappop, heapq.heappush
        while heap and heap[0][0] <= now_ns:
            _, _, job = pop(heap)
            if not job.active:
                continue
            job.step()
            job.ticks += 1
            # the next grid tick is usually the one after this (none missed): check it first
            following = job.index + 1
            next_ns = job.phase_ns + (following * job._den_ns) // job._num
            if next_ns <= now_ns:  # fell behind (real time): skip to the first tick after now
                following = job.first_index_at_or_after(now_ns + 1)
                job.missed += following - job.index - 1
                next_ns = job.time_ns(following)
            job.index = following
            if job.active:
                push(heap, (next_ns, job.order, job))
        self._spin_buses()

    def _spin_buses(self) -> None:
        for bus in self._buses:
            bus.spin_once()
