"""Issue 12: a foreign zenoh publisher sending garbage, wrong types and oversized frames.

A raw zenoh client (no auranav codec) connects to a hub and floods a robot's topics. The
transport drops every bad sample, counts it per topic, warns at most ``DROP_LOG_BURST`` times
per ``DROP_LOG_PERIOD_S`` per topic (the first warning of the next period says how many were not
warned about), and keeps delivering the good messages in between.
"""

from __future__ import annotations

import json
import logging
import random
import time
from collections.abc import Iterator

import pytest
import zenoh

from auranav.bus import Bus, Codec, DriveCommand, Odometry, Pose2D, WallClock, bus_registry
from auranav.bus.zenoh_config import ZenohSettings, free_loopback_endpoint, loopback_config
from auranav.bus.zenoh_transport import DROP_LOG_BURST, DROP_LOG_PERIOD_S, ZenohTransport
from auranav.bus.zenoh_wire import MAX_FRAME_BYTES, encode_frame

pytestmark = pytest.mark.timeout(120)

LOGGER = "auranav.bus.zenoh_transport"


class FakeMonotonic:
    """A settable clock for the rate limit."""

    def __init__(self) -> None:
        self.now_s = 1000.0

    def __call__(self) -> float:
        return self.now_s


@pytest.fixture
def hub() -> Iterator[tuple[ZenohTransport, FakeMonotonic, str]]:
    endpoint = free_loopback_endpoint()
    clock = FakeMonotonic()
    settings = ZenohSettings(hub=endpoint, role="hub")
    transport = ZenohTransport.open(settings, Codec(bus_registry()), sender="unit")
    transport._monotonic = clock  # the rate limit's clock (the constructor's ``monotonic``)
    try:
        yield transport, clock, endpoint
    finally:
        transport.close()


def _foreign_session(endpoint: str) -> zenoh.Session:
    return zenoh.open(loopback_config(listen=[], connect=[endpoint], mode="client"))


def _garbage(rng: random.Random, codec: Codec) -> list[bytes]:
    wrong_type = encode_frame(codec, DriveCommand(0.1, 0.0, 0.0))
    not_a_message = b"AN\x01" + json.dumps({"type": "Odometry", "version": 1}).encode()
    oversized = b"AN\x01" + b"x" * (MAX_FRAME_BYTES + 1)
    noise = [bytes(rng.randrange(256) for _ in range(rng.randrange(1, 64))) for _ in range(20)]
    return [wrong_type, not_a_message, oversized, b"", b"AN\x09{}", *noise]


def _deliver_until(transport: ZenohTransport, done, timeout_s: float = 20.0) -> bool:
    deadline = time.monotonic() + timeout_s
    while not done() and time.monotonic() < deadline:
        transport.wait(0.05)
        transport.deliver()
    return done()


def test_issue_12_foreign_garbage_is_dropped_and_logged_at_a_bounded_rate(hub, caplog):
    transport, clock, endpoint = hub
    bus = Bus(transport, WallClock(), node="amiro1_sim_client")
    transport.add_type_source(bus.topic_type)
    got: list[Odometry] = []
    bus.subscribe("/amiro1/odom", Odometry, got.append)
    bus.subscribe("/amiro1/cmd_vel", DriveCommand, lambda m: None)
    caplog.set_level(logging.WARNING, logger=LOGGER)
    rng = random.Random(12)
    garbage = _garbage(rng, transport.codec)
    foreign = _foreign_session(endpoint)
    try:
        block = zenoh.CongestionControl.BLOCK  # the intruder's own queue drops nothing
        odom = foreign.declare_publisher("amiro1/odom", congestion_control=block)
        cmd = foreign.declare_publisher("amiro1/cmd_vel", congestion_control=block)
        time.sleep(0.5)  # let the client's declarations reach the hub
        for payload in garbage:
            odom.put(payload, attachment=b"intruder")
            cmd.put(payload, attachment=b"intruder")
        good = Odometry(Pose2D(0.5, 0.0, 0.0), 0.0, 0.0, 1.0)
        odom.put(encode_frame(transport.codec, good))
        expected = len(garbage)  # on cmd_vel the DriveCommand frame is a valid message
        assert _deliver_until(
            transport,
            lambda: (
                len(got) == 1
                and transport.dropped_by_topic.get("/amiro1/odom", 0) == expected
                and transport.dropped_by_topic.get("/amiro1/cmd_vel", 0) == expected - 1
            ),
        ), (got, transport.dropped_by_topic)
        assert got == [good]
        warnings = [r.getMessage() for r in caplog.records if r.name == LOGGER]
        per_topic = {
            t: [w for w in warnings if f" on {t} " in w] for t in transport.dropped_by_topic
        }
        assert expected > DROP_LOG_BURST
        assert {t: len(w) for t, w in per_topic.items()} == {
            "/amiro1/odom": DROP_LOG_BURST,
            "/amiro1/cmd_vel": DROP_LOG_BURST,
        }, warnings
        assert "from intruder" in per_topic["/amiro1/odom"][0]
        assert all(len(w) < 400 for w in warnings)
        # after the period, the next drop warns again and says how many were suppressed
        clock.now_s += DROP_LOG_PERIOD_S
        odom.put(b"garbage again", attachment=b"intruder")
        assert _deliver_until(
            transport, lambda: transport.dropped_by_topic["/amiro1/odom"] == expected + 1
        )
        again = [r.getMessage() for r in caplog.records if " on /amiro1/odom " in r.getMessage()]
        assert len(again) == DROP_LOG_BURST + 1, again
        assert f"({expected - DROP_LOG_BURST} more dropped" in again[-1], again
    finally:
        foreign.close()
