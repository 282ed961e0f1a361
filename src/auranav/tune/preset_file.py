"""Write a tuned preset as a preset file: ``{name, overrides: {part: {field: value}}}``.

The file is what ``auranav run --preset FILE`` and a scenario's ``preset:`` key read: ``name``
is the preset the overrides apply to, ``overrides`` the changed fields by part. Comment lines
at the top say where it came from (scenario, objective, trial, scores); loaders ignore them.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import yaml

from auranav.errors import InputError
from auranav.files import atomic_write


def preset_document(name: str, overrides: Mapping[str, Mapping[str, Any]]) -> dict[str, Any]:
    """Return the preset file's content as a mapping.

    Parameters
    ----------
    name : str
        The preset the overrides apply to (``default``).
    overrides : mapping
        ``{part: {field: value}}``; floats are rounded to 6 significant digits.

    Returns
    -------
    dict
    """
    return {
        "name": name,
        "overrides": {
            str(part): {
                str(k): float(f"{v:.6g}") if isinstance(v, float) else v
                for k, v in sorted(values.items())
            }
            for part, values in sorted(overrides.items())
        },
    }


def write_preset_file(
    path: Path, name: str, overrides: Mapping[str, Mapping[str, Any]], notes: Sequence[str] = ()
) -> Path:
    """Write the preset file atomically (nothing is left half-written).

    Parameters
    ----------
    path : Path
        Target file (.yaml or .yml); its folder is created.
    name : str
        The preset the overrides apply to.
    overrides : mapping
        ``{part: {field: value}}``.
    notes : sequence of str
        Comment lines written at the top.

    Returns
    -------
    Path
        The file written.
    """
    if path.suffix.lower() not in (".yaml", ".yml"):
        raise InputError(f"--out must name a .yaml or .yml file, got {str(path)!r}")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise InputError(f"cannot create folder {path.parent}: {error.strerror}") from None
    text = "".join(f"# {line}\n" for line in notes) + yaml.safe_dump(
        preset_document(name, overrides), sort_keys=False, default_flow_style=False
    )

    def write(tmp: Path) -> None:
        tmp.write_text(text, encoding="utf-8")

    return atomic_write(path, write)
