"""Typed, validated settings of the simulator: rates, drive limits, noise, collision policy."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from auranav.amiro.ring_sensor import RING_NOISE_SD_TICKS
from auranav.errors import InputError
from auranav.sim.floor_response import FLOOR_GAIN_SPREAD_SD


def _positive(owner: str, **values: float) -> None:
    for key, value in values.items():
        if not (np.isfinite(value) and value > 0):
            raise InputError(f"{owner}: {key} must be a positive number, got {value}")


def _non_negative(owner: str, **values: float) -> None:
    for key, value in values.items():
        if not (np.isfinite(value) and value >= 0):
            raise InputError(f"{owner}: {key} must be a non-negative number, got {value}")


@dataclass(frozen=True)
class RateConfig:
    """Simulated step and sensor rates.

    Parameters
    ----------
    step_s : float
        Kinematic step, in seconds (default 10 ms). The floor sensors are read every step.
    ring_hz, rfid_hz : float
        Update rate of the ring sensors and of the RFID reader, in Hz (default 25).
    tracking_hz : float
        Rate of the tracking fixes ``/R/pose`` and of the tracking log, in Hz (default 15).
    odom_hz : float
        Rate at which the bus driver publishes ``/R/odom``, in Hz (default 50).
    floor_publish_hz : float
        Rate at which the bus driver publishes the floor values, in Hz (default 100, every step).

    Rates are scheduled on the simulated clock: an update is due at the first step at or after
    ``k / rate``, so a rate that is not a whole number of steps (15 Hz at 10 ms) jitters by up to
    one step; every sample carries its true time.
    """

    step_s: float = 0.01
    ring_hz: float = 25.0
    rfid_hz: float = 25.0
    tracking_hz: float = 15.0
    odom_hz: float = 50.0
    floor_publish_hz: float = 100.0

    def __post_init__(self) -> None:
        _positive(
            "rates",
            step_s=self.step_s,
            ring_hz=self.ring_hz,
            rfid_hz=self.rfid_hz,
            tracking_hz=self.tracking_hz,
            odom_hz=self.odom_hz,
            floor_publish_hz=self.floor_publish_hz,
        )
        for key in ("ring_hz", "rfid_hz", "tracking_hz", "odom_hz", "floor_publish_hz"):
            rate = getattr(self, key)
            if rate * self.step_s > 1.0 + 1e-9:
                raise InputError(
                    f"rates: {key} = {rate} Hz is faster than the step of {self.step_s} s "
                    f"(at most {1.0 / self.step_s:g} Hz)"
                )


@dataclass(frozen=True)
class DriveConfig:
    """Limits and dynamics of the differential drive.

    Parameters
    ----------
    max_wheel_speed_mps : float
        Largest wheel surface speed, in m/s (the thesis cites 0.8 m/s top speed). A command
        beyond it is scaled down keeping its curvature.
    max_wheel_accel_mps2 : float
        Largest change of a wheel's speed per second, in m/s^2 (assumed 2.0).
    wheel_lag_s : float
        Time constant of the first-order lag of the wheel speeds behind the command, in seconds
        (assumed 0.03; 0 disables the lag).
    """

    max_wheel_speed_mps: float = 0.8
    max_wheel_accel_mps2: float = 2.0
    wheel_lag_s: float = 0.03

    def __post_init__(self) -> None:
        _positive(
            "drive",
            max_wheel_speed_mps=self.max_wheel_speed_mps,
            max_wheel_accel_mps2=self.max_wheel_accel_mps2,
        )
        _non_negative("drive", wheel_lag_s=self.wheel_lag_s)


@dataclass(frozen=True)
class NoiseConfig:
    """Noise of the sensors, the wheels and the tracking system.

    ``enabled=False`` switches every term off at once (the other fields are then ignored).

    Parameters
    ----------
    enabled : bool
        Master switch.
    ring_sd_ticks : float
        Ring sensor noise sd, ticks (4.6 measured).
    floor : bool
        Floor sensor noise (relative sd per sensor from the measured data).
    floor_gain_spread_sd : float
        Sd of the per-robot, per-sensor floor gain around 1.
    wheel_slip_sd : float
        Sd of the per-step relative slip of each wheel (ground speed / wheel speed - 1).
    wheel_scale_sd : float
        Sd of the per-robot relative error of each true wheel diameter against the nominal one
        (odometry uses the nominal one, so it drifts).
    pose_fix_sd_m, pose_fix_heading_sd_rad : float
        Noise of the tracking fixes ``/R/pose``: position sd (3 mm, like the Teleworkbench's
        cameras) and heading sd (0.01 rad, assumed).
    tracking_log_sd_m : float
        Position noise written into the tracking log (0: the log is the ground truth).
    """

    enabled: bool = True
    ring_sd_ticks: float = RING_NOISE_SD_TICKS
    floor: bool = True
    floor_gain_spread_sd: float = FLOOR_GAIN_SPREAD_SD
    wheel_slip_sd: float = 0.01
    wheel_scale_sd: float = 0.005
    pose_fix_sd_m: float = 0.003
    pose_fix_heading_sd_rad: float = 0.01
    tracking_log_sd_m: float = 0.0

    def __post_init__(self) -> None:
        _non_negative(
            "noise",
            ring_sd_ticks=self.ring_sd_ticks,
            floor_gain_spread_sd=self.floor_gain_spread_sd,
            wheel_slip_sd=self.wheel_slip_sd,
            wheel_scale_sd=self.wheel_scale_sd,
            pose_fix_sd_m=self.pose_fix_sd_m,
            pose_fix_heading_sd_rad=self.pose_fix_heading_sd_rad,
            tracking_log_sd_m=self.tracking_log_sd_m,
        )
        if self.floor_gain_spread_sd > 0.3:
            raise InputError(
                f"noise: floor_gain_spread_sd must be at most 0.3, got {self.floor_gain_spread_sd}"
            )


CollisionPolicy = Literal["stop", "continue"]


@dataclass(frozen=True)
class SimConfig:
    """Everything that configures one simulator.

    Parameters
    ----------
    rates : RateConfig
    drive : DriveConfig
    noise : NoiseConfig
    ring_rays_per_sensor : int
        Rays cast across each ring sensor's cone (odd, so one lies on the axis).
    command_timeout_s : float or None
        Watchdog: a robot that received no command for this long stops (0.3 s); None disables.
    on_collision : {"stop", "continue"}
        ``"stop"``: robots in a collision stop for the rest of the episode (their wheels are
        zeroed and commands ignored) and ``terminated`` becomes true; ``"continue"``: they drive
        on through each other. Either way every collision is reported as an event.
    time_limit_s : float or None
        Simulated time after which ``truncated`` becomes true; None for no limit.
    """

    rates: RateConfig = field(default_factory=RateConfig)
    drive: DriveConfig = field(default_factory=DriveConfig)
    noise: NoiseConfig = field(default_factory=NoiseConfig)
    ring_rays_per_sensor: int = 9
    command_timeout_s: float | None = 0.3
    on_collision: CollisionPolicy = "stop"
    time_limit_s: float | None = None

    def __post_init__(self) -> None:
        if self.ring_rays_per_sensor < 1 or self.ring_rays_per_sensor % 2 == 0:
            raise InputError(
                "ring_rays_per_sensor must be a positive odd integer, "
                f"got {self.ring_rays_per_sensor}"
            )
        if self.command_timeout_s is not None:
            _positive("sim", command_timeout_s=self.command_timeout_s)
        if self.time_limit_s is not None:
            _positive("sim", time_limit_s=self.time_limit_s)
        if self.on_collision not in ("stop", "continue"):
            raise InputError(
                f"on_collision must be 'stop' or 'continue', got {self.on_collision!r}"
            )
