"""Issue 12: property tests of the codec and the zenoh frame decoder (hypothesis, derandomized)."""

from __future__ import annotations

import dataclasses
import enum
import json
import types
import typing
from typing import Any

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from auranav.bus.codec import Codec
from auranav.bus.errors import DecodeError
from auranav.bus.messages import (
    FLOOR_SENSOR_COUNT,
    RAW_TICKS_MAX,
    RING_SENSOR_COUNT,
    FloorValues,
    Message,
    RingValues,
)
from auranav.bus.zenoh_wire import MAX_FRAME_BYTES, decode_frame, encode_frame
from auranav.runtime.registry import runtime_registry

REGISTRY = runtime_registry()
CODEC = Codec(REGISTRY)
TYPES = sorted(REGISTRY, key=lambda cls: cls.TYPE_NAME)
FUZZ = settings(
    derandomize=True,
    database=None,
    deadline=None,
    max_examples=20,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
"""Deterministic, bounded runs: the same examples on every machine, in a second or two."""

_FLOATS = st.floats(allow_nan=False, allow_infinity=False, width=64) | st.integers(-1000, 1000)
_NONE = type(None)


def _flat(cls: type) -> bool:
    hints = typing.get_type_hints(cls)
    return all(hints[f.name] is not Message for f in dataclasses.fields(cls))


FLAT_TYPES = [cls for cls in TYPES if _flat(cls)]


def strategy_for(tp: Any) -> st.SearchStrategy[Any]:
    """Values of a field annotated ``tp`` (the codec's supported annotations)."""
    origin = typing.get_origin(tp)
    if tp is float:
        return _FLOATS.map(float)
    if tp is int:
        return st.integers(-(2**53), 2**53)
    if tp is bool:
        return st.booleans()
    if tp is str:
        return st.text(max_size=12)
    if origin in (typing.Union, types.UnionType):
        (inner,) = [a for a in typing.get_args(tp) if a is not _NONE]
        return st.none() | strategy_for(inner)
    if origin is tuple:
        args = typing.get_args(tp)
        if len(args) == 2 and args[1] is Ellipsis:
            return st.lists(strategy_for(args[0]), max_size=4).map(tuple)
        return st.tuples(*(strategy_for(a) for a in args))
    if isinstance(tp, type) and issubclass(tp, enum.Enum):
        return st.sampled_from(list(tp))
    if tp is Message:
        return st.sampled_from(FLAT_TYPES).flatmap(instances_of)
    if isinstance(tp, type) and dataclasses.is_dataclass(tp):
        return instances_of(tp)
    raise TypeError(f"no strategy for {tp!r}")


def _ticks(count: int) -> st.SearchStrategy[tuple[int, ...]]:
    return st.tuples(*[st.integers(0, RAW_TICKS_MAX)] * count)


FIELD_STRATEGIES: dict[tuple[type, str], st.SearchStrategy[Any]] = {
    (RingValues, "ticks"): _ticks(RING_SENSOR_COUNT),
    (FloorValues, "ticks"): _ticks(FLOOR_SENSOR_COUNT),
}
"""Fields whose own checks a generic value would nearly never pass."""


@st.composite
def _instance(draw: st.DrawFn, cls: type) -> Any:
    hints = typing.get_type_hints(cls)
    kwargs = {}
    for f in dataclasses.fields(cls):
        special = FIELD_STRATEGIES.get((cls, f.name))
        kwargs[f.name] = draw(special if special is not None else strategy_for(hints[f.name]))
    try:
        return cls(**kwargs)
    except (ValueError, TypeError):  # a value the type's own checks refuse
        assume(False)


def instances_of(cls: type) -> st.SearchStrategy[Any]:
    return _instance(cls)


def test_every_registered_type_has_a_strategy():
    assert len(TYPES) >= 20
    for cls in TYPES:
        hints = typing.get_type_hints(cls)
        for f in dataclasses.fields(cls):
            strategy_for(hints[f.name])


@pytest.mark.parametrize("cls", TYPES, ids=lambda cls: cls.TYPE_NAME)
@FUZZ
@given(data=st.data())
def test_codec_round_trip_of_every_message_type(cls, data):
    message = data.draw(instances_of(cls))
    text = CODEC.dumps(message)
    assert CODEC.loads(text) == message
    assert decode_frame(CODEC, encode_frame(CODEC, message)) == message


@settings(FUZZ, max_examples=150)
@given(payload=st.binary(max_size=512))
def test_random_bytes_raise_only_decode_error(payload):
    try:
        decode_frame(CODEC, payload)
    except DecodeError:
        pass


def _mutations() -> st.SearchStrategy[Any]:
    """JSON values a foreign or broken sender might put in place of a field."""
    leaf = (
        st.none()
        | st.booleans()
        | st.integers(-(2**70), 2**70)
        | st.floats(allow_nan=False, allow_infinity=False)
        | st.text(max_size=8)
    )
    return st.recursive(
        leaf,
        lambda inner: (
            st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=6), inner, max_size=3)
        ),
        max_leaves=8,
    )


def _paths(value: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    out = [prefix]
    if isinstance(value, dict):
        for key, item in value.items():
            out += _paths(item, (*prefix, key))
    elif isinstance(value, list):
        for i, item in enumerate(value):
            out += _paths(item, (*prefix, i))
    return out


def _replace(value: Any, path: tuple[Any, ...], new: Any) -> Any:
    if not path:
        return new
    head, rest = path[0], path[1:]
    if isinstance(value, dict):
        return {**value, head: _replace(value[head], rest, new)}
    copy = list(value)
    copy[head] = _replace(copy[head], rest, new)
    return copy


@pytest.mark.parametrize("cls", TYPES, ids=lambda cls: cls.TYPE_NAME)
@settings(FUZZ, max_examples=12)
@given(data=st.data())
def test_mutated_frames_raise_only_decode_error(cls, data):
    message = data.draw(instances_of(cls))
    wire = CODEC.encode(message)
    path = data.draw(st.sampled_from(_paths(wire)))
    mutated = _replace(wire, path, data.draw(_mutations()))
    frame = encode_frame(CODEC, message)[:3] + json.dumps(mutated).encode()
    if data.draw(st.booleans()):  # also cut or flip bytes of the frame
        cut = data.draw(st.integers(0, len(frame)))
        frame = frame[:cut] + data.draw(st.binary(max_size=4)) + frame[cut + 1 :]
    try:
        decoded = decode_frame(CODEC, frame)
    except DecodeError:
        return
    assert isinstance(decoded, Message)  # a mutation that is still a valid message


def test_oversized_frame_is_refused_before_parsing():
    with pytest.raises(DecodeError, match="exceeds"):
        decode_frame(CODEC, b"AN\x01" + b" " * MAX_FRAME_BYTES)
