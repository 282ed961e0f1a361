"""move-robot's split of the summed motor action into a drive command (v, omega).

Two laws (``DriveLaw``): the thesis's formula, reproduced exactly, and our heading law, which
turns on the spot when facing away and never pushes forward off the line.
"""

from __future__ import annotations

import math

from auranav.schemas.config import DriveLaw, MoveRobotConfig
from auranav.schemas.planar import wrap_angle

_HALF_PI = math.pi / 2.0


def _clamp(value: float, limit: float) -> float:
    return max(-limit, min(limit, value))


def split_drive(
    sum_x_mps: float,
    sum_y_mps: float,
    heading_rad: float,
    config: MoveRobotConfig,
    *,
    curvature_per_m: float = 0.0,
) -> tuple[float, float]:
    """Return the drive command for a summed motor action.

    Parameters
    ----------
    sum_x_mps, sum_y_mps : float
        Sum of the motor actions in the window, world frame, in m/s.
    heading_rad : float
        Current heading estimate of the robot, in radians.
    config : MoveRobotConfig
        Law, gains and limits.
    curvature_per_m : float
        Path curvature at the robot (1/m, positive to the left); used by the HEADING law with
        ``curvature_feedforward``.

    Returns
    -------
    tuple of float
        ``(v_mps, omega_radps)``: translational and rotational speed, within the limits.
        A zero sum gives (0, 0).

    Notes
    -----
    THESIS: with ``L = min(|sum| / action_unit, max_length)`` and the heading error ``dphi``
    clamped to [-pi/2, pi/2], ``v = speed_scale * linear_gain * L * (1.5 - |dphi|/(pi/2))`` and
    ``omega = angular_gain * dphi * (1.75 - |dphi|/(pi/2))``.

    HEADING: ``v = min(|sum|, v_nom) * max(0, cos dphi)`` and
    ``omega = k * dphi + v * kappa`` (dphi wrapped to [-pi, pi)).
    """
    length_mps = math.hypot(sum_x_mps, sum_y_mps)
    if length_mps == 0.0:
        return (0.0, 0.0)
    error_rad = wrap_angle(math.atan2(sum_y_mps, sum_x_mps) - heading_rad)
    if config.law is DriveLaw.THESIS:
        units = min(length_mps / config.action_unit_mps, config.max_length)
        dphi = _clamp(error_rad, _HALF_PI)
        ratio = abs(dphi) / _HALF_PI
        v_mps = config.speed_scale * config.linear_gain_mps * units * (1.5 - ratio)
        omega_radps = config.angular_gain_radps * dphi * (1.75 - ratio)
    else:
        v_mps = min(length_mps, config.nominal_speed_mps) * max(0.0, math.cos(error_rad))
        omega_radps = config.heading_gain_per_s * error_rad
        if config.curvature_feedforward:
            omega_radps += v_mps * curvature_per_m
    # _clamp inlined (this runs on every drive command): the same values
    limit = config.max_speed_mps
    v_mps = -limit if v_mps < -limit else limit if v_mps > limit else v_mps
    limit = config.max_turn_radps
    omega_radps = -limit if omega_radps < -limit else limit if omega_radps > limit else omega_radps
    return (v_mps, omega_radps)
