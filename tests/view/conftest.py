"""Fixtures of the live-view tests: a viewed in-process run on a free loopback port."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from auranav.scenario.runner import FleetRun
from auranav.scenario.spec import parse_scenario
from auranav.view.fleet_feed import InProcessFeed
from auranav.view.live_view import LiveView
from auranav.view.server import ViewServer

LOOP_Y_M = 1.9647

SCENARIO = {
    "world": "aal",
    "seed": 6,
    "time_limit_s": 900,
    "robots": [
        {"name": "amiro1", "x_m": 2.60, "y_m": LOOP_Y_M, "heading_deg": 0},
        {"name": "amiro2", "x_m": 1.70, "y_m": LOOP_Y_M, "heading_deg": 0},
    ],
    # amiro1 drives a long way (it moves between screenshots); amiro2 waits for the page
    "orders": [{"robot": "amiro1", "to": "Assembly 1"}],
}


def _viewed(*, paused: bool) -> Iterator[LiveView]:
    fleet = FleetRun(parse_scenario(SCENARIO, name="viewed"))
    feed = InProcessFeed(fleet, speed=4.0, paused=paused)
    view = LiveView(feed, ViewServer(feed, port=0))
    view.start()
    try:
        yield view
    finally:
        view.stop()


@pytest.fixture
def live_view() -> Iterator[LiveView]:
    yield from _viewed(paused=False)


@pytest.fixture
def paused_view() -> Iterator[LiveView]:
    """The viewed run, started paused: a test resumes it once its browser watches.

    A run that starts with the fixture races the browser's start (14 s of wall time in a CI run,
    56 s simulated at 4x): on an idle machine amiro1's order (42 s simulated) had ended before the
    page could see it running.
    """
    yield from _viewed(paused=True)
