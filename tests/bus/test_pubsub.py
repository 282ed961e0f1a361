from __future__ import annotations

import logging

import pytest

from auranav.bus import topics
from auranav.bus.bus import Bus
from auranav.bus.clock import SimClock
from auranav.bus.codec import Codec
from auranav.bus.errors import BusError, EncodeError, StaleError, TopicTypeError
from auranav.bus.inprocess import InProcessTransport
from auranav.bus.messages import ActionKind, DriveCommand, Message, MotorAction, RfidReading
from auranav.bus.registry import bus_registry


def _action(sender: str, x: float, t: float = 0.0) -> MotorAction:
    return MotorAction(sender, x, 0.0, ActionKind.COMMON, t)


def _scripted_run() -> list[tuple[str, str, float]]:
    """Publish on two topics with three subscribers and re-publishing callbacks; log deliveries."""
    bus = Bus(InProcessTransport(Codec(bus_registry())))
    log: list[tuple[str, str, float]] = []
    ic = topics.interconnection("amiro1")
    cmd = topics.cmd_vel("amiro1")
    cmd_pub = bus.publisher(cmd, DriveCommand)

    def first(m: MotorAction) -> None:
        log.append(("first", m.sender, m.x_mps))
        if m.sender == "a":
            cmd_pub.publish(DriveCommand(m.x_mps, 0.0, 0.0))

    bus.subscribe(ic, MotorAction, first)
    bus.subscribe(ic, MotorAction, lambda m: log.append(("second", m.sender, m.x_mps)))
    bus.subscribe(cmd, DriveCommand, lambda m: log.append(("cmd", "", m.v_mps)))
    pub = bus.publisher(ic, MotorAction)
    for i in range(5):
        pub.publish(_action("a" if i % 2 == 0 else "b", float(i)))
    bus.spin_once()
    return log


def test_delivery_order_is_fifo_and_by_subscription_order() -> None:
    log = _scripted_run()
    assert log[:4] == [
        ("first", "a", 0.0),
        ("second", "a", 0.0),
        ("first", "b", 1.0),
        ("second", "b", 1.0),
    ]
    # commands published during delivery come after every message queued before them
    assert [e for e in log if e[0] == "cmd"] == [
        ("cmd", "", 0.0),
        ("cmd", "", 2.0),
        ("cmd", "", 4.0),
    ]
    assert log.index(("cmd", "", 0.0)) == 10
    assert len(log) == 13


def test_delivery_is_deterministic() -> None:
    assert _scripted_run() == _scripted_run()


def test_publish_during_delivery_is_not_recursive() -> None:
    bus = Bus()
    topic = topics.interconnection("r")
    pub = bus.publisher(topic, MotorAction)
    depth = 0
    seen: list[tuple[float, int]] = []

    def echo(m: MotorAction) -> None:
        nonlocal depth
        depth += 1
        seen.append((m.x_mps, depth))
        if m.x_mps < 3:
            pub.publish(_action("s", m.x_mps + 1))
        depth -= 1

    bus.subscribe(topic, MotorAction, echo)
    pub.publish(_action("s", 0.0))
    assert seen == []  # publish never calls subscribers
    assert bus.spin_once() == 4
    assert seen == [(0.0, 1), (1.0, 1), (2.0, 1), (3.0, 1)]


def test_publishing_wrong_type_names_topic_and_types() -> None:
    bus = Bus()
    pub = bus.publisher(topics.cmd_vel("amiro1"), DriveCommand)
    with pytest.raises(
        TopicTypeError, match="topic /amiro1/cmd_vel carries DriveCommand, got MotorAction"
    ):
        pub.publish(_action("s", 1.0))  # type: ignore[arg-type]


def test_declaring_topic_with_second_type_fails() -> None:
    bus = Bus()
    bus.subscribe(topics.cmd_vel("amiro1"), DriveCommand, lambda m: None)
    with pytest.raises(TopicTypeError, match="carries DriveCommand, got MotorAction"):
        bus.publisher(topics.cmd_vel("amiro1"), MotorAction)


def test_wrong_type_from_another_bus_is_dropped_and_logged(
    caplog: pytest.LogCaptureFixture,
) -> None:
    transport = InProcessTransport()
    a = Bus(transport, node="a")
    b = Bus(transport, node="b")
    got: list[Message] = []
    b.subscribe(topics.cmd_vel("r"), DriveCommand, got.append)
    a.publisher(topics.cmd_vel("r"), MotorAction).publish(_action("s", 1.0))
    with caplog.at_level(logging.WARNING, logger="auranav.bus.bus"):
        b.spin_once()
    assert got == []
    assert "dropped a MotorAction on /r/cmd_vel: the topic carries DriveCommand" in caplog.text


def test_unsubscribe_stops_queued_deliveries() -> None:
    bus = Bus()
    topic = topics.cmd_vel("r")
    got: list[str] = []
    sub_b = None

    def a(m: DriveCommand) -> None:
        got.append("a")
        assert sub_b is not None
        bus.unsubscribe(sub_b)

    bus.subscribe(topic, DriveCommand, a)
    sub_b = bus.subscribe(topic, DriveCommand, lambda m: got.append("b"))
    pub = bus.publisher(topic, DriveCommand)
    pub.publish(DriveCommand(0.0, 0.0, 0.0))
    pub.publish(DriveCommand(0.0, 0.0, 0.0))
    bus.spin_once()
    assert got == ["a", "a"]


def test_codec_debug_mode_rejects_unserialisable_messages() -> None:
    bus = Bus(InProcessTransport(Codec(bus_registry())))
    pub = bus.publisher(topics.rfid_tag_list("r"), RfidReading)
    with pytest.raises(EncodeError, match=r"RfidReading\.tag_ids: expected tuple, got list"):
        pub.publish(RfidReading([1, 2], 0.0))  # type: ignore[arg-type]


def test_codec_debug_mode_delivers_a_decoded_copy() -> None:
    bus = Bus(InProcessTransport(Codec(bus_registry())))
    got: list[DriveCommand] = []
    bus.subscribe(topics.cmd_vel("r"), DriveCommand, got.append)
    sent = DriveCommand(0.1, 0.2, 0.3)
    bus.publisher(topics.cmd_vel("r"), DriveCommand).publish(sent)
    bus.spin_once()
    assert got == [sent]
    assert got[0] is not sent


def test_callback_loop_is_reported(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr("auranav.bus.inprocess.MAX_DELIVERIES_PER_CALL", 50)
    bus = Bus()
    topic = topics.cmd_vel("r")
    pub = bus.publisher(topic, DriveCommand)
    bus.subscribe(topic, DriveCommand, pub.publish)
    pub.publish(DriveCommand(0.0, 0.0, 0.0))
    with pytest.raises(BusError, match="did not settle after 50 messages"):
        bus.spin_once()


def test_latest_value_and_staleness() -> None:
    clock = SimClock()
    bus = Bus(clock=clock)
    topic = topics.rfid_tag_list("r")
    latest = bus.latest(topic, RfidReading)
    with pytest.raises(StaleError, match=r"topic /r/rfid_tag_list is stale: no message yet"):
        latest.get(max_age_s=0.1)
    assert latest.fresh(0.1) is None
    bus.publisher(topic, RfidReading).publish(RfidReading((1000,), 0.0))
    bus.spin_once()
    assert latest.get(max_age_s=0.1).tag_ids == (1000,)
    clock.advance_to_ns(250_000_000)
    assert latest.age_s() == pytest.approx(0.25)
    assert latest.fresh(0.1) is None
    with pytest.raises(StaleError, match=r"latest is 0.250 s old \(allowed 0.1 s\)"):
        latest.get(max_age_s=0.1)


def test_timers_fire_in_order_on_the_clock() -> None:
    clock = SimClock()
    bus = Bus(clock=clock)
    fired: list[str] = []
    bus.call_later(0.2, lambda: fired.append("b"))
    bus.call_later(0.1, lambda: fired.append("a"))
    cancelled = bus.call_later(0.1, lambda: fired.append("x"))
    cancelled.cancel()
    bus.call_later(0.2, lambda: fired.append("c"))
    assert bus.next_timer_ns() == 100_000_000
    bus.spin_once()
    assert fired == []
    clock.advance_to_ns(200_000_000)
    bus.spin_once()
    assert fired == ["a", "b", "c"]
    assert bus.next_timer_ns() is None


def test_issue_4_subscriber_table_reports_first_and_last_of_a_topic() -> None:
    from auranav.bus.transport import SubscriberTable, Subscription

    table = SubscriberTable()
    a, b = Subscription("/t", print), Subscription("/t", print)
    assert table.add(a) is True and table.add(b) is False
    assert table.remove(a) is False and a.active is False
    assert table.by_topic["/t"] == (b,)
    assert table.remove(a) is False  # twice is harmless
    assert table.remove(b) is True and "/t" not in table.by_topic
    c = Subscription("/u", print)
    table.add(c)
    table.clear()
    assert c.active is False and table.by_topic == {}
