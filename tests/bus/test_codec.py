from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
import pytest

from auranav.bus.codec import Codec
from auranav.bus.errors import DecodeError, EncodeError
from auranav.bus.messages import (
    BUS_MESSAGE_TYPES,
    ActionCancel,
    ActionFeedback,
    ActionGoal,
    ActionKind,
    ActionResult,
    ActionStatus,
    DriveCommand,
    Empty,
    Feedback,
    FloorValues,
    GoalStatus,
    Message,
    MotorAction,
    Odometry,
    Pose2D,
    PoseFix,
    RfidReading,
    RingValues,
    ServiceReply,
    ServiceRequest,
)
from auranav.bus.registry import MessageRegistry, bus_registry


@dataclass(frozen=True, slots=True)
class LegKeyLike:
    """Stands in for the world layer's frozen leg key (a plain nested dataclass)."""

    world_hash: str
    nodes: tuple[int, ...]
    band_m: float


@dataclass(frozen=True, slots=True)
class LoadLeg(Message):
    TYPE_NAME: ClassVar[str] = "test.LoadLeg"
    leg: LegKeyLike
    fallback: str | None
    flag: bool


EXAMPLES: list[Message] = [
    MotorAction("stay_on_path", 0.1, -0.05, ActionKind.COMMON, 1.25),
    MotorAction("wait_for_obstacle", 0.0, 0.0, ActionKind.INTERRUPT, 0.0),
    Feedback("wait_for_obstacle", None, 0.0, 2.0),
    Feedback("avoid_obstacle", "move_to_target", 1.5, 2.0),
    DriveCommand(0.1, -0.3, 3.5),
    Pose2D(1.0, 2.0, 3.0),
    PoseFix(Pose2D(0.547, 1.965, -1.5), 4.0),
    Odometry(Pose2D(0.1, 0.2, 7.0), 0.1, 0.01, 4.01),
    RingValues((0, 1, 2, 3, 65535, 5, 6, 7), 0.5),
    FloorValues((4600, 32000, 5300, 42000), 0.5),
    RfidReading((), 0.5),
    RfidReading((1001, 1000), 0.5),
    Empty(),
    ServiceRequest("n/1", "/svc/reply/n_c1", Pose2D(1.0, 2.0, 0.0), 0.0),
    ServiceReply("n/1", Empty(), None, 0.1),
    ServiceReply("n/1", None, "ValueError: bad", 0.1),
    ActionGoal("n/2", DriveCommand(0.1, 0.0, 0.0), 0.0),
    ActionCancel("n/2", 0.0),
    ActionStatus("n/2", GoalStatus.ACTIVE, "", 0.0),
    ActionFeedback("n/2", Empty(), 0.0),
    ActionResult("n/2", GoalStatus.SUCCEEDED, Empty(), "done", 1.0),
    ActionResult("n/2", GoalStatus.PREEMPTED, None, "by n/3", 1.0),
]


@pytest.fixture(scope="module")
def codec() -> Codec:
    return Codec(bus_registry().extended(LoadLeg))


def test_every_bus_type_has_an_example() -> None:
    assert {type(m) for m in EXAMPLES} == set(BUS_MESSAGE_TYPES)


@pytest.mark.parametrize("message", EXAMPLES, ids=lambda m: type(m).__name__)
def test_round_trip(codec: Codec, message: Message) -> None:
    data = codec.encode(message)
    assert data["type"] == message.TYPE_NAME
    assert data["version"] == message.VERSION
    # the wire form is plain JSON; fields by key
    text = json.dumps(data)
    again = codec.decode(json.loads(text))
    assert again == message
    assert type(again) is type(message)
    assert codec.loads(codec.dumps(message)) == message


def test_wire_form_is_by_key(codec: Codec) -> None:
    data = codec.encode(MotorAction("s", 0.1, 0.2, ActionKind.INTERRUPT, 1.0))
    assert data == {
        "type": "MotorAction",
        "version": 1,
        "fields": {"sender": "s", "x_mps": 0.1, "y_mps": 0.2, "kind": "INTERRUPT", "stamp_s": 1.0},
    }


def test_nested_plain_dataclass_round_trip(codec: Codec) -> None:
    message = LoadLeg(LegKeyLike("abc", (1001, 1002), 0.15), None, True)
    data = codec.encode(message)
    assert data["fields"]["leg"] == {"world_hash": "abc", "nodes": [1001, 1002], "band_m": 0.15}
    assert codec.loads(codec.dumps(message)) == message


def _wire(message: Message, codec: Codec) -> dict[str, Any]:
    return json.loads(codec.dumps(message))


def test_decode_wrong_field_name(codec: Codec) -> None:
    data = _wire(DriveCommand(0.1, 0.0, 1.0), codec)
    data["fields"]["v"] = data["fields"].pop("v_mps")
    with pytest.raises(DecodeError, match=r"DriveCommand\.v: unknown field") as info:
        codec.decode(data)
    assert info.value.type_name == "DriveCommand"
    assert info.value.field == "v"


def test_decode_missing_field(codec: Codec) -> None:
    data = _wire(DriveCommand(0.1, 0.0, 1.0), codec)
    del data["fields"]["omega_radps"]
    with pytest.raises(DecodeError, match=r"DriveCommand\.omega_radps: missing field"):
        codec.decode(data)


@pytest.mark.parametrize(
    ("field", "value", "expected"),
    [
        ("v_mps", "0.1", "expected float, got str"),
        ("v_mps", True, "expected float, got bool"),
        ("v_mps", None, "expected float, got NoneType"),
        ("stamp_s", [1.0], "expected float, got list"),
    ],
)
def test_decode_wrong_field_type(codec: Codec, field: str, value: object, expected: str) -> None:
    data = _wire(DriveCommand(0.1, 0.0, 1.0), codec)
    data["fields"][field] = value
    with pytest.raises(DecodeError, match=rf"DriveCommand\.{field}: {expected}"):
        codec.decode(data)


def test_decode_accepts_int_for_float(codec: Codec) -> None:
    data = _wire(DriveCommand(0.1, 0.0, 1.0), codec)
    data["fields"]["stamp_s"] = 2
    message = codec.decode(data)
    assert isinstance(message, DriveCommand)
    assert message.stamp_s == 2.0
    assert type(message.stamp_s) is float


def test_decode_bad_tuple_item_names_index(codec: Codec) -> None:
    data = _wire(RingValues((0,) * 8, 0.0), codec)
    data["fields"]["ticks"][3] = 1.5
    with pytest.raises(DecodeError, match=r"RingValues\.ticks\[3\]: expected int, got float"):
        codec.decode(data)


def test_decode_value_check_of_the_type(codec: Codec) -> None:
    data = _wire(RingValues((0,) * 8, 0.0), codec)
    data["fields"]["ticks"] = [0] * 7
    with pytest.raises(DecodeError, match=r"RingValues: invalid value: .*8 readings, got 7"):
        codec.decode(data)


def test_decode_bad_enum(codec: Codec) -> None:
    data = _wire(MotorAction("s", 0.0, 0.0, ActionKind.COMMON, 0.0), codec)
    data["fields"]["kind"] = "common"
    with pytest.raises(DecodeError, match=r"MotorAction\.kind: expected one of ActionKind"):
        codec.decode(data)


def test_decode_nested_error_path(codec: Codec) -> None:
    data = _wire(PoseFix(Pose2D(1.0, 2.0, 0.0), 1.0), codec)
    data["fields"]["pose"]["fields"]["x_m"] = "1"
    with pytest.raises(DecodeError, match=r"PoseFix\.pose\.x_m: expected float"):
        codec.decode(data)


def test_decode_nested_message_of_wrong_type(codec: Codec) -> None:
    data = _wire(PoseFix(Pose2D(1.0, 2.0, 0.0), 1.0), codec)
    data["fields"]["pose"] = codec.encode(Empty())
    with pytest.raises(DecodeError, match=r"PoseFix\.pose: expected Pose2D, got Empty"):
        codec.decode(data)


def test_decode_unknown_type_and_version(codec: Codec) -> None:
    with pytest.raises(DecodeError, match="unknown message type 'Nope'"):
        codec.decode({"type": "Nope", "version": 1, "fields": {}})
    data = _wire(Empty(), codec)
    data["version"] = 2
    with pytest.raises(
        DecodeError, match=r"Empty: schema version 2 not supported \(this side has 1\)"
    ):
        codec.decode(data)
    with pytest.raises(DecodeError, match="keys type, version, fields"):
        codec.decode({"type": "Empty", "fields": {}})
    with pytest.raises(DecodeError, match="not JSON"):
        codec.loads(b"\xff\x00garbage")


def test_encode_rejects_arrays_and_nan(codec: Codec) -> None:
    with pytest.raises(EncodeError, match=r"RfidReading\.tag_ids: expected tuple, got ndarray"):
        codec.encode(RfidReading(np.array([1, 2]), 0.0))  # type: ignore[arg-type]
    with pytest.raises(EncodeError, match=r"DriveCommand\.v_mps: expected float, got float32"):
        codec.encode(DriveCommand(np.float32(0.1), 0.0, 0.0))  # type: ignore[arg-type]
    with pytest.raises(EncodeError, match=r"RingValues\.ticks\[0\]: expected int, got int64"):
        codec.encode(RingValues(tuple(np.zeros(8, dtype=np.int64)), 0.0))
    # a float subclass (numpy.float64) is sent as a plain float
    data = codec.encode(DriveCommand(np.float64(0.1), 0.0, 0.0))
    assert type(data["fields"]["v_mps"]) is float


def test_messages_reject_non_finite_values() -> None:
    with pytest.raises(ValueError, match=r"MotorAction.x_mps must be finite, got nan"):
        MotorAction("s", float("nan"), 0.0, ActionKind.COMMON, 0.0)
    with pytest.raises(ValueError, match=r"FloorValues.ticks\[1\] must be in 0..65535, got -3"):
        FloorValues((0, -3, 0, 0), 0.0)


def test_encode_unregistered_type() -> None:
    codec = Codec(bus_registry())
    with pytest.raises(EncodeError, match="not in the codec's registry"):
        codec.encode(LoadLeg(LegKeyLike("a", (), 0.1), None, False))


def test_registry_rules() -> None:
    @dataclass(frozen=True)
    class NoName(Message):
        x: float

    @dataclass
    class NotFrozen(Message):
        TYPE_NAME: ClassVar[str] = "NotFrozen"
        x: float

    @dataclass(frozen=True)
    class Clash(Message):
        TYPE_NAME: ClassVar[str] = "MotorAction"

    with pytest.raises(TypeError, match="must set its own TYPE_NAME"):
        MessageRegistry([NoName])
    with pytest.raises(TypeError, match="must be a frozen dataclass"):
        MessageRegistry([NotFrozen])
    with pytest.raises(ValueError, match="'MotorAction' is used by both"):
        bus_registry().extended(Clash)
    registry = bus_registry()
    assert "MotorAction" in registry and MotorAction in registry
    assert len(registry) == len(BUS_MESSAGE_TYPES)


def test_codec_rejects_unsupported_field_types() -> None:
    @dataclass(frozen=True)
    class WithList(Message):
        TYPE_NAME: ClassVar[str] = "WithList"
        values: list[float]

    with pytest.raises(TypeError, match=r"WithList.values: field type .* cannot travel on the bus"):
        Codec(MessageRegistry([WithList]))
