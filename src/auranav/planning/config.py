"""Typed, validated settings of the planning layer (plan sequencer, mission planner, traffic).

Both are :func:`~auranav.validation.config_model` models, as every other configuration:
construction and ``dataclasses.replace`` validate (a boolean is not a number).
"""

from __future__ import annotations

from auranav.errors import InputError
from auranav.validation import Count, PositiveFloat, config_model


@config_model
class PlanningConfig:
    """Settings of one robot's plan sequencer and of the mission planner.

    Parameters
    ----------
    tick_rate_hz : float
        Rate of the plan sequencer's tick (progress monitoring, traffic requests), in Hz.
    stall_window_s : float
        A robot that moved less than ``stall_distance_m`` within this many seconds, while not
        waiting in a queue or for traffic, is stalled.
    stall_distance_m : float
        Least distance a progressing robot covers within ``stall_window_s``, in metres.
    escape_s : float
        How long the escape behaviour (a noise vector on ``/R/interconnection``) runs.
    escape_speed_mps : float
        Length of the escape noise vector, in m/s.
    escape_period_s : float
        How often the escape behaviour draws and sends a new noise vector, in seconds.
    escapes_per_leg : int
        Escapes tried on one leg before the plan sequencer gives up on it (error state).
    replan_budget : int
        Re-plans the plan sequencer tries after an error before it fails the plan.
    pose_max_age_s : float
        Oldest pose fix the progress monitor accepts, in seconds.
    time_limit_s : float
        Default time limit of a transport order (from when it starts running), in seconds.
    accept_timeout_s : float
        Seconds within which a schema's action server must accept a goal.
    traffic_timeout_s : float
        Timeout of one call of the traffic service, in seconds.
    """

    tick_rate_hz: PositiveFloat = 10.0
    stall_window_s: PositiveFloat = 6.0
    stall_distance_m: PositiveFloat = 0.02
    escape_s: PositiveFloat = 2.0
    escape_speed_mps: PositiveFloat = 0.05
    escape_period_s: PositiveFloat = 0.5
    escapes_per_leg: Count = 1
    replan_budget: Count = 1
    pose_max_age_s: PositiveFloat = 1.0
    time_limit_s: PositiveFloat = 300.0
    accept_timeout_s: PositiveFloat = 1.0
    traffic_timeout_s: PositiveFloat = 0.5


@config_model
class TrafficConfig:
    """Settings of the fleet's traffic manager.

    Parameters
    ----------
    merge_window_m : float
        A robot joining the loop yields to a transit robot up to this far behind the merge
        point (measured along the loop, against the travel direction), in metres.
    merge_ahead_m : float
        ... and to one up to this far past the merge point (still beside the joining robot).
    merge_approach_m : float
        A joining robot asks to merge once it is this close to the gateway tag, in metres;
        farther away it may drive on.
    on_loop_m : float
        A robot whose position is within this distance of the loop's centre line is on it.
    fork_clearance_m : float
        Least distance of a parking spot on the loop from every fork tag, in metres.
    parking_spacing_m : float
        Least distance between two parking spots along the loop, in metres.
    spur_region_margin_m : float
        Margin around a spur's centre line within which a robot counts as inside the spur.
    near_loop_m : float
        Robots within this distance of the loop's centre line are traffic on it (followed,
        advised), metres.
    nominal_speed_mps : float
        The robots' nominal speed (the schema preset's), m/s: what "slow" is measured against.
    body_diameter_m : float
        A robot's diameter, metres (gap = centre distance minus this).
    lane_width_m : float
        Two robots whose offsets from the loop's centre line differ by less than this drive in
        one lane (one follows the other), metres; about a body diameter.
    follow_lookahead_m : float
        How far ahead along the loop the manager looks for the robot to follow, metres.
    headway_m : float
        Centre distance at which a robot follows another at full speed (avoid-obstacle's
        ``follow_free_gap_m`` plus a body diameter), metres: what the loop's capacity is
        counted with (``world check``).
    pass_after_still_s : float
        A leader standing still this long (and not held or queued) may be passed, seconds.
    pass_after_slow_s : float
        A leader with its plan running, slower than ``slow_fraction`` of the nominal speed
        this long with nobody close ahead of it, may be passed, seconds.
    slow_fraction : float
        In (0, 1): "slow" is below this share of the nominal speed.
    pass_clear_behind_m : float
        The passing side is clear when nobody is passing from this far behind the follower ...
    pass_reentry_m : float
        ... to this far past the robot passed, and its own leader is at least this far ahead
        of it (room to get back in), metres.
    passing_offset_m : float
        A robot this far or farther off the loop's centre line is passing, metres.
    advice_rate_hz : float
        How often the manager publishes each robot's ``/R/traffic`` advice.
    wait_for_check_s : float
        Period of the wait-for graph check (cycles are detected and resolved), seconds.
    """

    merge_window_m: PositiveFloat = 0.6
    merge_ahead_m: PositiveFloat = 0.15
    merge_approach_m: PositiveFloat = 0.35
    on_loop_m: PositiveFloat = 0.08
    fork_clearance_m: PositiveFloat = 0.7
    parking_spacing_m: PositiveFloat = 0.3
    spur_region_margin_m: PositiveFloat = 0.08
    near_loop_m: PositiveFloat = 0.2
    nominal_speed_mps: PositiveFloat = 0.1
    body_diameter_m: PositiveFloat = 0.099
    lane_width_m: PositiveFloat = 0.11
    follow_lookahead_m: PositiveFloat = 0.6
    headway_m: PositiveFloat = 0.26
    pass_after_still_s: PositiveFloat = 3.0
    pass_after_slow_s: PositiveFloat = 3.0
    slow_fraction: PositiveFloat = 0.7
    pass_clear_behind_m: PositiveFloat = 0.5
    pass_reentry_m: PositiveFloat = 0.3
    passing_offset_m: PositiveFloat = 0.04
    advice_rate_hz: PositiveFloat = 10.0
    wait_for_check_s: PositiveFloat = 1.0

    def __post_init__(self) -> None:
        if self.slow_fraction >= 1:
            raise InputError(
                f"TrafficConfig.slow_fraction must be in (0, 1), got {self.slow_fraction}"
            )
