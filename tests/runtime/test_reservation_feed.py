"""The traffic manager's reservations reach a distributed fleet's viewer over zenoh (issue 14).

The planner side (a hub transport, a traffic manager with a granted spur, the reservations job)
and a :class:`~auranav.runtime.remote_fleet.RemoteFleet` (what ``auranav view`` and
``auranav record`` use) run in this process over a real zenoh session on a free loopback port.
The message is typed (``planning.TrafficReservations``), encoded by the codec as JSON.
"""

from __future__ import annotations

import json
import time

import pytest
from fleet_harness import SCENARIO

from auranav.bus.bus import Bus
from auranav.bus.clock import WallClock
from auranav.bus.codec import Codec
from auranav.bus.executor import Executor
from auranav.bus.zenoh_config import ZenohSettings, free_loopback_endpoint
from auranav.bus.zenoh_transport import ZenohTransport
from auranav.planning.config import TrafficConfig
from auranav.planning.messages import (
    PermitKind,
    PermitRequest,
    Reservation,
    TrafficReservations,
)
from auranav.planning.reservation_feed import held_places, publish_reservations
from auranav.planning.traffic_manager import TrafficManager
from auranav.planning.traffic_map import traffic_map_from_graph
from auranav.runtime.registry import runtime_registry
from auranav.runtime.remote_fleet import RemoteFleet
from auranav.scenario.spec import load_scenario
from auranav.world.route_graph import build_route_graph

pytestmark = pytest.mark.timeout(300)

STOCK_1_DESCENT = 1001
STOCK_2_DESCENT = 2001


def test_issue_14_reservations_reach_a_remote_viewer_over_zenoh() -> None:
    scenario = load_scenario(str(SCENARIO))
    codec = Codec(runtime_registry())
    hub = free_loopback_endpoint()
    transport = ZenohTransport.open(ZenohSettings(hub=hub, role="hub"), codec, sender="planner")
    clock = WallClock()
    bus = Bus(transport, clock, node="planner")
    executor = Executor(bus)
    traffic = TrafficManager(
        traffic_map_from_graph(build_route_graph(scenario.world)), TrafficConfig(), clock
    )
    assert held_places(traffic) == ()
    assert traffic.permit(PermitRequest("amiro1", PermitKind.ENTER_SPUR, STOCK_1_DESCENT)).granted
    assert traffic.permit(PermitRequest("amiro3", PermitKind.ENTER_SPUR, STOCK_2_DESCENT)).granted
    held = (Reservation("spur of Stock 1", "amiro1"), Reservation("spur of Stock 2", "amiro3"))
    assert held_places(traffic) == held
    publish_reservations(bus, traffic, executor, rate_hz=10.0)
    remote = RemoteFleet(ZenohSettings(hub=hub), scenario, name="viewer")
    try:

        def pump_until(done, timeout_s: float = 60.0) -> None:
            deadline = time.monotonic() + timeout_s
            while not done():
                assert time.monotonic() < deadline, f"remote sees {remote.reservations()}"
                executor.run_for(0.05)
                remote.executor.run_for(0.05)

        assert remote.reservations() == ()  # nothing heard yet
        pump_until(lambda: remote.reservations() == held)
        frame = remote.observer.snapshot({}, reservations=remote.reservations())
        assert frame.to_json()["reservations"] == [
            {"place": "spur of Stock 1", "robot": "amiro1"},
            {"place": "spur of Stock 2", "robot": "amiro3"},
        ]
        # amiro1 leaves its spur: the next message says so
        traffic.permit(PermitRequest("amiro1", PermitKind.RELEASE, STOCK_1_DESCENT + 1))
        pump_until(lambda: len(remote.reservations()) < 2)
        assert remote.reservations() == held[1:], remote.reservations()
    finally:
        remote.close()
        transport.close()


def test_reservations_travel_as_json_never_pickle() -> None:
    codec = Codec(runtime_registry())
    message = TrafficReservations((Reservation("spur of Stock 1", "amiro1"),), 12.5)
    text = codec.dumps(message)
    wire = json.loads(text)
    assert wire["type"] == "planning.TrafficReservations"
    assert wire["fields"]["held"][0]["fields"] == {"place": "spur of Stock 1", "robot": "amiro1"}
    assert codec.loads(text) == message
