from __future__ import annotations

import pytest

from auranav.bus import topics
from auranav.bus.bus import Bus
from auranav.bus.clock import SimClock, WallClock
from auranav.bus.executor import Executor
from auranav.bus.messages import DriveCommand


class Counter:
    def __init__(self, clock: SimClock, log: list[tuple[int, str]], name: str) -> None:
        self.clock = clock
        self.log = log
        self.name = name
        self.times_ns: list[int] = []

    def tick(self) -> None:
        self.times_ns.append(self.clock.now_ns())
        self.log.append((self.clock.now_ns(), self.name))


def test_rates_over_one_second_exact_counts_and_times() -> None:
    clock = SimClock()
    executor = Executor(Bus(clock=clock))
    log: list[tuple[int, str]] = []
    fast = Counter(clock, log, "fast")
    slow = Counter(clock, log, "slow")
    executor.add(slow, rate_hz=25)
    executor.add(fast, rate_hz=100)
    executor.run_until(1.0)
    assert fast.times_ns == [k * 10_000_000 for k in range(101)]
    assert slow.times_ns == [k * 40_000_000 for k in range(26)]
    assert clock.now_ns() == 1_000_000_000
    # at shared instants the job added first ticks first
    assert log[:3] == [(0, "slow"), (0, "fast"), (10_000_000, "fast")]
    # continuing picks up where it stopped: no double tick at 1 s
    executor.run_until(2.0)
    assert len(fast.times_ns) == 201
    assert fast.times_ns[101] == 1_010_000_000


def test_no_drift_for_rates_without_exact_float_period() -> None:
    clock = SimClock()
    executor = Executor(Bus(clock=clock))
    log: list[tuple[int, str]] = []
    fix = Counter(clock, log, "fix")
    job = executor.add(fix, rate_hz=15)
    executor.run_until(100.0)
    assert job.ticks == 1501
    assert fix.times_ns[15] == 1_000_000_000
    assert fix.times_ns[-1] == 100_000_000_000
    assert fix.times_ns[1] == 66_666_666


def test_phase_and_late_add() -> None:
    clock = SimClock()
    executor = Executor(Bus(clock=clock))
    log: list[tuple[int, str]] = []
    a = Counter(clock, log, "a")
    executor.add(a, rate_hz=10, phase_s=0.005)
    executor.run_until(0.3)
    assert a.times_ns == [5_000_000, 105_000_000, 205_000_000]
    b = Counter(clock, log, "b")
    executor.add(b, rate_hz=10)  # added at 0.3 s: first tick on the grid at 0.3 s
    executor.run_until(0.45)
    assert b.times_ns == [300_000_000, 400_000_000]
    with pytest.raises(ValueError, match="phase_s must be in"):
        executor.add(b, rate_hz=10, phase_s=0.1)
    with pytest.raises(ValueError, match="rate_hz must be finite and > 0"):
        executor.add(b, rate_hz=0)


def test_messages_published_in_a_tick_are_delivered_at_that_instant() -> None:
    clock = SimClock()
    bus = Bus(clock=clock)
    executor = Executor(bus)
    pub = bus.publisher(topics.cmd_vel("r"), DriveCommand)
    received_ns: list[int] = []
    bus.subscribe(topics.cmd_vel("r"), DriveCommand, lambda m: received_ns.append(clock.now_ns()))
    executor.add(lambda: pub.publish(DriveCommand(0.1, 0.0, clock.now_s())), rate_hz=50)
    executor.run_until(0.1)
    assert received_ns == [k * 20_000_000 for k in range(6)]


def test_remove_and_run_until_done() -> None:
    clock = SimClock()
    bus = Bus(clock=clock)
    executor = Executor(bus)
    count = [0]

    def step() -> None:
        count[0] += 1

    job = executor.add(step, rate_hz=100)
    assert executor.run_until_done(lambda: count[0] >= 7, timeout_s=1.0)
    assert clock.now_ns() == 60_000_000
    executor.remove(job)
    executor.run_until(1.0)
    assert count[0] == 7
    assert not executor.run_until_done(lambda: False, timeout_s=0.5)
    assert clock.now_s() == 1.5


def test_two_runs_identical() -> None:
    def run() -> list[tuple[int, str]]:
        clock = SimClock()
        executor = Executor(Bus(clock=clock))
        log: list[tuple[int, str]] = []
        for name, rate in [("a", 100), ("b", 15), ("c", 25), ("d", 100)]:
            executor.add(Counter(clock, log, name), rate_hz=rate)
        executor.run_until(2.0)
        return log

    assert run() == run()


def test_wall_clock_spin_sleeps_until_due() -> None:
    clock = WallClock(speed=20.0)  # 20x real time: 1 clock second in 50 ms
    bus = Bus(clock=clock)
    executor = Executor(bus)
    ticks: list[int] = []
    job = executor.add(lambda: ticks.append(clock.now_ns()), rate_hz=10)
    first = job.index  # 0, or 1 if the clock passed 0 before add()
    executor.run_until(1.0)
    end_ns = clock.now_ns()
    assert end_ns >= 1_000_000_000
    # grid ticks up to 0.9 s all passed: each ran or was counted as missed; none was counted
    # beyond the clock's own reading (a loaded machine may stop the clock well past 1.0 s)
    assert len(ticks) >= 1
    accounted = first + job.ticks + job.missed
    assert 10 <= accounted <= end_ns // 100_000_000 + 1, (first, job.ticks, job.missed, end_ns)
    # every tick ran at or after its grid time, never early
    assert all(t >= k * 100_000_000 for k, t in enumerate(ticks))


def test_wall_clocks_with_one_start_agree() -> None:
    first = WallClock()
    second = WallClock(start_ns=first.start_ns)
    a = first.now_ns()
    b = second.now_ns()
    c = first.now_ns()
    assert a <= b <= c


def test_stop_from_another_thread_ends_spin() -> None:
    import threading

    bus = Bus(clock=WallClock())
    executor = Executor(bus)
    ticks = [0]
    executor.add(lambda: ticks.__setitem__(0, ticks[0] + 1), rate_hz=1000)
    stopper = threading.Timer(0.05, executor.stop)
    stopper.start()
    executor.spin()  # returns once stopped; the test would time out otherwise
    stopper.join()
    assert ticks[0] >= 1
    assert bus.clock.now_s() >= 0.05


def test_executor_refuses_a_foreign_clock() -> None:
    class Frozen:
        def now_ns(self) -> int:
            return 0

        def now_s(self) -> float:
            return 0.0

    executor = Executor(Bus(clock=Frozen()))
    with pytest.raises(TypeError, match="needs a SimClock or a real-time clock"):
        executor.run_until(1.0)


def test_a_stop_before_the_run_is_kept_and_used_up() -> None:
    from auranav.bus import Bus, Executor

    bus = Bus()
    executor = Executor(bus)
    ticks: list[int] = []
    executor.add(lambda: ticks.append(1), 100.0)
    executor.stop()
    executor.run_until(1.0)
    assert ticks == []
    executor.run_until(0.5)
    assert len(ticks) == 51
