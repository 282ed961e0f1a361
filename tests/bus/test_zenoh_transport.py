"""ZenohTransport in one process: the Transport contract, the wire frame, the settings."""

from __future__ import annotations

import json
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from auranav.bus import (
    Bus,
    BusError,
    Codec,
    DecodeError,
    DriveCommand,
    EncodeError,
    Transport,
    WallClock,
    bus_registry,
)
from auranav.bus.zenoh_config import ZenohSettings, free_loopback_endpoint, open_session
from auranav.bus.zenoh_liveliness import FLEET, ComponentId, watch_key
from auranav.bus.zenoh_transport import ZenohTransport
from auranav.bus.zenoh_wire import FRAME_MAGIC, decode_frame, encode_frame
from auranav.errors import InputError

pytestmark = pytest.mark.timeout(60)


@pytest.fixture
def codec() -> Codec:
    return Codec(bus_registry())


@pytest.fixture
def transport(codec: Codec) -> Iterator[ZenohTransport]:
    settings = ZenohSettings(hub=free_loopback_endpoint(), role="hub")
    transport = ZenohTransport.open(settings, codec, sender="unit")
    try:
        yield transport
    finally:
        transport.close()


def _deliver_until(transport: ZenohTransport, done, timeout_s: float = 3.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not done() and time.monotonic() < deadline:
        transport.wait(0.05)
        transport.deliver()
    assert done()


def test_frame_round_trip_and_rejections(codec: Codec) -> None:
    message = DriveCommand(0.1, -0.25, 3.5)
    frame = encode_frame(codec, message)
    assert frame.startswith(FRAME_MAGIC + b"\x01")
    assert len(frame) < 120
    assert decode_frame(codec, frame) == message
    with pytest.raises(DecodeError, match="not an auranav frame"):
        decode_frame(codec, b"{}")
    with pytest.raises(DecodeError, match="frame version 2 not supported"):
        decode_frame(codec, b"AN\x02" + frame[3:])
    with pytest.raises(DecodeError, match="not JSON text"):
        decode_frame(codec, b"AN\x01\xff\xfe")
    with pytest.raises(DecodeError, match="exceeds"):
        decode_frame(codec, b"AN\x01" + b" " * (1 << 21))
    with pytest.raises(EncodeError, match="not in the codec's registry"):
        encode_frame(Codec(bus_registry().__class__()), message)


def test_transport_follows_the_protocol(transport: ZenohTransport) -> None:
    assert isinstance(transport, Transport)
    assert transport.role == "hub"
    seen: list[tuple[str, DriveCommand]] = []
    first = transport.subscribe("/r/cmd_vel", lambda m: seen.append(("a", m)))
    transport.subscribe("/r/cmd_vel", lambda m: seen.append(("b", m)))
    transport.publish("/r/cmd_vel", DriveCommand(0.1, 0.0, 1.0))
    assert seen == []  # never from inside publish
    _deliver_until(transport, lambda: len(seen) == 2)
    assert [who for who, _ in seen] == ["a", "b"]
    transport.publish("/r/cmd_vel", DriveCommand(0.2, 0.0, 2.0))
    deadline = time.monotonic() + 3
    while transport.pending() == 0 and time.monotonic() < deadline:
        transport.wait(0.05)
    assert transport.pending() == 1
    transport.unsubscribe(first)  # queued messages no longer reach it
    transport.unsubscribe(first)
    transport.deliver()
    assert [who for who, _ in seen] == ["a", "b", "b"]


def test_two_buses_share_one_transport_and_types_are_checked(transport, caplog) -> None:
    clock = WallClock()
    left = Bus(transport, clock, node="left")
    right = Bus(transport, clock, node="right")
    transport.add_type_source(right.topic_type)
    got: list[DriveCommand] = []
    right.subscribe("/r/cmd_vel", DriveCommand, got.append)
    left.publisher("/r/cmd_vel", DriveCommand).publish(DriveCommand(0.3, 0.1, 0.0))
    _deliver_until(transport, lambda: len(got) == 1)
    assert got == [DriveCommand(0.3, 0.1, 0.0)]


def test_wait_blocks_until_woken_without_spinning(transport: ZenohTransport) -> None:
    started = time.monotonic()
    transport.wait(0.2)
    assert time.monotonic() - started >= 0.19
    threading.Timer(0.05, transport.wake).start()
    started = time.monotonic()
    transport.wait(30.0)
    assert time.monotonic() - started < 15.0  # woken, not the 30 s timeout (slack: loaded machine)
    cpu = time.process_time()
    transport.wait(0.3)
    assert time.process_time() - cpu < 0.1  # no busy loop


def test_closed_transport_refuses_use(codec: Codec) -> None:
    settings = ZenohSettings(hub=free_loopback_endpoint(), role="hub")
    transport = ZenohTransport.open(settings, codec)
    transport.close()
    transport.close()
    assert transport.closed
    with pytest.raises(BusError, match="closed"):
        transport.publish("/r/cmd_vel", DriveCommand(0.0, 0.0, 0.0))


def test_settings_validation_and_errors(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="tcp/HOST:PORT"):
        ZenohSettings(hub="localhost:7447")
    with pytest.raises(InputError, match="ZenohSettings.role must be one of 'hub' or 'member'"):
        ZenohSettings(role="boss")  # type: ignore[arg-type]
    with pytest.raises(InputError, match="ZenohSettings.lease_s must be a number, got True"):
        ZenohSettings(lease_s=True)
    with pytest.raises(InputError, match=r"ZenohSettings.connect\[0\] must be a string, got 7"):
        ZenohSettings(connect=(7,))  # type: ignore[arg-type]
    with pytest.raises(InputError, match="lease_s"):
        ZenohSettings(lease_s=0.0)
    with pytest.raises(InputError, match="does not exist"):
        open_session(ZenohSettings(config_file=tmp_path / "missing.json5"))
    bad = tmp_path / "bad.json5"
    bad.write_text("{ mode: 42 }")
    with pytest.raises(InputError, match="bad.json5"):
        open_session(ZenohSettings(config_file=bad))
    with pytest.raises(InputError, match="no auranav hub at tcp/127.0.0.1"):
        open_session(ZenohSettings(hub=free_loopback_endpoint(), role="member"))
    env = {"AURANAV_ZENOH_HUB": "tcp/127.0.0.1:9", "AURANAV_ZENOH_CONFIG": ""}
    assert ZenohSettings.from_env(env).hub == "tcp/127.0.0.1:9"
    assert ZenohSettings.from_env(env).config_file is None


def test_hub_endpoint_taken_is_an_error(codec: Codec) -> None:
    settings = ZenohSettings(hub=free_loopback_endpoint(), role="hub")
    first = ZenohTransport.open(settings, codec)
    try:
        with pytest.raises(InputError, match="cannot open the zenoh hub"):
            ZenohTransport.open(settings, codec)
    finally:
        first.close()


def test_config_file_session(tmp_path: Path, codec: Codec) -> None:
    endpoint = free_loopback_endpoint()
    path = tmp_path / "zenoh.json5"
    config = {"mode": "peer", "listen": {"endpoints": [endpoint]}}
    path.write_text(json.dumps({**config, "scouting": {"multicast": {"enabled": False}}}))
    transport = ZenohTransport.open(ZenohSettings(config_file=path), codec)
    try:
        assert transport.role == "file"
        member = ZenohTransport.open(ZenohSettings(hub=endpoint), codec)
        member.close()
    finally:
        transport.close()


def test_liveliness_keys() -> None:
    component = ComponentId("amiro1", "move_robot")
    assert component.key == "auranav/alive/amiro1/move_robot"
    assert ComponentId.from_key(component.key) == component
    assert ComponentId.from_key("auranav/alive/a/b/c") is None
    assert ComponentId.from_key("other/x/y") is None
    assert ComponentId.from_key("auranav/alive/1bad/x") is None
    assert watch_key() == "auranav/alive/*/*"
    assert watch_key(FLEET) == "auranav/alive/_fleet/*"
    with pytest.raises(ValueError, match="robot name"):
        ComponentId("no/slash", "x")


def test_liveliness_in_one_process(transport: ZenohTransport) -> None:
    events = []
    watch = transport.watch_alive(events.append)
    token = transport.declare_alive(ComponentId(FLEET, "mission_planner"))
    _deliver_until(transport, lambda: len(events) == 1)
    assert events[0].alive and str(events[0].component) == "_fleet/mission_planner"
    assert transport.alive_now() == {ComponentId(FLEET, "mission_planner")}
    token.undeclare()
    _deliver_until(transport, lambda: len(events) == 2)
    assert not events[1].alive and watch.alive == set()
