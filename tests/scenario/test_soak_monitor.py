"""The soak's invariant checks fire on what they check, and stay quiet otherwise."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import SimpleNamespace
from typing import Any

import numpy as np

from auranav.scenario.soak_monitor import EXCURSION_GRACE_S, SoakMonitor, resident_mb
from auranav.scenario.summary import OrderRecord
from auranav.sim.collisions import CollisionEvent
from auranav.world.leg_key import LegKey

LINE = np.array([[0.0, 0.0], [2.0, 0.0]])


def _key(band_m: float) -> str:
    return str(LegKey("0123456789abcdef", ("n1", "n2"), 0.0, 2.0, band_m))


@dataclass
class FakeClock:
    t: float = 0.0

    def now_s(self) -> float:
        return self.t


class FakeCache:
    """What SoakMonitor reads of a leg-field cache."""

    nbytes = 3 * 2**20
    loads = 5
    evictions = 2

    def __len__(self) -> int:
        return 2


@dataclass
class FakeRun:
    """What SoakMonitor reads of a FleetRun, settable by the test."""

    clock: FakeClock = field(default_factory=FakeClock)
    events: list[CollisionEvent] = field(default_factory=list)
    records: list[OrderRecord] = field(default_factory=list)
    poses: dict[str, tuple[float, float, float]] = field(default_factory=dict)
    key: str = ""

    def __post_init__(self) -> None:
        self.rig = SimpleNamespace(clock=self.clock, driver=SimpleNamespace(events=self.events))
        self.fields = FakeCache()
        self.sequencers: dict[str, Any] = {
            "amiro1": SimpleNamespace(busy=True, leg=SimpleNamespace(key=self.key))
        }

    def true_poses(self) -> dict[str, tuple[float, float, float]]:
        return self.poses

    def polyline(self, key: str) -> np.ndarray:
        assert key == self.key
        return LINE


def _monitor(band_m: float = 0.06, y_m: float = 0.0) -> tuple[FakeRun, SoakMonitor]:
    run = FakeRun(key=_key(band_m), poses={"amiro1": (1.0, y_m, 0.0)})
    run.records.append(OrderRecord("amiro1", "A", "B", status="running", start_s=0.0))
    return run, SoakMonitor(run, order_limit_s=100.0)  # type: ignore[arg-type]


def _tick(run: FakeRun, monitor: SoakMonitor, t: float) -> None:
    run.clock.t = t
    monitor.tick()


def test_a_robot_on_its_line_is_no_violation() -> None:
    run, monitor = _monitor()
    for t in range(5):
        _tick(run, monitor, float(t))
    assert monitor.violations == [] and monitor.excursions == 0 and monitor.checks == 5
    assert monitor.memory_mb and monitor.memory_mb[0][1] > 1.0
    assert [(c.time_s, c.legs, c.mb, c.loads, c.evictions) for c in monitor.leg_cache] == [
        (0.0, 2, 3.0, 5, 2)
    ]  # sampled with the memory (once a minute)


def test_an_excursion_without_a_failure_is_a_violation() -> None:
    run, monitor = _monitor(y_m=0.09)  # 90 mm off a 60 mm band
    for t in range(int(EXCURSION_GRACE_S) + 3):
        _tick(run, monitor, float(t))
    assert [v.kind for v in monitor.violations] == ["band"]
    assert "90 mm" in monitor.violations[0].detail and "band 60 mm" in monitor.violations[0].detail


def test_an_excursion_back_into_the_band_without_a_failure_is_a_violation() -> None:
    run, monitor = _monitor(y_m=0.09)
    _tick(run, monitor, 0.0)
    run.poses["amiro1"] = (1.2, 0.0, 0.0)
    _tick(run, monitor, 1.0)
    assert [v.kind for v in monitor.violations] == ["band"]


def test_an_excursion_whose_order_fails_is_excused() -> None:
    run, monitor = _monitor(y_m=0.09)
    _tick(run, monitor, 0.0)
    run.records[0].status = "failed"
    run.sequencers["amiro1"].busy = False  # the plan ended with the order
    _tick(run, monitor, 1.0)
    _tick(run, monitor, 2.0)
    assert monitor.violations == [] and monitor.excursions == 1


def test_every_collision_is_a_violation_once() -> None:
    run, monitor = _monitor()
    run.events.append(CollisionEvent(0.5, "robot", ("amiro1", "amiro2"), "amiro2", 1.0, 0.0))
    _tick(run, monitor, 1.0)
    _tick(run, monitor, 2.0)
    assert [v.kind for v in monitor.violations] == ["collision"]
    assert "amiro1 and amiro2" in monitor.violations[0].detail


def test_an_order_past_its_limit_is_a_violation_once() -> None:
    run, monitor = _monitor()
    for t in (50.0, 104.0, 106.0, 200.0):
        _tick(run, monitor, t)
    assert [(v.kind, v.time_s) for v in monitor.violations] == [("order", 106.0)]


def test_resident_memory_is_plausible() -> None:
    mb = resident_mb()
    assert math.isfinite(mb) and 10.0 < mb < 24 * 1024
