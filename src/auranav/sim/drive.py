"""Differential drive of the AMiRo: command -> wheel speeds (limits, lag) -> exact pose update."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from auranav.sim.config import DriveConfig

FloatArray = NDArray[np.float64]
_COS_SIN_PHASE = np.array([0.0, np.pi / 2])
_maximum = np.maximum.reduce  # the ufunc's own reduce: no Python wrapper per call


def peak_abs(values: FloatArray) -> float:
    """Return the largest absolute value of a non-empty array (one reduce, no wrapper).

    Parameters
    ----------
    values : float64 array
        Any shape, at least one element.

    Returns
    -------
    float
    """
    return float(_maximum(np.abs(values), axis=None))


def wheel_targets(
    speed_mps: FloatArray, turn_rate_radps: FloatArray, *, wheel_base_m: float, max_wheel_mps: float
) -> FloatArray:
    """Return the wheel speeds that realise (v, omega), scaled down to the speed limit.

    Parameters
    ----------
    speed_mps, turn_rate_radps : (N,) float64 arrays
        Commanded forward speed (m/s) and turn rate (rad/s, counter-clockwise).
    wheel_base_m : float
        Distance between the wheels, in metres.
    max_wheel_mps : float
        Largest wheel speed, in m/s; a faster pair is scaled by one factor (same curvature).

    Returns
    -------
    (N, 2) float64 array
        (left, right) wheel surface speeds in m/s.
    """
    half = 0.5 * wheel_base_m * turn_rate_radps
    wheels = np.empty((speed_mps.shape[0], 2))
    np.subtract(speed_mps, half, out=wheels[:, 0])
    np.add(speed_mps, half, out=wheels[:, 1])
    if wheels.size and peak_abs(wheels) > max_wheel_mps:
        peak = np.abs(wheels).max(axis=1)
        wheels *= (max_wheel_mps / np.maximum(peak, max_wheel_mps))[:, None]
    return wheels


def advance_wheels(
    wheels_mps: FloatArray, target_mps: FloatArray, step_s: float, drive: DriveConfig
) -> tuple[FloatArray, FloatArray]:
    """Advance the wheel speeds by one step of first-order lag and acceleration limit.

    The lag ``w(t) = w* + (w0 - w*) exp(-t / tau)`` is integrated exactly; where the change over
    the step would exceed ``max_wheel_accel_mps2 * step_s`` the wheel ramps linearly instead.

    Parameters
    ----------
    wheels_mps, target_mps : (N, 2) float64 arrays
        Wheel speeds at the start of the step and their targets, in m/s.
    step_s : float
        Step length, in seconds.
    drive : DriveConfig
        Lag time constant and acceleration limit.

    Returns
    -------
    end_mps, mean_mps : (N, 2) float64 arrays
        Wheel speeds at the end of the step and their mean over the step (the exact distance
        each wheel rolls, divided by ``step_s``).
    """
    delta = target_mps - wheels_mps
    max_change = drive.max_wheel_accel_mps2 * step_s
    if drive.wheel_lag_s > 0.0:
        decay = math.exp(-step_s / drive.wheel_lag_s)
        end = target_mps - delta * decay
        mean = target_mps - delta * ((drive.wheel_lag_s / step_s) * (1.0 - decay))
        change = 1.0 - decay  # |end - start| = |delta| * change
    else:
        end = target_mps.copy()
        mean = target_mps.copy()
        change = 1.0
    if delta.size and peak_abs(delta) * change > max_change:
        limited = np.abs(delta) * change > max_change
        ramp_end = wheels_mps + np.clip(delta, -max_change, max_change)
        end = np.where(limited, ramp_end, end)
        mean = np.where(limited, 0.5 * (wheels_mps + ramp_end), mean)
    return end, mean


def integrate_arc(
    pose: FloatArray, speed_mps: FloatArray, turn_rate_radps: FloatArray, step_s: float
) -> FloatArray:
    """Return poses after driving (v, omega) constantly for one step (exact arc).

    Uses the chord form ``x += v dt sinc(w dt / 2) cos(theta + w dt / 2)`` (same for y with
    sin), which is the exact circular arc and the exact straight line for ``w = 0``.

    Parameters
    ----------
    pose : (..., 3) float64 array
        (x_m, y_m, heading_rad) at the start of the step.
    speed_mps, turn_rate_radps : (...) float64 arrays
        Constant forward speed and turn rate over the step.
    step_s : float
        Step length, in seconds.

    Returns
    -------
    (..., 3) float64 array
        New poses; heading wrapped to (-pi, pi].
    """
    dtheta = turn_rate_radps * step_s
    half = 0.5 * dtheta
    ratio = np.divide(np.sin(half), half, out=np.ones(half.shape), where=half != 0.0)
    chord = (speed_mps * step_s) * ratio
    # (cos, sin) of the chord direction in one call: cos(a - pi/2) = sin(a)
    along = np.cos((pose[..., 2] + half)[..., None] - _COS_SIN_PHASE)
    out = np.empty(pose.shape)
    np.add(pose[..., :2], chord[..., None] * along, out=out[..., :2])
    heading = pose[..., 2] + dtheta
    if heading.size and peak_abs(heading) > np.pi:
        heading = wrap_angle(heading)
    out[..., 2] = heading
    return out


def wrap_angle(angle_rad: FloatArray) -> FloatArray:
    """Return angles wrapped to (-pi, pi].

    Parameters
    ----------
    angle_rad : float64 array
        Angles in radians.

    Returns
    -------
    float64 array
        Same shape.
    """
    return np.pi - np.mod(np.pi - angle_rad, 2.0 * np.pi)
