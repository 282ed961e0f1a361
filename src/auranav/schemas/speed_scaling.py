"""One robot slower than the preset: move-robot's top speed under a preset, and lowering it."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from auranav.errors import InputError
from auranav.schemas.config import DriveLaw, SchemaConfig
from auranav.validation import is_finite_number


def nominal_speed_mps(config: SchemaConfig) -> float:
    """Return move-robot's straight-line top speed under a preset, in m/s.

    Parameters
    ----------
    config : SchemaConfig
        The preset.

    Returns
    -------
    float
        HEADING law: ``nominal_speed_mps``; THESIS law: ``speed_scale * linear_gain_mps *
        max_length * 1.5`` (full length, no heading error).
    """
    move = config.move_robot
    if move.law is DriveLaw.THESIS:
        return move.speed_scale * move.linear_gain_mps * move.max_length * 1.5
    return move.nominal_speed_mps


def with_speed(config: SchemaConfig, speed_mps: Any, where: str) -> SchemaConfig:
    """Return the preset with move-robot's top speed lowered to ``speed_mps``.

    Parameters
    ----------
    config : SchemaConfig
        The preset.
    speed_mps : float
        New straight-line top speed, in m/s, in (0, :func:`nominal_speed_mps`].
    where : str
        Prefix of the error message (file and robot).

    Returns
    -------
    SchemaConfig
        HEADING law: ``nominal_speed_mps`` replaced; THESIS law: ``speed_scale`` scaled.

    Raises
    ------
    InputError
        The speed is not a number in that range.
    """
    top_mps = nominal_speed_mps(config)
    if not is_finite_number(speed_mps) or not 0 < speed_mps <= top_mps + 1e-12:
        raise InputError(
            f"{where}: 'speed_mps' must be a speed in m/s > 0 and at most the preset's "
            f"nominal {top_mps:g} m/s, got {speed_mps!r}"
        )
    move = config.move_robot
    if move.law is DriveLaw.THESIS:
        move = replace(move, speed_scale=move.speed_scale * speed_mps / top_mps)
    else:
        move = replace(move, nominal_speed_mps=float(speed_mps))
    return replace(config, move_robot=move)
