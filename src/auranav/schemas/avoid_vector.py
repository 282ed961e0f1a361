"""avoid-obstacle's vector (thesis eq. 6.1): front ring readings scale fixed vectors.

Robot frame (x forward, y left). A reading on sensor 3 (FRONT_LEFT, +22.5 deg) pushes along
-phi_inner (forward right), sensor 4 (FRONT_RIGHT) along +phi_inner (forward left), sensor 2
(LEFT_FRONT) along -phi_outer and sensor 5 (RIGHT_FRONT) along +phi_outer. With
alpha_4 = 1.5 alpha_3 an obstacle dead ahead (3 and 4 equal) gives a net push to the left:
the robot evades towards v_4 and v_5, as the thesis intends. The forward vector v_f keeps the
robot moving; the robot-frame forward component of the result is never negative (the outer
vectors point backwards for phi_outer > 90 deg, which must not reverse the robot).

A committed side (not the thesis's; ``config.commit_side``, see :class:`PassingSide`) turns
v_3 and v_4 both to that side: an obstacle a little left of the line, where alpha_4 = 1.5
alpha_3 is cancelled by sensor 3 reading it nearer than sensor 4, then still pushes the robot
round it instead of leaving it to run on head-on.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from auranav.amiro.ring_sensor import ring_distance_at
from auranav.schemas.config import FRONT_RING_SENSORS, AvoidObstacleConfig
from auranav.schemas.planar import rotate

_DIRECTION_SIGN = {2: -1.0, 3: -1.0, 4: 1.0, 5: 1.0}
_FRONT_PAIR = (3, 4)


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
    ring_ticks: Sequence[float], config: AvoidObstacleConfig, side: float = 0.0
) -> tuple[float, float]:
    """Return the avoid-obstacle vector in the robot frame.

    Parameters
    ----------
    ring_ticks : sequence of 8 float
        Raw ring readings, index 0..7.
    config : AvoidObstacleConfig
        Gains, angles, forward vector, normalisation.
    side : float
        0: eq. 6.1 as it is. +1 (left) or -1 (right): v_3 and v_4 both point to that side,
        at +-phi_inner (a committed side, :class:`PassingSide`); v_2, v_5 and v_f unchanged.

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
        if index in _FRONT_PAIR:
            angle = config.phi_inner_rad * (side if side else _DIRECTION_SIGN[index])
        else:
            angle = config.phi_outer_rad * _DIRECTION_SIGN[index]
        x += alpha_mps * activation * math.cos(angle)
        y += alpha_mps * activation * math.sin(angle)
    return (max(0.0, x), y)


def avoid_vector_world(
    ring_ticks: Sequence[float],
    heading_rad: float,
    config: AvoidObstacleConfig,
    side: float = 0.0,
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
    side : float
        0, or a committed side (+1 left, -1 right); see :func:`avoid_vector_robot`.

    Returns
    -------
    tuple of float
        (x, y) in m/s, world frame.
    """
    forward, left = avoid_vector_robot(ring_ticks, config, side)
    return rotate(forward, left, heading_rad)


class PassingSide:
    """The side avoid-obstacle passes an obstacle on, chosen once and kept (hysteresis).

    Free (0) until the front pair's activation ``max(a_3, a_4)`` first reaches
    ``config.commit_activation``; then committed to the side eq. 6.1's own vector points to at
    that moment (+1 left, -1 right; left when it points straight ahead, the thesis's
    preference). Free again once every front ring sensor (2-5) has read nothing (activation
    0) for ``config.commit_release_s``. With ``config.commit_side`` false it is always free.

    Parameters
    ----------
    config : AvoidObstacleConfig
        Activation to commit at, clear time to release, on/off.
    """

    def __init__(self, config: AvoidObstacleConfig) -> None:
        self.config = config
        self.side = 0.0
        self._clear_since_s: float | None = None

    def reset(self) -> None:
        """Free (a fresh start)."""
        self.side = 0.0
        self._clear_since_s = None

    def update(self, ring_ticks: Sequence[float], now_s: float) -> float:
        """Feed one ring reading; return the side: 0 (free), +1 (left) or -1 (right).

        Parameters
        ----------
        ring_ticks : sequence of 8 float
            Raw ring readings, index 0..7.
        now_s : float
            Time of the reading, in seconds.

        Returns
        -------
        float
            The side to pass on after this reading.
        """
        cfg = self.config
        if not cfg.commit_side:
            return 0.0
        if self.side == 0.0:
            front = max(ring_activation(ring_ticks[i], cfg) for i in _FRONT_PAIR)
            if front >= cfg.commit_activation:
                self.side = 1.0 if avoid_vector_robot(ring_ticks, cfg)[1] >= 0.0 else -1.0
                self._clear_since_s = None
            return self.side
        if any(ring_activation(ring_ticks[i], cfg) > 0.0 for i in FRONT_RING_SENSORS):
            self._clear_since_s = None
        elif self._clear_since_s is None:
            self._clear_since_s = now_s
        elif now_s - self._clear_since_s >= cfg.commit_release_s:
            self.reset()
        return self.side
