"""ZenohTransport across processes: topics, services, actions, bad input, liveliness (loopback).

Every test starts its child processes through ``peer`` (a fixture that kills them in its
finally) on a fresh random loopback port, so parallel runs do not collide.
"""

from __future__ import annotations

import json
import logging
import sys
import textwrap
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
import zenoh

from auranav.bus import (
    Bus,
    Codec,
    DriveCommand,
    Executor,
    GoalStatus,
    Odometry,
    Pose2D,
    ServiceError,
    ServiceTimeout,
    WallClock,
    bus_registry,
)
from auranav.bus.zenoh_config import ZenohSettings, free_loopback_endpoint, loopback_config
from auranav.bus.zenoh_liveliness import AliveEvent, ComponentId
from auranav.bus.zenoh_transport import ZenohTransport
from auranav.bus.zenoh_wire import encode_frame
from auranav.runtime.processes import ManagedProcess

CHILD = textwrap.dedent(
    """
    import logging, signal, sys
    from auranav.bus import Bus, Codec, DriveCommand, Executor, WallClock, bus_registry
    from auranav.bus.zenoh_config import ZenohSettings
    from auranav.bus.zenoh_liveliness import ComponentId
    from auranav.bus.zenoh_transport import ZenohTransport

    logging.basicConfig(level=logging.WARNING, stream=sys.stdout,
                        format="%(levelname)s %(name)s %(message)s")
    settings = ZenohSettings(hub=sys.argv[1], role="member")
    transport = ZenohTransport.open(settings, Codec(bus_registry()), sender="child")
    bus = Bus(transport, WallClock(), node="child")
    transport.add_type_source(bus.topic_type)
    pong = bus.publisher("/t/pong", DriveCommand)
    bus.subscribe("/t/ping", DriveCommand, pong.publish)

    def double(request):
        if request.v_mps < 0:
            raise ValueError("negative speed")
        return DriveCommand(2 * request.v_mps, request.omega_radps, request.stamp_s)

    bus.serve("/t/double", DriveCommand, DriveCommand, double)

    def on_goal(goal):
        count = int(goal.v_mps)
        for k in range(1, count + 1):
            bus.call_later(0.02 * k, lambda k=k: server.publish_feedback(
                DriveCommand(float(k), 0.0, bus.clock.now_s())))
        bus.call_later(0.02 * (count + 1), lambda: server.succeed(
            DriveCommand(float(count), 0.0, bus.clock.now_s()), "counted"))

    server = bus.action_server("/t/count", DriveCommand, DriveCommand, DriveCommand,
                               on_goal=on_goal)
    transport.declare_alive(ComponentId("t", "child"))
    executor = Executor(bus)
    stopping = []  # a stop() before spin() starts would be lost: re-check at 20 Hz
    executor.add(lambda: executor.stop() if stopping else None, rate_hz=20)
    signal.signal(signal.SIGTERM, lambda *_: (stopping.append(1), executor.stop()))
    print("READY", flush=True)
    executor.spin()
    transport.close()
    print("STOPPED", flush=True)
    """
)


@pytest.fixture
def hub() -> str:
    return free_loopback_endpoint()


@pytest.fixture
def local(hub: str) -> Iterator[tuple[ZenohTransport, Bus, Executor]]:
    """This process: the hub of a fresh loopback network."""
    transport = ZenohTransport.open(
        ZenohSettings(hub=hub, role="hub"), Codec(bus_registry()), sender="test"
    )
    bus = Bus(transport, WallClock(), node="test")
    transport.add_type_source(bus.topic_type)
    try:
        yield transport, bus, Executor(bus)
    finally:
        transport.close()


@pytest.fixture
def peer(hub: str, tmp_path: Path) -> Iterator[Callable[[], ManagedProcess]]:
    """Start child peers (on demand); every one is killed when the test ends."""
    script = tmp_path / "child.py"
    script.write_text(CHILD)
    started: list[ManagedProcess] = []

    def start() -> ManagedProcess:
        child = ManagedProcess(f"child{len(started)}", [sys.executable, str(script), hub])
        started.append(child)
        child.start()
        child.wait_for_line("READY", timeout_s=15)
        return child

    try:
        yield start
    finally:
        for child in started:
            child.kill()


WAIT_S = 30.0
"""Longest wait for an event from the peer process (each wait ends as soon as its event comes;
a process starved on a loaded 2-core machine can take seconds)."""


def _ready(transport: ZenohTransport, topic: str) -> None:
    assert transport.wait_for_subscribers(topic, timeout_s=WAIT_S), f"nobody subscribes {topic}"


@pytest.mark.timeout(180)
def test_two_processes_exchange_messages(local, peer) -> None:
    transport, bus, executor = local
    peer()
    received: list[DriveCommand] = []
    bus.subscribe("/t/pong", DriveCommand, received.append)
    ping = bus.publisher("/t/ping", DriveCommand)
    _ready(transport, "/t/ping")
    sent = [DriveCommand(0.01 * k, -0.1 * k, float(k)) for k in range(50)]
    for message in sent:
        ping.publish(message)
    assert executor.run_until_done(lambda: len(received) == len(sent), timeout_s=WAIT_S)
    assert received == sent  # same values, same order, after two trips through the codec


@pytest.mark.timeout(180)
def test_service_call_across_processes_with_timeout(local, peer) -> None:
    transport, bus, executor = local
    peer()
    client = bus.service_client("/t/double", DriveCommand, DriveCommand)
    _ready(transport, "/t/double/request")
    future = client.call(DriveCommand(0.25, 0.5, 1.0), timeout_s=2.0)
    assert executor.run_until_done(future.done, timeout_s=3)
    assert future.result() == DriveCommand(0.5, 0.5, 1.0)

    failing = client.call(DriveCommand(-1.0, 0.0, 1.0), timeout_s=2.0)
    assert executor.run_until_done(failing.done, timeout_s=3)
    with pytest.raises(ServiceError, match="negative speed"):
        failing.result()

    nobody = bus.service_client("/t/nobody", DriveCommand, DriveCommand)
    started = time.monotonic()
    lost = nobody.call(DriveCommand(0.1, 0.0, 1.0), timeout_s=0.3)
    assert executor.run_until_done(lost.done, timeout_s=10)
    assert time.monotonic() - started >= 0.25  # never before its timeout
    with pytest.raises(ServiceTimeout, match="no reply within 0.3 s"):
        lost.result()


ACCEPT_S = 30.0
"""How long a goal may wait for the peer process to accept it (bus clock = wall clock here; 5 s
was seen exceeded while four test runs and benchmarks shared the 2 cores)."""


@pytest.mark.timeout(180)
def test_action_across_processes(local, peer) -> None:
    transport, bus, executor = local
    peer()
    client = bus.action_client("/t/count", DriveCommand, DriveCommand, DriveCommand)
    _ready(transport, "/t/count/goal")
    feedback: list[float] = []
    # A peer process starved on a loaded 2-core machine may take over a second to accept.
    handle = client.send_goal(
        DriveCommand(3.0, 0.0, 0.0),
        on_feedback=lambda f: feedback.append(f.v_mps),
        accept_timeout_s=ACCEPT_S,
    )
    assert executor.run_until_done(handle.done, timeout_s=WAIT_S)
    assert handle.status is GoalStatus.SUCCEEDED
    assert handle.result is not None and handle.result.v_mps == 3.0
    assert handle.text == "counted"
    # Feedback and result travel on separate keys, which zenoh does not order against each
    # other: feedback arriving after the result is dropped (actionlib's rule too). What arrived
    # came in order, and the result carries the final count.
    assert feedback and feedback == [1.0, 2.0, 3.0][: len(feedback)], feedback

    first = client.send_goal(
        DriveCommand(40.0, 0.0, 0.0), accept_timeout_s=ACCEPT_S
    )  # long: preempted by the next
    assert executor.run_until_done(lambda: first.status is GoalStatus.ACTIVE, timeout_s=WAIT_S)
    second = client.send_goal(DriveCommand(1.0, 0.0, 0.0), accept_timeout_s=ACCEPT_S)
    assert executor.run_until_done(second.done, timeout_s=WAIT_S)
    assert first.status is GoalStatus.PREEMPTED
    assert second.status is GoalStatus.SUCCEEDED


@pytest.mark.timeout(180)
def test_garbage_and_wrong_types_are_dropped_and_logged(local, peer, hub, caplog) -> None:
    transport, bus, executor = local
    child = peer()
    received: list[DriveCommand] = []
    bus.subscribe("/t/pong", DriveCommand, received.append)
    _ready(transport, "/t/ping")
    codec = Codec(bus_registry())
    odometry = Odometry(Pose2D(1.0, 2.0, 0.5), 0.1, 0.0, 3.0)
    wrong_version = json.dumps({"type": "DriveCommand", "version": 99, "fields": {}})
    bad = [
        b"\x00\xff garbage \x80",
        b"AN\x01{not json",
        b"AN\x07" + codec.dumps(DriveCommand(0.1, 0.0, 1.0)).encode(),
        b"AN\x01" + wrong_version.encode(),
        b"AN\x01" + b'{"type":"DriveCommand","version":1,"fields":{"v_mps":"fast"}}',
        encode_frame(codec, odometry),  # a valid message of the wrong type for the topic
    ]
    raw = zenoh.open(loopback_config(listen=[], connect=[hub], mode="client"))
    try:
        publisher = raw.declare_publisher("t/ping")
        for index, payload in enumerate(bad):
            publisher.put(payload, attachment=f"raw{index}".encode())
        raw.put("t/pong", b"\x01\x02", attachment=b"rawpong")  # garbage to this process too
        raw.put("t/pong", encode_frame(codec, odometry))  # wrong type, no attachment
        with caplog.at_level(logging.WARNING, logger="auranav.bus.zenoh_transport"):
            publisher.put(encode_frame(codec, DriveCommand(0.3, 0.0, 2.0)))  # still served?
            assert executor.run_until_done(lambda: len(received) == 1, timeout_s=WAIT_S)
            executor.run_for(0.1)
    finally:
        raw.close()
    assert received == [DriveCommand(0.3, 0.0, 2.0)], child.output
    assert child.alive()
    for index in range(len(bad)):
        line = child.wait_for_line(f"dropped a message on /t/ping from raw{index}: ", WAIT_S)
        assert line.startswith("WARNING auranav.bus.zenoh_transport")
    drops = [line for line in child.output if "dropped a message" in line]
    assert len(drops) == len(bad)  # one line per bad message
    assert any("not an auranav frame" in line for line in drops)
    assert any("frame version 7 not supported" in line for line in drops)
    assert any("schema version 99 not supported" in line for line in drops)
    assert any("v_mps: expected float" in line for line in drops)
    assert any("carries DriveCommand, got Odometry" in line for line in drops)
    here = [r.getMessage() for r in caplog.records if "dropped a message" in r.getMessage()]
    assert len(here) == 2
    assert "on /t/pong from rawpong: cannot decode" in here[0]
    assert "from an unknown sender: the topic carries DriveCommand, got Odometry" in here[1]
    assert transport.dropped_count == 2


@pytest.mark.timeout(180)
def test_liveliness_lost_on_kill_9_seen_within_half_a_second(local, peer) -> None:
    transport, bus, executor = local
    events: list[tuple[float, AliveEvent]] = []
    watch = transport.watch_alive(lambda e: events.append((time.monotonic(), e)), robot="t")
    child = peer()
    component = ComponentId("t", "child")
    assert executor.run_until_done(lambda: component in watch.alive, timeout_s=WAIT_S)
    assert component in transport.alive_now(robot="t")
    killed_at = time.monotonic()
    child.kill()
    assert executor.run_until_done(lambda: component not in watch.alive, timeout_s=2)
    seen_at, event = events[-1]
    assert event == AliveEvent(component, alive=False)
    assert seen_at - killed_at < 0.5
    assert component not in transport.alive_now(robot="t")
    # and it comes back with a new process
    peer()
    assert executor.run_until_done(lambda: component in watch.alive, timeout_s=WAIT_S)


@pytest.mark.timeout(180)
def test_child_stops_cleanly_on_sigterm(local, peer) -> None:
    child = peer()
    assert child.stop(grace_s=5) == 0
    assert "STOPPED" in child.output
