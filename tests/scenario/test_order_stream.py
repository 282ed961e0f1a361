"""The open-ended order stream: its rate, its dispatch to the least loaded robot, its errors."""

from __future__ import annotations

import numpy as np
import pytest

from auranav.bus.clock import SimClock
from auranav.errors import InputError
from auranav.scenario.order_stream import OrderStream


def _stream(
    rate: float, open_counts: dict[str, int], seed: int = 3
) -> tuple[SimClock, OrderStream, list[tuple[str, str]]]:
    clock = SimClock()
    added: list[tuple[str, str]] = []
    stream = OrderStream(
        clock,
        {robot: "Stock 1" for robot in open_counts},
        ["Stock 1", "Assembly 1", "Assembly 2"],
        lambda robot, station: added.append((robot, station)),
        lambda robot: open_counts[robot],
        rate,
        np.random.default_rng(seed),
    )
    return clock, stream, added


def _run(clock: SimClock, stream: OrderStream, seconds: int) -> None:
    for _ in range(seconds + 1):
        stream.tick()
        clock.advance_to_ns(clock.now_ns() + 1_000_000_000)


def test_arrivals_follow_the_rate() -> None:
    clock, stream, added = _stream(360.0, {"amiro1": 0, "amiro2": 0})
    _run(clock, stream, 3600)
    # Poisson with mean 360: 5 standard deviations either side
    assert 265 <= len(added) <= 455 and stream.submitted == len(added)


def test_orders_go_to_the_least_loaded_robot_and_never_to_where_it_ends() -> None:
    counts = {"amiro1": 2, "amiro2": 0, "amiro3": 1}
    clock, stream, added = _stream(3600.0, counts)
    _run(clock, stream, 30)
    assert added and {robot for robot, _ in added} == {"amiro2"}
    ends = "Stock 1"
    for _, station in added:
        assert station != ends
        ends = station
    assert stream.backlog() == 3


def test_same_seed_same_stream() -> None:
    first = _stream(600.0, {"amiro1": 0, "amiro2": 0}, seed=9)
    second = _stream(600.0, {"amiro1": 0, "amiro2": 0}, seed=9)
    for clock, stream, _ in (first, second):
        _run(clock, stream, 600)
    assert first[2] == second[2] and first[2]


@pytest.mark.parametrize("rate", [0.0, -1.0, True, "10"])
def test_a_bad_rate_is_refused(rate: object) -> None:
    with pytest.raises(InputError, match="order rate must be a number > 0 per hour"):
        _stream(rate, {"amiro1": 0})  # type: ignore[arg-type]


def test_one_station_is_refused() -> None:
    with pytest.raises(InputError, match="at least 2 stations"):
        OrderStream(SimClock(), {"a": None}, ["X", "X"], print, len, 1.0, np.random.default_rng())
