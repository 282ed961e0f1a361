"""Invariants of a long run, checked every simulated second, and the process's memory over it.

:class:`SoakMonitor` watches a :class:`~auranav.scenario.runner.FleetRun` while it runs and
records a :class:`Violation` whenever one of these stops holding:

- **no collision**: every contact the simulator reports is one;
- **every order ends**: an order running longer than its time limit plus
  :data:`END_GRACE_S` (the mission planner must have failed it by then);
- **no robot outside its band without a failure**: a robot driving a leg farther from the
  leg's centre line than the leg's band half-width must see its order fail within
  :data:`EXCURSION_GRACE_S`; an excursion that ends without a failure, or outlasts the grace
  with none, is a violation.

It also samples the process's resident memory (``/proc/self/statm``) every
``memory_period_s`` simulated seconds, so a caller can compare the memory after a warm-up with
the memory at the end, and beside it the run's leg-field cache (legs resident, their MiB, legs
read or computed and evicted so far: the cache is bounded, so a long run's legs must level off).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from auranav.bus.executor import Executor, Job
from auranav.fields.polyline import project
from auranav.world.leg_key import LegKey

if TYPE_CHECKING:
    from auranav.scenario.runner import FleetRun
    from auranav.scenario.summary import OrderRecord

CHECK_HZ = 1.0
"""Rate of the invariant checks, per simulated second."""
END_GRACE_S = 5.0
"""Seconds past its time limit an order may still run (the planner checks at 10 Hz)."""
EXCURSION_GRACE_S = 10.0
"""Seconds within which a robot outside its band must see its order fail."""


def resident_mb() -> float:
    """Return this process's resident memory, MiB (Linux ``/proc/self/statm``)."""
    with open("/proc/self/statm", encoding="ascii") as statm:
        pages = int(statm.read().split()[1])
    return pages * os.sysconf("SC_PAGE_SIZE") / 2**20


@dataclass(frozen=True)
class Violation:
    """One broken invariant.

    Parameters
    ----------
    time_s : float
        Simulated time it was seen, seconds.
    kind : {"collision", "order", "band"}
        Which invariant.
    robot : str
        The robot (the first one for a collision).
    detail : str
        What happened, one line.
    """

    time_s: float
    kind: str
    robot: str
    detail: str


@dataclass(frozen=True)
class LegCacheSample:
    """The run's leg-field cache at one memory sample.

    Parameters
    ----------
    time_s : float
        Simulated time, seconds.
    legs : int
        Legs resident (recent or in use).
    mb : float
        Their fields' memory, MiB.
    loads : int
        Legs read from disk or computed so far.
    evictions : int
        Legs evicted from the recent ones so far.
    """

    time_s: float
    legs: int
    mb: float
    loads: int
    evictions: int


@dataclass
class _Excursion:
    since_s: float
    record: OrderRecord | None
    worst_m: float
    band_m: float


@dataclass
class SoakMonitor:
    """Check a fleet run's invariants every simulated second (see the module docstring).

    Parameters
    ----------
    run : FleetRun
        The run (the monitor reads its simulator, sequencers and order records).
    order_limit_s : float
        Each order's time limit, seconds.
    memory_period_s : float
        Simulated seconds between two memory samples.
    """

    run: FleetRun
    order_limit_s: float
    memory_period_s: float = 60.0
    violations: list[Violation] = field(default_factory=list)
    memory_mb: list[tuple[float, float]] = field(default_factory=list)
    """``(simulated time, resident MiB)`` samples."""
    leg_cache: list[LegCacheSample] = field(default_factory=list)
    """The run's leg-field cache at each memory sample."""
    checks: int = 0
    """Invariant checks done (one per simulated second)."""
    excursions: int = 0
    """Times a robot left its band (excused by a failure or not)."""
    _collisions_seen: int = 0
    _late: set[int] = field(default_factory=set)
    _outside: dict[str, _Excursion] = field(default_factory=dict)
    _next_memory_s: float = 0.0

    def add_to(self, executor: Executor) -> Job:
        """Schedule :meth:`tick` at :data:`CHECK_HZ` on ``executor``."""
        return executor.add(self.tick, rate_hz=CHECK_HZ, name="soak-monitor")

    def tick(self) -> None:
        """Check every invariant once, and sample the memory when it is due."""
        now = self.run.rig.clock.now_s()
        self.checks += 1
        self._check_collisions(now)
        self._check_orders(now)
        self._check_bands(now)
        if now >= self._next_memory_s:
            self.memory_mb.append((now, resident_mb()))
            cache = self.run.fields
            self.leg_cache.append(
                LegCacheSample(now, len(cache), cache.nbytes / 2**20, cache.loads, cache.evictions)
            )
            self._next_memory_s = now + self.memory_period_s

    def _violate(self, now: float, kind: str, robot: str, detail: str) -> None:
        self.violations.append(Violation(now, kind, robot, detail))

    def _check_collisions(self, now: float) -> None:
        events = self.run.rig.driver.events
        for event in events[self._collisions_seen :]:
            self._violate(
                event.time_s,
                "collision",
                event.robots[0],
                f"{event.kind} contact of {' and '.join(event.robots)} with {event.other} "
                f"at ({event.x_m:.3f}, {event.y_m:.3f}) m",
            )
        self._collisions_seen = len(events)

    def _check_orders(self, now: float) -> None:
        for index, record in enumerate(self.run.records):
            if record.status != "running" or index in self._late or math.isnan(record.start_s):
                continue
            age_s = now - record.start_s
            if age_s > self.order_limit_s + END_GRACE_S:
                self._late.add(index)
                self._violate(
                    now,
                    "order",
                    record.robot,
                    f"order to {record.to} still running {age_s:.0f} s after its start "
                    f"(time limit {self.order_limit_s:g} s)",
                )

    def _running_record(self, robot: str) -> OrderRecord | None:
        for record in reversed(self.run.records):
            if record.robot == robot and record.status == "running":
                return record
        return None

    def _check_bands(self, now: float) -> None:
        poses = self.run.true_poses()
        if poses is None:
            return
        for robot, sequencer in self.run.sequencers.items():
            leg = sequencer.leg
            outside = None
            if sequencer.busy and leg is not None:
                x, y, _ = poses[robot]
                distance_m, _, _ = project(self.run.polyline(leg.key), (x, y))
                band_m = LegKey.parse(leg.key).band_m
                if distance_m > band_m:
                    outside = (distance_m, band_m)
            self._follow_excursion(now, robot, outside)

    def _follow_excursion(
        self, now: float, robot: str, outside: tuple[float, float] | None
    ) -> None:
        excursion = self._outside.get(robot)
        if outside is not None and excursion is None:
            self.excursions += 1
            excursion = _Excursion(now, self._running_record(robot), *outside)
            self._outside[robot] = excursion
        elif outside is not None and excursion is not None:
            excursion.worst_m = max(excursion.worst_m, outside[0])
        if excursion is None:
            return
        failed = excursion.record is not None and excursion.record.status == "failed"
        if failed:
            del self._outside[robot]  # excused: its order failed
        elif outside is None or now - excursion.since_s > EXCURSION_GRACE_S:
            del self._outside[robot]
            self._violate(
                now,
                "band",
                robot,
                f"{excursion.worst_m * 1000:.0f} mm from its leg's centre line (band "
                f"{excursion.band_m * 1000:.0f} mm) from {excursion.since_s:.0f} s "
                "without a failed order",
            )
