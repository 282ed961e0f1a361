"""A short task for the environment tests: one robot hopping from Assembly 1 to Assembly 2."""

from __future__ import annotations

import pytest

from auranav.scenario.spec import Scenario, parse_scenario
from auranav.world.route_graph import RouteGraph, build_route_graph

SHORT_HOP = {
    "name": "short_hop",
    "world": "aal",
    "seed": 1,
    "time_limit_s": 60,
    "robots": [{"name": "amiro1", "station": "Assembly 1"}],
    "orders": [{"robot": "amiro1", "to": "Assembly 2"}],
}
"""About 23 s of simulated time at the default 0.1 m/s."""


@pytest.fixture(scope="session")
def short_hop() -> Scenario:
    return parse_scenario(SHORT_HOP, name="short_hop")


@pytest.fixture(scope="session")
def hop_graph(short_hop: Scenario) -> RouteGraph:
    """The route graph of the short hop's world, built once for every environment of the tests."""
    return build_route_graph(short_hop.world)
