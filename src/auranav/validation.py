"""Typed, validated input: the field types of every configuration model, and one-line errors.

Every file auranav reads (scenario, launch, world and preset files) is checked by typed models:
pydantic v2 dataclasses, so the configuration classes stay plain frozen dataclasses for the
code that uses them (``dataclasses.replace``, ``fields``) while construction, ``replace`` and
the reading of a file all validate the same way. Numbers and booleans are strict (``true`` is
not the number 1, ``"0.1"`` is not a number, an integer is accepted for a float); an enum takes
its YAML string (``law: thesis``); a tuple takes a YAML list.

A validation problem becomes one :class:`~auranav.errors.InputError` line naming the file, the
key path, what was expected and what was given::

    run.yaml: 'preset.overrides.drive.max_wheel_speed_mps' must be a number, got True

Usage::

    @config_model
    class DriveConfig:
        max_wheel_speed_mps: PositiveFloat = 0.8

    config = validate(DriveConfig, data, where="run.yaml: drive")
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import field
from pathlib import Path
from typing import Annotated, Any, TypeVar, dataclass_transform

import pydantic
import pydantic.dataclasses
import yaml
from annotated_types import Ge, Gt
from pydantic import AllowInfNan, ConfigDict, Strict, TypeAdapter, ValidationError

from auranav.errors import InputError

Number = Annotated[float, Strict(), AllowInfNan(False)]
"""A finite number (an integer is accepted; a boolean or a string is not)."""
PositiveFloat = Annotated[float, Strict(), AllowInfNan(False), Gt(0)]
"""A finite number > 0."""
NonNegativeFloat = Annotated[float, Strict(), AllowInfNan(False), Ge(0)]
"""A finite number >= 0."""
StrictInt = Annotated[int, Strict()]
"""An integer (a boolean, a float or a string is not)."""
Count = Annotated[int, Strict(), Ge(0)]
"""An integer >= 0."""
PositiveInt = Annotated[int, Strict(), Ge(1)]
"""An integer >= 1."""
Flag = Annotated[bool, Strict()]
"""``true`` or ``false`` (not 0, 1, "yes")."""
Text = Annotated[str, Strict()]
"""A string (a number is not)."""

MODEL_CONFIG = ConfigDict(extra="forbid", arbitrary_types_allowed=True)
"""Configuration of every model: unknown keys are errors."""

_T = TypeVar("_T")

_EXPECTED: dict[str, Callable[[dict[str, Any]], str]] = {
    "float_type": lambda ctx: "a number",
    "float_parsing": lambda ctx: "a number",
    "finite_number": lambda ctx: "a finite number",
    "int_type": lambda ctx: "an integer",
    "int_parsing": lambda ctx: "an integer",
    "int_from_float": lambda ctx: "an integer",
    "bool_type": lambda ctx: "true or false",
    "bool_parsing": lambda ctx: "true or false",
    "string_type": lambda ctx: "a string",
    "greater_than": lambda ctx: (
        "a positive number" if ctx.get("gt") == 0 else f"a number > {_num(ctx.get('gt'))}"
    ),
    "greater_than_equal": lambda ctx: f"a number >= {_num(ctx.get('ge'))}",
    "less_than": lambda ctx: f"a number < {_num(ctx.get('lt'))}",
    "less_than_equal": lambda ctx: f"a number <= {_num(ctx.get('le'))}",
    "enum": lambda ctx: f"one of {ctx.get('expected')}",
    "literal_error": lambda ctx: f"one of {ctx.get('expected')}",
    "tuple_type": lambda ctx: "a list",
    "list_type": lambda ctx: "a list",
    "dict_type": lambda ctx: "a mapping",
    "dataclass_type": lambda ctx: "a mapping",
    "dataclass_args_type": lambda ctx: "a mapping",
    "model_type": lambda ctx: "a mapping",
    "too_short": lambda ctx: f"at least {ctx.get('min_length')} item(s)",
    "too_long": lambda ctx: f"at most {ctx.get('max_length')} item(s)",
    "string_too_short": lambda ctx: "a non-empty string",
    "none_required": lambda ctx: "null",
}


def _num(value: Any) -> str:
    return (
        f"{value:g}"
        if isinstance(value, int | float) and not isinstance(value, bool)
        else str(value)
    )


def _path(loc: tuple[int | str, ...]) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += f".{part}" if out else str(part)
    return out


def _got(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _branchless(loc: tuple[int | str, ...]) -> tuple[int | str, ...]:
    """Drop the type tags pydantic adds inside unions (``function-after[...]``, ``int``)."""
    return tuple(p for p in loc if not (isinstance(p, str) and ("[" in p or p in _UNION_TAGS)))


_UNION_TAGS = frozenset({"int", "str", "float", "bool", "list", "dict", "tuple", "none"})


def describe(error: ValidationError, where: str, at: str = "", *, quote: bool = True) -> str:
    """Return the first problem of a validation error as one line.

    Parameters
    ----------
    error : pydantic.ValidationError
        The error.
    where : str
        What was read (a file name), the start of the line.
    at : str
        Key path of the validated value inside the file (``preset.overrides``), or "".
    quote : bool
        Quote the key path (a file's keys); False gives ``Class.field must be ...`` (code).

    Returns
    -------
    str
        ``"<where>: '<key path>' must be <expected>, got <value>"`` (or ``unknown key``,
        ``missing key``), without newlines.
    """
    items = error.errors(include_url=False)
    first = items[0]
    loc = (*((at,) if at else ()), *_branchless(tuple(first.get("loc", ()))))
    path = _path(loc)
    kind = str(first.get("type", ""))
    ctx = dict(first.get("ctx") or {})
    prefix = f"{where}: " if where else ""
    if kind == "extra_forbidden" or kind == "unexpected_keyword_argument":
        head = _path(loc[:-1])
        key = loc[-1] if loc else "?"
        inside = f" in '{head}'" if head else ""
        return _one_line(f"{prefix}unknown key {str(key)!r}{inside}")
    if kind in ("missing", "missing_argument", "missing_keyword_only_argument"):
        return _one_line(f"{prefix}missing key '{path}'")
    if kind in ("value_error", "assertion_error"):
        cause = ctx.get("error")
        text = str(cause) if cause is not None else str(first.get("msg", ""))
        where_key = f"'{path}': " if path and quote else ""
        return _one_line(f"{prefix}{where_key}{text}")
    expected = _EXPECTED.get(kind)
    wanted = expected(ctx) if expected is not None else str(first.get("msg", kind)).lower()
    if kind == "greater_than_equal" and type(first.get("input")) is int:
        wanted = f"an integer >= {_num(ctx.get('ge'))}"
    subject = (f"'{path}'" if quote else path) if path else "the value"
    return _one_line(f"{prefix}{subject} must be {wanted}, got {_got(first.get('input'))}")


def _one_line(text: str) -> str:
    return " ".join(text.split())


def validate(model: type[_T] | Any, data: Any, *, where: str, at: str = "") -> _T:
    """Validate ``data`` (parsed YAML) as ``model`` and return the instance.

    Parameters
    ----------
    model : type
        A model (see :func:`config_model`) or any type pydantic validates.
    data : Any
        The parsed input.
    where : str
        The file, for the error message.
    at : str
        Key path of ``data`` inside the file, for the error message.

    Returns
    -------
    instance of ``model``

    Raises
    ------
    InputError
        One line: file, key path, expected and got.
    """
    adapter: TypeAdapter[Any] = _adapter(model)
    try:
        return adapter.validate_python(data)  # type: ignore[no-any-return]
    except ValidationError as error:
        raise InputError(describe(error, where, at)) from None


def _adapter(model: Any) -> TypeAdapter[Any]:
    # the class's own cache only: a subclass must not find its base class's adapter
    cached = model.__dict__.get("__auranav_adapter__") if isinstance(model, type) else None
    if cached is not None:
        return cached  # type: ignore[no-any-return]
    adapter: TypeAdapter[Any] = TypeAdapter(model)
    if isinstance(model, type):
        try:
            model.__auranav_adapter__ = adapter  # type: ignore[attr-defined]
        except (AttributeError, TypeError):
            pass
    return adapter


@dataclass_transform(frozen_default=True, field_specifiers=(field,))
def config_model(cls: type[_T]) -> type[_T]:
    """Make ``cls`` a frozen, validated model (a pydantic dataclass with unknown keys refused).

    Constructing it (also through ``dataclasses.replace``) raises
    :class:`~auranav.errors.InputError` naming the class and the field
    (``MoveRobotConfig.window_s must be a positive number, got 0.0``), the same one-line errors
    as a file.

    Parameters
    ----------
    cls : type
        The class body, with annotated fields and defaults.

    Returns
    -------
    type
        The model class.
    """
    model = pydantic.dataclasses.dataclass(frozen=True, config=MODEL_CONFIG)(cls)
    validated_init = model.__init__

    def __init__(self: Any, *args: Any, **kwargs: Any) -> None:
        try:
            validated_init(self, *args, **kwargs)
        except ValidationError as error:
            raise InputError(describe(error, "", model.__name__, quote=False)) from None

    __init__.__doc__ = validated_init.__doc__
    model.__init__ = __init__  # type: ignore[method-assign]
    return model  # type: ignore[return-value]


def read_yaml(path: Path, what: str) -> Any:
    """Read a YAML file with ``yaml.safe_load``; every failure is one :class:`InputError` line.

    Parameters
    ----------
    path : Path
        The file.
    what : str
        What the file is (``"scenario"``, ``"launch file"``), for the message.

    Returns
    -------
    Any
        The parsed document.

    Raises
    ------
    InputError
        The file is missing or unreadable, or not valid YAML (the first line of the reason).
    """
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(f"cannot read {what} {path}: it does not exist") from None
    except UnicodeDecodeError:
        raise InputError(f"{path}: not valid YAML (not UTF-8 text)") from None
    except OSError as error:
        raise InputError(f"cannot read {what} {path}: {error.strerror}") from None
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as error:
        first = str(error).strip().splitlines()[0] if str(error).strip() else "unreadable"
        raise InputError(f"{path}: not valid YAML ({first})") from None
    except (ValueError, RecursionError) as error:  # e.g. a huge or deeply nested document
        raise InputError(f"{path}: not valid YAML ({type(error).__name__})") from None


def is_finite_number(value: Any) -> bool:
    """Return whether ``value`` is an int or float (not a bool) and finite.

    Parameters
    ----------
    value : Any
        Anything.

    Returns
    -------
    bool
    """
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


__all__ = [
    "Count",
    "Flag",
    "MODEL_CONFIG",
    "NonNegativeFloat",
    "Number",
    "PositiveFloat",
    "PositiveInt",
    "StrictInt",
    "Text",
    "config_model",
    "describe",
    "read_yaml",
    "validate",
]
