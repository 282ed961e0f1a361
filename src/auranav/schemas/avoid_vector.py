"""avoid-obstacle's vector (thesis eq. 6.1): front ring readings scale fixed vectors.

Robot frame (x forward, y left). A reading on sensor 3 (FRONT_LEFT, +22.5 deg) pushes along
-phi_inner (forward right), sensor 4 (FRONT_RIGHT) along +phi_inner (forward left), sensor 2
(LEFT_FRONT) along -phi_outer and sensor 5 (RIGHT_FRONT) along +phi_outer. With
alpha_4 = 1.5 alpha_3 an obstacle dead ahead (3 and 4 equal) gives a net push to the left:
the robot evades towards v_4 and v_5, as the thesis intends. The forward vector v_f keeps the
robot moving; the robot-frame forward component of the result is never negative (the outer
vectors point backwards for phi_outer > 90 deg, which must not reverse the robot).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from auranav.amiro.ring_sensor import ring_distance_at
from auranav.schemas.config import AvoidObstacleConfig
from auranav.schemas.planar import rotate

_DIRECTION_SIGN = {2: -1.0, 3: -1.0, 4: 1.0, 5: 1.0}


def ring_activation(ticks: float, config: AvoidObstacleConfig) -> float:
    """Return the normalised activation of one reading, in [0, 1] (never negative).

    Parameters
    ----------
    ticks : float
        Raw ring reading.
    config : AvoidObstacleConfig
        Offset and full scale.

    Returns
    -------
    float
        ``clip((ticks - offset) / (full_scale - offset), 0, 1)``; with
        ``config.linear_in_distance`` the same in distances on the fitted response:
        ``clip((d_offset - d) / (d_offset - d_full), 0, 1)``.
    """
    value = float(ticks)
    if value <= config.offset_ticks:
        return 0.0
    if value >= config.full_scale_ticks:
        return 1.0
    if config.linear_in_distance:
        far_m, near_m = config.offset_distance_m, config.full_scale_distance_m
        return (far_m - ring_distance_at(value)) / (far_m - near_m)
    return (value - config.offset_ticks) / (config.full_scale_ticks - config.offset_ticks)


def avoid_vector_robot(
    ring_ticks: Sequence[float], config: AvoidObstacleConfig
) -> tuple[float, float]:
    """Return the avoid-obstacle vector in the robot frame.

    Parameters
    ----------
    ring_ticks : sequence of 8 float
        Raw ring readings, index 0..7.
    config : AvoidObstacleConfig
        Gains, angles, forward vector, normalisation.

    Returns
    -------
    tuple of float
        (forward, left) in m/s; forward >= 0.
    """
    if len(ring_ticks) != 8:
        raise ValueError(f"ring values must have 8 entries, got {len(ring_ticks)}")
    x, y = config.forward_mps, 0.0
    for index, alpha_mps in config.alphas_mps.items():
        activation = ring_activation(ring_ticks[index], config)
        if activation == 0.0:
            continue
        angle = config.phi_inner_rad if index in (3, 4) else config.phi_outer_rad
        angle *= _DIRECTION_SIGN[index]
        x += alpha_mps * activation * math.cos(angle)
        y += alpha_mps * activation * math.sin(angle)
    return (max(0.0, x), y)


def avoid_vector_world(
    ring_ticks: Sequence[float], heading_rad: float, config: AvoidObstacleConfig
) -> tuple[float, float]:
    """Return the avoid-obstacle vector in the world frame.

    Parameters
    ----------
    ring_ticks : sequence of 8 float
        Raw ring readings, index 0..7.
    heading_rad : float
        Robot heading, in radians.
    config : AvoidObstacleConfig
        Gains, angles, forward vector, normalisation.

    Returns
    -------
    tuple of float
        (x, y) in m/s, world frame.
    """
    forward, left = avoid_vector_robot(ring_ticks, config)
    return rotate(forward, left, heading_rad)
