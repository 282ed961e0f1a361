"""Shared fixtures of the world tests: the built-in AAL and its route graph, built once."""

from __future__ import annotations

import pytest

from auranav.world.route_graph import RouteGraph, build_route_graph
from auranav.world.world import World, load_world


@pytest.fixture(scope="session")
def aal_world() -> World:
    return load_world("aal")


@pytest.fixture(scope="session")
def aal_graph(aal_world: World) -> RouteGraph:
    return build_route_graph(aal_world)
