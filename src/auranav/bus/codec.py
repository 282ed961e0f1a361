"""The codec: every message <-> a JSON-compatible dict with its type name and schema version.

Wire form of a message (nested messages look the same)::

    {"type": "MotorAction", "version": 1,
     "fields": {"sender": "stay_on_path", "x_mps": 0.1, "y_mps": 0.0,
                "kind": "COMMON", "stamp_s": 1.25}}

Fields travel by key, never by position: an enum as its member name, a tuple as a JSON list, an
optional as the value or ``null``, a nested plain dataclass (a leg key) as a dict of its fields,
a nested message in the tagged form above. Floats must be finite. Decoding is strict: an unknown
type, another version, a missing or unknown field or a value of the wrong type raises
:class:`~auranav.bus.errors.DecodeError` naming the type and the field; ints are accepted where
a float is expected, bools never stand in for numbers. ``pickle`` is never used.

Usage::

    codec = Codec(bus_registry())
    text = codec.dumps(msg)          # compact JSON
    assert codec.loads(text) == msg
"""

from __future__ import annotations

import dataclasses
import enum
import json
import math
import types
import typing
from collections.abc import Callable, Mapping
from typing import Any

from auranav.bus.errors import DecodeError, EncodeError
from auranav.bus.messages import Message
from auranav.bus.registry import MessageRegistry

_Convert = Callable[[Any], Any]
"""A function converting one field value; raises :class:`_FieldError` on a bad value."""

_NONE_TYPE = type(None)


class _FieldError(Exception):
    """A bad value at ``path`` (dotted, relative to the outermost message)."""

    def __init__(self, path: str, reason: str) -> None:
        super().__init__(reason)
        self.path = path
        self.reason = reason


def _prefixed(name: str, error: _FieldError) -> _FieldError:
    """Return ``error`` with ``name`` prepended to its path."""
    if not error.path:
        return _FieldError(name, error.reason)
    sep = "" if error.path.startswith("[") else "."
    return _FieldError(f"{name}{sep}{error.path}", error.reason)


def _describe(value: object) -> str:
    """Short description of a value for error messages: its type and repr, truncated."""
    text = repr(value)
    if len(text) > 40:
        text = text[:37] + "..."
    return f"{type(value).__name__} {text}"


class _DataclassSpec:
    """The compiled field converters of one dataclass type."""

    __slots__ = ("cls", "names", "encoders", "decoders")

    def __init__(
        self, cls: type, names: tuple[str, ...], encoders: list[_Convert], decoders: list[_Convert]
    ) -> None:
        self.cls = cls
        self.names = names
        self.encoders = encoders
        self.decoders = decoders

    def encode_fields(self, value: Any) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for name, encode in zip(self.names, self.encoders, strict=True):
            try:
                out[name] = encode(getattr(value, name))
            except _FieldError as error:
                raise _prefixed(name, error) from None
        return out

    def decode_fields(self, data: Any) -> Any:
        if not isinstance(data, Mapping):
            raise _FieldError("", f"expected an object of fields, got {_describe(data)}")
        unknown = sorted(set(data) - set(self.names))
        if unknown:
            raise _FieldError(str(unknown[0]), "unknown field")
        kwargs: dict[str, Any] = {}
        for name, decode in zip(self.names, self.decoders, strict=True):
            if name not in data:
                raise _FieldError(name, "missing field")
            try:
                kwargs[name] = decode(data[name])
            except _FieldError as error:
                raise _prefixed(name, error) from None
        try:
            return self.cls(**kwargs)
        except (TypeError, ValueError) as exc:
            raise _FieldError("", f"invalid value: {exc}") from None


class Codec:
    """Encode and decode the messages of one registry.

    Every registered type is compiled when the codec is built, so an unsupported field type is
    an error now, not on first use.

    Parameters
    ----------
    registry : MessageRegistry
        The message types this codec knows.

    Raises
    ------
    TypeError
        If a registered type has a field whose annotation the codec cannot carry (an array, a
        list, a dict, a union of several types, a message type that is not registered).
    """

    def __init__(self, registry: MessageRegistry) -> None:
        self.registry = registry
        self._specs: dict[type, _DataclassSpec] = {}
        for cls in registry:
            self._spec(cls)

    # --- public ---------------------------------------------------------------------------------

    def encode(self, message: Message) -> dict[str, Any]:
        """Return the wire form of ``message``.

        Parameters
        ----------
        message : Message
            A message of a registered type.

        Returns
        -------
        dict
            ``{"type": name, "version": int, "fields": {...}}``, JSON-compatible.

        Raises
        ------
        EncodeError
            If the type is not registered or a field holds an unsupported or non-finite value.
        """
        type_name = getattr(type(message), "TYPE_NAME", type(message).__name__)
        try:
            return self._encode_message(message, None)
        except _FieldError as error:
            raise EncodeError(type_name, error.path, error.reason) from None

    def decode(self, data: Any) -> Message:
        """Return the message of a wire form made by :meth:`encode`.

        Parameters
        ----------
        data : dict
            ``{"type": name, "version": int, "fields": {...}}``.

        Returns
        -------
        Message
            A new message equal to the one encoded.

        Raises
        ------
        DecodeError
            Naming the type and field, if anything does not match the registered type.
        """
        type_name = ""
        if isinstance(data, Mapping) and isinstance(data.get("type"), str):
            type_name = data["type"]
        try:
            return self._decode_message(data, None)
        except _FieldError as error:
            raise DecodeError(type_name, error.path, error.reason) from None

    def dumps(self, message: Message) -> str:
        """Return ``message`` as compact JSON text (see :meth:`encode`).

        Parameters
        ----------
        message : Message
            A message of a registered type.

        Returns
        -------
        str
            JSON text.
        """
        return json.dumps(self.encode(message), separators=(",", ":"), allow_nan=False)

    def loads(self, text: str | bytes) -> Message:
        """Return the message of JSON text made by :meth:`dumps`.

        Parameters
        ----------
        text : str or bytes
            JSON text (bytes are read as UTF-8).

        Returns
        -------
        Message
            The decoded message.

        Raises
        ------
        DecodeError
            If the text is not JSON or does not match a registered type.
        """
        try:
            data = json.loads(text)
        except (ValueError, UnicodeDecodeError) as exc:
            raise DecodeError("", "", f"not JSON text: {exc}") from None
        return self.decode(data)

    # --- messages -------------------------------------------------------------------------------

    def _encode_message(self, message: Any, expected: type | None) -> dict[str, Any]:
        cls = type(message)
        if not isinstance(message, Message):
            raise _FieldError("", f"expected a message, got {_describe(message)}")
        if expected is not None and not isinstance(message, expected):
            raise _FieldError("", f"expected {expected.__name__}, got {cls.__name__}")
        if cls not in self.registry:
            raise _FieldError(
                "", f"type {cls.__qualname__} ({cls.TYPE_NAME!r}) is not in the codec's registry"
            )
        spec = self._specs[cls]
        return {
            "type": cls.TYPE_NAME,
            "version": cls.VERSION,
            "fields": spec.encode_fields(message),
        }

    def _decode_message(self, data: Any, expected: type | None) -> Message:
        if not isinstance(data, Mapping):
            raise _FieldError("", f"expected a message object, got {_describe(data)}")
        keys = set(data)
        if keys != {"type", "version", "fields"}:
            extra = sorted(str(k) for k in keys - {"type", "version", "fields"})
            missing = sorted({"type", "version", "fields"} - keys)
            what = f"missing key(s) {missing}" if missing else f"unknown key(s) {extra}"
            raise _FieldError("", f"a message object has keys type, version, fields; {what}")
        name = data["type"]
        if not isinstance(name, str):
            raise _FieldError("", f"type must be a string, got {_describe(name)}")
        cls = self.registry.get(name)
        if cls is None:
            raise _FieldError("", f"unknown message type {name!r}")
        if expected is not None and not issubclass(cls, expected):
            raise _FieldError("", f"expected {expected.__name__}, got {name}")
        version = data["version"]
        if type(version) is not int or version != cls.VERSION:
            raise _FieldError(
                "", f"schema version {version!r} not supported (this side has {cls.VERSION})"
            )
        result: Message = self._specs[cls].decode_fields(data["fields"])
        return result

    # --- compiling ------------------------------------------------------------------------------

    def _spec(self, cls: type) -> _DataclassSpec:
        spec = self._specs.get(cls)
        if spec is not None:
            return spec
        try:
            hints = typing.get_type_hints(cls)
        except Exception as exc:  # an unresolvable annotation
            raise TypeError(f"cannot read the field types of {cls.__qualname__}: {exc}") from None
        names: list[str] = []
        encoders: list[_Convert] = []
        decoders: list[_Convert] = []
        for field in dataclasses.fields(cls):
            names.append(field.name)
            where = f"{cls.__qualname__}.{field.name}"
            encode, decode = self._converters(hints[field.name], where)
            encoders.append(encode)
            decoders.append(decode)
        spec = _DataclassSpec(cls, tuple(names), encoders, decoders)
        self._specs[cls] = spec
        return spec

    def _converters(self, tp: Any, where: str) -> tuple[_Convert, _Convert]:
        """Return (encode, decode) for a field annotated ``tp``; ``where`` names it in errors."""
        origin = typing.get_origin(tp)
        if tp is float:
            return _encode_float, _decode_float
        if tp is int:
            return _check_int, _check_int
        if tp is bool:
            return _check_bool, _check_bool
        if tp is str:
            return _check_str, _check_str
        if origin in (typing.Union, types.UnionType):
            args = typing.get_args(tp)
            inner = [a for a in args if a is not _NONE_TYPE]
            if len(args) != 2 or len(inner) != 1:
                raise TypeError(f"{where}: only 'X | None' unions are supported, got {tp}")
            return _optional(*self._converters(inner[0], where))
        if origin is tuple:
            args = typing.get_args(tp)
            if len(args) == 2 and args[1] is Ellipsis:
                return _variadic_tuple(*self._converters(args[0], where))
            return _fixed_tuple([self._converters(a, where) for a in args])
        if isinstance(tp, type) and issubclass(tp, enum.Enum):
            return _enum_converters(tp)
        if isinstance(tp, type) and issubclass(tp, Message):
            if tp is not Message and tp not in self.registry:
                raise TypeError(f"{where}: nested message type {tp.__qualname__} is not registered")
            expected = None if tp is Message else tp

            def encode_message(value: Any) -> Any:
                return self._encode_message(value, expected)

            def decode_message(value: Any) -> Any:
                return self._decode_message(value, expected)

            return encode_message, decode_message
        if isinstance(tp, type) and dataclasses.is_dataclass(tp):
            spec = self._spec(tp)

            def encode_plain(value: Any) -> Any:
                if type(value) is not tp:
                    raise _FieldError("", f"expected {tp.__name__}, got {_describe(value)}")
                return spec.encode_fields(value)

            return encode_plain, spec.decode_fields
        raise TypeError(
            f"{where}: field type {tp!r} cannot travel on the bus "
            "(use float, int, str, bool, an Enum, X | None, tuple[X, ...], a dataclass or Message)"
        )


def _encode_float(value: Any) -> float:
    # float subclasses (numpy.float64) are accepted and sent as plain floats
    if not isinstance(value, float) and type(value) is not int:
        raise _FieldError("", f"expected float, got {_describe(value)}")
    if not math.isfinite(value):
        raise _FieldError("", f"expected a finite float, got {value!r}")
    return float(value)


def _decode_float(value: Any) -> float:
    if type(value) not in (float, int):
        raise _FieldError("", f"expected float, got {_describe(value)}")
    if not math.isfinite(value):
        raise _FieldError("", f"expected a finite float, got {value!r}")
    return float(value)


def _check_int(value: Any) -> int:
    if type(value) is not int:
        raise _FieldError("", f"expected int, got {_describe(value)}")
    return value


def _check_bool(value: Any) -> bool:
    if type(value) is not bool:
        raise _FieldError("", f"expected bool, got {_describe(value)}")
    return value


def _check_str(value: Any) -> str:
    if type(value) is not str:
        raise _FieldError("", f"expected str, got {_describe(value)}")
    return value


def _optional(encode: _Convert, decode: _Convert) -> tuple[_Convert, _Convert]:
    def encode_optional(value: Any) -> Any:
        return None if value is None else encode(value)

    def decode_optional(value: Any) -> Any:
        return None if value is None else decode(value)

    return encode_optional, decode_optional


def _variadic_tuple(encode: _Convert, decode: _Convert) -> tuple[_Convert, _Convert]:
    def encode_tuple(value: Any) -> Any:
        if type(value) is not tuple:
            raise _FieldError("", f"expected tuple, got {_describe(value)}")
        return [_at(i, encode, item) for i, item in enumerate(value)]

    def decode_tuple(value: Any) -> Any:
        if type(value) not in (list, tuple):
            raise _FieldError("", f"expected a list, got {_describe(value)}")
        return tuple(_at(i, decode, item) for i, item in enumerate(value))

    return encode_tuple, decode_tuple


def _fixed_tuple(items: list[tuple[_Convert, _Convert]]) -> tuple[_Convert, _Convert]:
    def encode_tuple(value: Any) -> Any:
        if type(value) is not tuple or len(value) != len(items):
            raise _FieldError("", f"expected a tuple of {len(items)}, got {_describe(value)}")
        pairs = zip(items, value, strict=True)
        return [_at(i, enc, item) for i, ((enc, _), item) in enumerate(pairs)]

    def decode_tuple(value: Any) -> Any:
        if type(value) not in (list, tuple) or len(value) != len(items):
            raise _FieldError("", f"expected a list of {len(items)}, got {_describe(value)}")
        pairs = zip(items, value, strict=True)
        return tuple(_at(i, dec, item) for i, ((_, dec), item) in enumerate(pairs))

    return encode_tuple, decode_tuple


def _at(index: int, convert: _Convert, item: Any) -> Any:
    try:
        return convert(item)
    except _FieldError as error:
        raise _prefixed(f"[{index}]", error) from None


def _enum_converters(enum_type: type[enum.Enum]) -> tuple[_Convert, _Convert]:
    def encode_enum(value: Any) -> Any:
        if type(value) is not enum_type:
            raise _FieldError("", f"expected {enum_type.__name__}, got {_describe(value)}")
        return value.name

    def decode_enum(value: Any) -> Any:
        if type(value) is not str or value not in enum_type.__members__:
            names = ", ".join(enum_type.__members__)
            raise _FieldError(
                "", f"expected one of {enum_type.__name__} {{{names}}}, got {_describe(value)}"
            )
        return enum_type[value]

    return encode_enum, decode_enum
