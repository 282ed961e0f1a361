"""Fixtures of the bus tests: two buses on one codec-checked transport, like two processes."""

from __future__ import annotations

import pytest
from bus_testing import TEST_TYPES, TwoNodes

from auranav.bus.bus import Bus
from auranav.bus.clock import SimClock
from auranav.bus.codec import Codec
from auranav.bus.executor import Executor
from auranav.bus.inprocess import InProcessTransport
from auranav.bus.registry import bus_registry


@pytest.fixture
def nodes() -> TwoNodes:
    """A server bus and a client bus sharing only a JSON-checked transport and a SimClock."""
    transport = InProcessTransport(Codec(bus_registry().extended(*TEST_TYPES)))
    clock = SimClock()
    server = Bus(transport, clock, node="server")
    client = Bus(transport, clock, node="client")
    return TwoNodes(clock, server, client, Executor(client, extra_buses=(server,)))
