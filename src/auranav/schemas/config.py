"""Typed, validated configuration of the schemas, with the presets ``thesis`` and ``default``.

``thesis`` reproduces the original's gains (DESIGN.md section 4): its dimensionless vector
lengths become speeds through ``THESIS_ACTION_UNIT_MPS`` (0.05 m/s per unit). ``default`` is our
own: the heading-law move-robot, hysteresis on wait-for-obstacle, thresholds re-derived for the
fitted real ring response (``ring_response``), odometry carrying the pose between fixes.

Ring thresholds (wait-for-obstacle): the original stopped at 20000 ticks on sensors 3 and 4,
about 0.17 m with Gazebo's linear mock-up; on the real fitted response 20000 ticks is 6.9 mm, and
0.17 m gives only 16 ticks (3.5 noise sd of 4.6 ticks), too weak to trust. We stop at 0.10 m
(78 ticks, 17 sd) and release at 0.12 m (49 ticks); the 29-tick gap is 6 sd, so noise does not
chatter. avoid-obstacle: the original's offset 14000 is 8.2 mm on the real response, i.e. it
would never react; the default counts readings from 0.18 m (13 ticks, 2.8 noise sd) and
saturates at 0.05 m (361 ticks), linear in distance between them.

avoid-obstacle's default gains were tuned on the simulator (a radius 3-5 cm obstacle at every
lateral offset from -6 to +8 cm of the transit loop's centre line, 0.15 m band, 0.1 m/s):
alpha_2 = 0.12 m/s (so alpha_4 = 0.27 m/s), phi_inner = 1.0 rad (57 deg; phi_outer 143 deg),
v_f = 0.02 m/s, and stay-on-path yielding half its pull while something is near. With the
thesis's 45 deg the inner vectors push forward so much that an obstacle met at the balance of
the two sides (about 2 cm left of the line, where alpha_4 = 1.5 alpha_3 is cancelled by the
obstacle's offset) is driven into; a stronger alpha makes the robot spin on the spot; without
the yield the pull near the band edge (0.15 m/s at 0.12 m) is stronger than the outer vector
and presses the robot sideways into the obstacle it passes.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import field, fields
from enum import Enum
from typing import Any

from auranav.amiro.ring_sensor import RING_MAX_TICKS, ring_distance_at, ring_ticks_at
from auranav.errors import InputError
from auranav.validation import (
    Flag,
    NonNegativeFloat,
    PositiveFloat,
    StrictInt,
    config_model,
    validate,
)

THESIS_ACTION_UNIT_MPS = 0.05
"""Speed of one dimensionless unit of the original's motor actions, in m/s."""

FRONT_RING_SENSORS = (2, 3, 4, 5)
"""LEFT_FRONT, FRONT_LEFT, FRONT_RIGHT, RIGHT_FRONT."""


@config_model
class PerceptionConfig:
    """Ages and the pose source of the perceptual schemas.

    Parameters
    ----------
    max_ring_age_s, max_floor_age_s, max_rfid_age_s, max_odom_age_s, max_fix_age_s : float
        Largest allowed age of the latest message, in seconds of bus time; older is a fault.
    odometry_between_fixes : bool
        If True, "get pose" composes the latest odometry with the odom->map offset stored at the
        last tracking fix; if False it returns the last fix as it is (the thesis).
    fix_weight : float
        In (0, 1]: how far each new fix moves the stored offset (1 = jump to the fix).
    """

    max_ring_age_s: PositiveFloat = 0.25
    max_floor_age_s: PositiveFloat = 0.25
    max_rfid_age_s: PositiveFloat = 0.5
    max_odom_age_s: PositiveFloat = 0.2
    max_fix_age_s: PositiveFloat = 0.5
    odometry_between_fixes: Flag = True
    fix_weight: PositiveFloat = 0.35

    def __post_init__(self) -> None:
        if self.fix_weight > 1:
            raise InputError(
                f"PerceptionConfig.fix_weight must be in (0, 1], got {self.fix_weight}"
            )


class DriveLaw(Enum):
    """How move-robot splits the summed vector into (v, omega)."""

    THESIS = "thesis"
    """Original formula: v ~ |v| (1.5 - |dphi|/(pi/2)), omega ~ dphi (1.75 - |dphi|/(pi/2))."""
    HEADING = "heading"
    """v = min(|sum|, v_nom) max(0, cos dphi); omega = k dphi + v kappa, limited."""


@config_model
class MoveRobotConfig:
    """move-robot: the window, the command rate and the drive law.

    Parameters
    ----------
    window_s : float
        Age up to which the last motor action of each sender counts, in seconds (thesis 0.04).
    period_s : float
        Period of the drive commands, in seconds.
    law : DriveLaw
        The split of the summed vector into (v, omega).
    action_unit_mps : float
        THESIS law: speed of one dimensionless unit of the sum, in m/s (0.05).
    max_length : float
        THESIS law: clamp of the dimensionless length |v| (1.5).
    linear_gain_mps : float
        THESIS law: linear factor, in m/s (0.05).
    angular_gain_radps : float
        THESIS law: angular factor, in rad/s (1.0).
    speed_scale : float
        THESIS law: extra factor on the linear speed, so a benchmark can raise it (1.0).
    nominal_speed_mps : float
        HEADING law: v_nom, the saturation of the translational speed, in m/s.
    heading_gain_per_s : float
        HEADING law: k in omega = k dphi + v kappa, in 1/s.
    curvature_feedforward : bool
        HEADING law: add v kappa with the path curvature published by move-to-target.
    max_speed_mps, max_turn_radps : float
        Limits of |v| and |omega| for both laws.
    """

    window_s: PositiveFloat = 0.04
    period_s: PositiveFloat = 0.01
    law: DriveLaw = DriveLaw.HEADING
    action_unit_mps: PositiveFloat = THESIS_ACTION_UNIT_MPS
    max_length: PositiveFloat = 1.5
    linear_gain_mps: PositiveFloat = 0.05
    angular_gain_radps: PositiveFloat = 1.0
    speed_scale: PositiveFloat = 1.0
    nominal_speed_mps: PositiveFloat = 0.1
    heading_gain_per_s: PositiveFloat = 4.0
    curvature_feedforward: Flag = True
    max_speed_mps: PositiveFloat = 0.8
    max_turn_radps: PositiveFloat = 4.0


@config_model
class WaitForObstacleConfig:
    """wait-for-obstacle: which ring sensors, the two thresholds and the hold time.

    Parameters
    ----------
    sensors : tuple of int
        Ring sensor indices watched (0..7).
    stop_ticks : float
        A reading at or above this on any watched sensor stops everyone (factor 0).
    release_ticks : float
        All watched readings below this (and ``min_hold_s`` passed) release (factor 1);
        must be <= ``stop_ticks`` (equal: no hysteresis, the thesis).
    min_hold_s : float
        Shortest stop, in seconds, before a release is allowed.
    period_s : float
        Tick period, in seconds.
    """

    sensors: tuple[StrictInt, ...] = FRONT_RING_SENSORS
    stop_ticks: PositiveFloat = field(default_factory=lambda: float(round(ring_ticks_at(0.10))))
    release_ticks: PositiveFloat = field(default_factory=lambda: float(round(ring_ticks_at(0.12))))
    min_hold_s: NonNegativeFloat = 0.2
    period_s: PositiveFloat = 0.04

    def __post_init__(self) -> None:
        if not self.sensors or any(s not in range(8) for s in self.sensors):
            raise InputError(
                f"WaitForObstacleConfig.sensors must be ring indices 0..7, got {self.sensors}"
            )
        if self.release_ticks > self.stop_ticks:
            raise InputError(
                "WaitForObstacleConfig.release_ticks must be <= stop_ticks, got "
                f"{self.release_ticks} > {self.stop_ticks}"
            )


@config_model
class AvoidObstacleConfig:
    """avoid-obstacle (eq. 6.1): gains, angles, forward vector and the reading normalisation.

    The ratios are the thesis's: alpha_3 = 1.5 alpha_2, alpha_4 = 1.5 alpha_3, alpha_5 = alpha_2,
    and phi_outer = 2.5 phi_inner. The last-resort guard (``stop_distance_m``, ...) is not the
    thesis's; it is on in both presets, since no preset may let a robot collide.

    Parameters
    ----------
    alpha_2_mps : float
        Length of v_2 at full activation, in m/s (thesis: 15 units = 0.75 m/s).
    phi_inner_rad : float
        Angle of v_3 (-phi_inner) and v_4 (+phi_inner) from the robot's forward axis.
    forward_mps : float
        Length of the constant forward vector v_f, in m/s (thesis: 0.05 units).
    offset_ticks : float
        Readings at or below this count as zero (never negative).
    full_scale_ticks : float
        Reading of full activation 1.
    linear_in_distance : bool
        False (the thesis): activation = clip((r - offset)/(full - offset), 0, 1), linear in
        the raw reading r. True: the reading, the offset and the full scale are first turned
        into distances with the fitted response (``ring_distance_at``), and the activation is
        linear in the distance: clip((d_offset - d)/(d_offset - d_full), 0, 1). The thesis's
        Gazebo mock-up was linear in distance, so its ``ring(i)/max`` grew linearly as an
        obstacle came closer; on the real inverse-square response a tick-linear activation is
        nearly 0 until a few centimetres and then saturates, too late to steer round.
    path_yield : float
        In [0, 1): while the front sensors see something, stay-on-path's output is scaled by
        ``1 - path_yield * max(a_2, ..., a_5)`` (a factor on the thesis's *Feedback* topic), so
        its pull back to the line, strongest near the band edge, does not push the robot into
        the obstacle it is passing; 0 sends no factor (the thesis, and the default: with the
        committed side the robot keeps clear of what it passes without it, and a yield lets a
        robot behind a slow one drift out of the band before it is alongside;
        ``tests/scenario/test_overtaking.py`` holds the measured cases). The band check of
        stay-on-path is not scaled: leaving the band still stops the robot.
    stop_distance_m : float
        Last-resort guard: a reading of any ``guard_sensors`` at or above the fitted response
        at this distance stops the robot (an INTERRUPT to move-robot), whatever the vectors
        say; 0 switches the guard off.
    release_distance_m : float
        The guard lets go when every guard reading is below the response at this distance
        (hysteresis; > ``stop_distance_m``).
    guard_sensors : tuple of int
        Ring sensors watched with ``stop_distance_m`` (the front pair 3 and 4).
    side_stop_distance_m, side_release_distance_m : float
        The same for the side sensors 2 and 5 (0 switches them off): a robot pressed sideways
        into what it passes (the stay-on-path pull near the band edge against the outer
        vector) stops too. Closer than the front pair's: a normal pass keeps more side
        clearance than this, and a surface dead ahead reads weaker on 3 and 4 (22.5 deg off
        their axes) than it is close, so the front pair needs the margin.
    blocked_timeout_s, blocked_distance_m : float
        Blocked: the front sensors see something (or the guard holds the robot) and the robot
        moved less than ``blocked_distance_m`` in ``blocked_timeout_s`` while nobody inhibits
        avoid-obstacle (a traffic hold is a wait, not a blockage); the schema then fails with
        "blocked". The timeout is shorter than the plan sequencer's stall window, so the
        reason is the blockage, not a stall.
    commit_side : bool
        Not the thesis's (False in the thesis preset): once the front pair's activation
        reaches ``commit_activation`` the robot commits to the side eq. 6.1 then points to and
        v_3 and v_4 both push to it until the front (2-5) has read nothing for
        ``commit_release_s`` (:class:`~auranav.schemas.avoid_vector.PassingSide`). About 1-2
        cm left of the line alpha_4 = 1.5 alpha_3 is cancelled by the obstacle's offset;
        without a committed side the two vectors cancel there and the robot runs on head-on
        until the guard stops it. With it, obstacles from 4 cm right to 5 cm left of the loop
        line are passed on one side (``tests/scenario/test_overtaking.py`` checks clearance
        and offset across the loop).
    commit_activation : float
        In (0, 1]: front-pair activation at which the side is chosen (late enough that the
        side eq. 6.1 points to says where the obstacle is, not the reading noise).
    commit_release_s : float
        Seconds of clear front readings after which the side is free again.
    follow : bool
        Other robots are traffic: with a fresh ``/R/traffic`` advice that does not allow a pass
        (:class:`~auranav.schemas.traffic_advice.TrafficAdvice`), the schema does not steer
        round what is ahead but follows it: it scales every schema's output (factor on
        ``/R/feedback`` from sender ``following``) by
        ``clip((gap - follow_stop_gap_m) / (follow_free_gap_m - follow_stop_gap_m), 0, 1)``, the
        gap being the nearer of the front pair's reading and the advice's gap along the loop.
        Without an advice (no traffic manager) it steers round everything.
    follow_stop_gap_m : float
        Free gap (surface to surface) at which a follower stands, metres.
    follow_free_gap_m : float
        Free gap from which a follower drives at full speed, metres (inside the ring's range).
    advice_max_age_s : float
        Oldest advice that counts, seconds.
    period_s : float
        Tick period, in seconds.
    """

    alpha_2_mps: PositiveFloat = 0.12
    phi_inner_rad: PositiveFloat = 1.0
    forward_mps: NonNegativeFloat = 0.02
    offset_ticks: NonNegativeFloat = field(
        default_factory=lambda: float(round(ring_ticks_at(0.18)))
    )
    full_scale_ticks: PositiveFloat = field(
        default_factory=lambda: float(round(ring_ticks_at(0.05)))
    )
    linear_in_distance: Flag = True
    path_yield: NonNegativeFloat = 0.0
    stop_distance_m: NonNegativeFloat = 0.02
    release_distance_m: PositiveFloat = 0.03
    guard_sensors: tuple[StrictInt, ...] = (3, 4)
    side_stop_distance_m: NonNegativeFloat = 0.012
    side_release_distance_m: PositiveFloat = 0.02
    blocked_timeout_s: PositiveFloat = 4.0
    blocked_distance_m: PositiveFloat = 0.02
    commit_side: Flag = True
    commit_activation: PositiveFloat = 0.3
    commit_release_s: PositiveFloat = 0.5
    follow: Flag = True
    follow_stop_gap_m: PositiveFloat = 0.07
    follow_free_gap_m: PositiveFloat = 0.16
    advice_max_age_s: PositiveFloat = 0.5
    period_s: PositiveFloat = 0.01

    def __post_init__(self) -> None:
        if self.follow_free_gap_m <= self.follow_stop_gap_m:
            raise InputError(
                "AvoidObstacleConfig.follow_free_gap_m must exceed follow_stop_gap_m, got "
                f"{self.follow_free_gap_m} <= {self.follow_stop_gap_m}"
            )
        if self.full_scale_ticks <= self.offset_ticks:
            raise InputError(
                "AvoidObstacleConfig.full_scale_ticks must exceed offset_ticks, got "
                f"{self.full_scale_ticks} <= {self.offset_ticks}"
            )
        if self.phi_inner_rad * 2.5 >= math.pi:
            raise InputError(
                f"AvoidObstacleConfig.phi_inner_rad must be < pi/2.5, got {self.phi_inner_rad}"
            )
        if self.path_yield >= 1:
            raise InputError(
                f"AvoidObstacleConfig.path_yield must be in [0, 1), got {self.path_yield}"
            )
        for prefix in ("", "side_"):
            stop, release = (
                getattr(self, f"{prefix}stop_distance_m"),
                getattr(self, f"{prefix}release_distance_m"),
            )
            if release <= stop:
                raise InputError(
                    f"AvoidObstacleConfig.{prefix}release_distance_m must exceed "
                    f"{prefix}stop_distance_m, got {release} <= {stop}"
                )
        if self.commit_activation > 1:
            raise InputError(
                "AvoidObstacleConfig.commit_activation must be in (0, 1], got "
                f"{self.commit_activation}"
            )
        if not self.guard_sensors or any(s not in range(8) for s in self.guard_sensors):
            raise InputError(
                "AvoidObstacleConfig.guard_sensors must be ring indices 0..7, got "
                f"{self.guard_sensors}"
            )

    @property
    def alphas_mps(self) -> dict[int, float]:
        """Lengths alpha_i of the four vectors at full activation, by ring index, in m/s."""
        a2 = self.alpha_2_mps
        a3 = 1.5 * a2
        return {2: a2, 3: a3, 4: 1.5 * a3, 5: a2}

    @property
    def phi_outer_rad(self) -> float:
        """Angle of v_2 (-phi_outer) and v_5 (+phi_outer): 2.5 phi_inner."""
        return 2.5 * self.phi_inner_rad

    @property
    def guards(self) -> tuple[WaitForObstacleConfig, ...]:
        """The guard's stop/release latches (front pair, sides; no hold time); () when off."""
        out = []
        for sensors, stop_m, release_m in (
            (self.guard_sensors, self.stop_distance_m, self.release_distance_m),
            ((2, 5), self.side_stop_distance_m, self.side_release_distance_m),
        ):
            if stop_m > 0:
                out.append(
                    WaitForObstacleConfig(
                        sensors=tuple(sensors),
                        stop_ticks=ring_ticks_at(stop_m),
                        release_ticks=ring_ticks_at(release_m),
                        min_hold_s=0.0,
                        period_s=self.period_s,
                    )
                )
        return tuple(out)

    @property
    def offset_distance_m(self) -> float:
        """Distance of ``offset_ticks`` on the fitted response, in metres."""
        return ring_distance_at(self.offset_ticks)

    @property
    def full_scale_distance_m(self) -> float:
        """Distance of ``full_scale_ticks`` on the fitted response, in metres."""
        return ring_distance_at(self.full_scale_ticks)


@config_model
class MoveToTargetConfig:
    """move-to-target: speed along the path, goal test and curvature estimate.

    Parameters
    ----------
    speed_mps : float
        Length of the output vector (the along field gives only the direction), in m/s.
    crossbar_max_ticks : float
        Both wheel floor sensors (1 and 2) at or below this see the station's crossbar.
    lookahead_m : float
        Distance ahead at which the along field is sampled to estimate the path curvature.
    period_s : float
        Tick period, in seconds. 50 Hz by default: the direction along the leg changes slowly
        and stay-on-path (100 Hz) does the fine correction; on the tracking benchmark's loop
        50 Hz and 25 Hz track as well as 100 Hz (mean cross-track error 1.49 mm against
        1.48 mm), at half the cost. The RFID reader runs at 25 Hz, the crossbar is seen
        within 2 mm at 0.1 m/s.
    """

    speed_mps: PositiveFloat = 0.1
    crossbar_max_ticks: PositiveFloat = 10000.0
    lookahead_m: PositiveFloat = 0.02
    period_s: PositiveFloat = 0.02


@config_model
class StayOnPathConfig:
    """stay-on-path: the scale of the toward field.

    Parameters
    ----------
    gain_mps : float
        Output speed per unit length of the toward-field vector, in m/s.
    period_s : float
        Tick period, in seconds.
    """

    gain_mps: PositiveFloat = 0.05
    period_s: PositiveFloat = 0.01


@config_model
class SchemaConfig:
    """All schema settings of one robot.

    Parameters
    ----------
    perception, move_robot, wait_for_obstacle, avoid_obstacle, move_to_target, stay_on_path
        The parts; see their classes.
    service_timeout_s : float
        How long a schema waits for a beacon or field-server answer, in seconds of bus time.
    """

    perception: PerceptionConfig = field(default_factory=PerceptionConfig)
    move_robot: MoveRobotConfig = field(default_factory=MoveRobotConfig)
    wait_for_obstacle: WaitForObstacleConfig = field(default_factory=WaitForObstacleConfig)
    avoid_obstacle: AvoidObstacleConfig = field(default_factory=AvoidObstacleConfig)
    move_to_target: MoveToTargetConfig = field(default_factory=MoveToTargetConfig)
    stay_on_path: StayOnPathConfig = field(default_factory=StayOnPathConfig)
    service_timeout_s: PositiveFloat = 0.5

    @classmethod
    def preset(cls, name: str) -> SchemaConfig:
        """Return the named preset: ``thesis`` or ``default``.

        Parameters
        ----------
        name : str
            Preset name, case-insensitive.

        Returns
        -------
        SchemaConfig
        """
        key = name.strip().lower()
        if key == "default":
            return cls()
        if key == "thesis":
            return _thesis()
        raise InputError(f"unknown schema preset {name!r}; expected one of: default, thesis")

    def with_overrides(self, overrides: Any, *, where: str = "", at: str = "") -> SchemaConfig:
        """Return a copy with some fields of the parts replaced (as read from a file).

        Parameters
        ----------
        overrides : mapping
            ``{part: {field: value}}``, e.g. ``{"move_robot": {"law": "thesis"}}``; values as
            in YAML (an enum by its string, a tuple as a list).
        where : str
            The file of the overrides, the start of an error message.
        at : str
            Key path of the overrides in that file (``preset.overrides``).

        Returns
        -------
        SchemaConfig

        Raises
        ------
        InputError
            An unknown part or setting, or a value of the wrong type, in one line naming the
            key path (``move_robot.law``), what was expected and what was given.
        """
        prefix = ": ".join(p for p in (where, at) if p)
        prefix = f"{prefix}: " if prefix else ""
        if overrides is None:
            return self
        if not isinstance(overrides, Mapping):
            raise InputError(
                f"{prefix}overrides must be a mapping {{part: {{field: value}}}}, got {overrides!r}"
            )
        parts = [f.name for f in fields(self) if f.name != "service_timeout_s"]
        merged: dict[str, Any] = {f.name: getattr(self, f.name) for f in fields(self)}
        for part, values in overrides.items():
            if part not in parts:
                raise InputError(
                    f"{prefix}unknown schema config part {part!r}; expected one of "
                    f"{', '.join(parts)}"
                )
            if not isinstance(values, Mapping):
                raise InputError(
                    f"{prefix}'{part}' must be a mapping {{field: value}}, got {values!r}"
                )
            current = getattr(self, part)
            names = [f.name for f in fields(current)]
            unknown = sorted(str(k) for k in values if k not in names)
            if unknown:
                raise InputError(
                    f"{prefix}unknown {part} settings {unknown}; expected some of {names}"
                )
            merged[part] = {**{n: getattr(current, n) for n in names}, **values}
        return validate(SchemaConfig, merged, where=where, at=at)


def _thesis() -> SchemaConfig:
    unit = THESIS_ACTION_UNIT_MPS
    return SchemaConfig(
        perception=PerceptionConfig(odometry_between_fixes=False, fix_weight=1.0),
        move_robot=MoveRobotConfig(window_s=0.04, period_s=0.04, law=DriveLaw.THESIS),
        wait_for_obstacle=WaitForObstacleConfig(
            sensors=(3, 4), stop_ticks=20000.0, release_ticks=20000.0, min_hold_s=0.0
        ),
        avoid_obstacle=AvoidObstacleConfig(
            alpha_2_mps=15.0 * unit,
            phi_inner_rad=math.radians(45.0),
            forward_mps=0.05 * unit,
            offset_ticks=14000.0,
            full_scale_ticks=float(RING_MAX_TICKS),
            linear_in_distance=False,
            path_yield=0.0,
            commit_side=False,
            period_s=0.04,
        ),
        move_to_target=MoveToTargetConfig(
            speed_mps=2.5 * unit, crossbar_max_ticks=10000.0, period_s=0.01
        ),
        stay_on_path=StayOnPathConfig(gain_mps=unit, period_s=0.04),
    )
