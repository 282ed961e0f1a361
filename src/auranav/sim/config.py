"""Typed, validated settings of the simulator: rates, drive limits, noise, collision policy."""

from __future__ import annotations

from dataclasses import field
from typing import Literal

from auranav.amiro.ring_sensor import RING_NOISE_SD_TICKS
from auranav.errors import InputError
from auranav.sim.floor_response import FLOOR_GAIN_SPREAD_SD
from auranav.validation import Flag, NonNegativeFloat, PositiveFloat, StrictInt, config_model


@config_model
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

    step_s: PositiveFloat = 0.01
    ring_hz: PositiveFloat = 25.0
    rfid_hz: PositiveFloat = 25.0
    tracking_hz: PositiveFloat = 15.0
    odom_hz: PositiveFloat = 50.0
    floor_publish_hz: PositiveFloat = 100.0

    def __post_init__(self) -> None:
        for key in ("ring_hz", "rfid_hz", "tracking_hz", "odom_hz", "floor_publish_hz"):
            rate = getattr(self, key)
            if rate * self.step_s > 1.0 + 1e-9:
                raise InputError(
                    f"{key} = {rate:g} Hz is faster than the step of {self.step_s} s "
                    f"(at most {1.0 / self.step_s:g} Hz)"
                )


@config_model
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

    max_wheel_speed_mps: PositiveFloat = 0.8
    max_wheel_accel_mps2: PositiveFloat = 2.0
    wheel_lag_s: NonNegativeFloat = 0.03


@config_model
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

    enabled: Flag = True
    ring_sd_ticks: NonNegativeFloat = RING_NOISE_SD_TICKS
    floor: Flag = True
    floor_gain_spread_sd: NonNegativeFloat = FLOOR_GAIN_SPREAD_SD
    wheel_slip_sd: NonNegativeFloat = 0.01
    wheel_scale_sd: NonNegativeFloat = 0.005
    pose_fix_sd_m: NonNegativeFloat = 0.003
    pose_fix_heading_sd_rad: NonNegativeFloat = 0.01
    tracking_log_sd_m: NonNegativeFloat = 0.0

    def __post_init__(self) -> None:
        if self.floor_gain_spread_sd > 0.3:
            raise InputError(
                f"noise: floor_gain_spread_sd must be at most 0.3, got {self.floor_gain_spread_sd}"
            )


CollisionPolicy = Literal["stop", "continue"]


@config_model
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
    ring_rays_per_sensor: StrictInt = 9
    command_timeout_s: PositiveFloat | None = 0.3
    on_collision: CollisionPolicy = "stop"
    time_limit_s: PositiveFloat | None = None

    def __post_init__(self) -> None:
        if self.ring_rays_per_sensor < 1 or self.ring_rays_per_sensor % 2 == 0:
            raise InputError(
                "ring_rays_per_sensor must be a positive odd integer, "
                f"got {self.ring_rays_per_sensor}"
            )
