"""The simulator node's stepper keeps simulated time with the clock after a stall."""

from __future__ import annotations

import pytest

from auranav.runtime.nodes import MAX_CATCH_UP_S, WallClockStepper

pytestmark = pytest.mark.timeout(10)


class _Clock:
    def __init__(self) -> None:
        self.t_s = 100.0

    def now_s(self) -> float:
        return self.t_s


class _Sim:
    steps = 0


class _Bus:
    def __init__(self) -> None:
        self.clock = _Clock()


class _Driver:
    """Just what the stepper reads: one step per tick, like SimDriver."""

    rate_hz = 100.0

    def __init__(self) -> None:
        self.bus = _Bus()
        self.sim = _Sim()
        self.started = False

    def tick(self) -> None:
        if not self.started:
            self.started = True
            return
        self.sim.steps += 1


def test_one_step_per_tick_on_time_and_catch_up_after_a_stall() -> None:
    driver = _Driver()
    stepper = WallClockStepper(driver)  # type: ignore[arg-type]
    stepper.tick()  # start at 100 s
    for k in range(1, 11):  # on time, with a little jitter either way
        driver.bus.clock.t_s = 100.0 + k * 0.01 + (0.003 if k % 2 else -0.003)
        stepper.tick()
    assert driver.sim.steps == 10 and stepper.caught_up_steps == 0
    driver.bus.clock.t_s = 100.0 + 0.10 + 0.30  # a 0.3 s stall: 30 steps due at once
    stepper.tick()
    assert driver.sim.steps == 40
    assert stepper.max_lag_s == pytest.approx(0.29)
    driver.bus.clock.t_s += 2.0  # a long stall: at most MAX_CATCH_UP_S per tick
    stepper.tick()
    assert driver.sim.steps == 40 + round(MAX_CATCH_UP_S * 100)
    for _ in range(3):
        stepper.tick()
    assert driver.sim.steps == 240  # caught up: simulated time is the clock's again
    driver.bus.clock.t_s += 0.004  # early tick: nothing due yet
    stepper.tick()
    assert driver.sim.steps == 240
