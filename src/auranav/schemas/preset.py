"""Schema presets as written in files: a name, a ``{name, overrides}`` mapping, or a preset file.

A preset file (``--preset FILE``, or ``preset: FILE`` in a scenario) is YAML with the same
mapping a scenario's ``preset`` key takes::

    name: default                 # the built-in preset it starts from (default, thesis)
    overrides:                    # optional: {part: {field: value}} of SchemaConfig
      move_robot: {law: thesis, speed_scale: 2.0}
      perception: {max_fix_age_s: 1.0}

Values are checked by the :class:`~auranav.schemas.config.SchemaConfig` models themselves: an
enum takes its YAML string (``law: thesis``), a boolean is never a number, a string where a
number belongs is an error; every problem is one :class:`~auranav.errors.InputError` line
naming the file, the key path, what was expected and what was given.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from auranav.errors import InputError
from auranav.schemas.config import SchemaConfig
from auranav.validation import read_yaml

PRESET_FILE_SUFFIXES = (".yaml", ".yml")
"""A preset entry ending in one of these is a file, not a preset name."""
BUILTIN_PRESETS = ("default", "thesis")
"""Names :meth:`SchemaConfig.preset` knows."""


@dataclass(frozen=True)
class Preset:
    """A resolved schema preset.

    Parameters
    ----------
    name : str
        For reports: the built-in name, or ``"<file stem> (<built-in name>)"`` for a file.
    config : SchemaConfig
        The settings, overrides applied.
    """

    name: str
    config: SchemaConfig


def is_preset_file(entry: str) -> bool:
    """Return whether a preset entry names a file (by its suffix) rather than a built-in.

    Parameters
    ----------
    entry : str
        As written.

    Returns
    -------
    bool
    """
    return entry.strip().lower().endswith(PRESET_FILE_SUFFIXES)


def parse_preset(value: Any, *, where: str, at: str = "preset", base: Path | None = None) -> Preset:
    """Resolve a preset entry: None, a built-in name, a file name or ``{name, overrides}``.

    Parameters
    ----------
    value : Any
        The parsed entry (None: the default preset).
    where : str
        The file it was read from, for messages.
    at : str
        Its key path in that file ("" for a whole preset file).
    base : Path or None
        Folder a relative preset file name is resolved against.

    Returns
    -------
    Preset

    Raises
    ------
    InputError
        An unknown name, a missing or malformed file, unknown keys or badly typed values.
    """
    prefix = ": ".join(p for p in (where, at) if p)
    if value is None:
        return Preset("default", SchemaConfig.preset("default"))
    if isinstance(value, str):
        if is_preset_file(value):
            path = Path(value)
            if base is not None and not path.is_absolute():
                path = base / path
            return load_preset_file(path)
        try:
            return Preset(value.strip().lower(), SchemaConfig.preset(value))
        except InputError as error:
            raise InputError(f"{prefix}: {error}") from None
    if not isinstance(value, Mapping) or "name" not in value or set(value) - {"name", "overrides"}:
        raise InputError(
            f"{prefix}: a preset must be a name ({', '.join(BUILTIN_PRESETS)}), a preset file "
            f"or {{name, overrides: {{part: {{field: value}}}}}}, got {value!r}"
        )
    name = value["name"]
    if not isinstance(name, str) or is_preset_file(name):
        raise InputError(
            f"{where}: '{_join(at, 'name')}' must be a built-in preset name "
            f"({', '.join(BUILTIN_PRESETS)}), got {name!r}"
        )
    base_preset = parse_preset(name, where=where, at=_join(at, "name"))
    config = base_preset.config.with_overrides(
        value.get("overrides"), where=where, at=_join(at, "overrides")
    )
    return Preset(base_preset.name, config)


def load_preset_file(path: Path) -> Preset:
    """Read a preset file (see the module docstring).

    Parameters
    ----------
    path : Path
        The YAML file.

    Returns
    -------
    Preset
        Named ``"<file stem> (<built-in name>)"``.

    Raises
    ------
    InputError
        A missing, unreadable or malformed file, in one line.
    """
    data = read_yaml(path, "preset file")
    preset = parse_preset(data, where=str(path), at="")
    return Preset(f"{path.stem} ({preset.name})", preset.config)


def _join(head: str, key: str) -> str:
    return f"{head}.{key}" if head else key
