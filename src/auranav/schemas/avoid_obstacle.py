"""avoid-obstacle (thesis 6.4.3): front ring readings push the robot aside (eq. 6.1).

Three additions to the thesis's vector, all from ``config.avoid_obstacle``:

committed side
    Once the front pair sees an obstacle clearly, the robot keeps to the side eq. 6.1 first
    points to, until the front has been clear for a moment (``commit_side``,
    :class:`~auranav.schemas.avoid_vector.PassingSide`): about 1-2 cm left of the line the
    two sides of eq. 6.1 cancel and the robot ran on head-on until the guard stopped it.

path yield (off in both presets: ``path_yield`` 0)
    While the front sensors see something, stay-on-path's output is scaled by
    ``1 - path_yield * max(a_2, ..., a_5)`` through ``/R/feedback`` (recipient stay-on-path):
    its pull back to the line grows towards the band edge, where the robot passes an obstacle,
    and would otherwise push the robot sideways into what it passes.
last-resort guard
    The transit group of the AAL plan (thesis 6.3) has no wait-for-obstacle: nothing would stop
    a robot whose vectors find no way round (an obstacle across the whole band, or an obstacle
    met exactly at the balance of the two sides). When sensor 3 or 4 reads a surface closer
    than ``stop_distance_m``, or 2 or 5 closer than ``side_stop_distance_m``, the schema sends
    an INTERRUPT, which stops the robot at once
    (move-robot latches it until this schema sends a common action again, on release or on
    terminate).
blocked
    When the robot has stood still (moved less than ``blocked_distance_m``) for
    ``blocked_timeout_s`` while its front sensors see something, held by the guard or stuck
    where the vectors cancel in front of an obstacle across the band, the schema fails with
    "blocked: ...", so the plan sequencer re-plans and then fails the order with that reason,
    well inside the order's time limit (and before its stall monitor would call it a stall).
    Standing still while someone inhibits this schema (a traffic hold) is a wait, not counted.

car-following (``follow``)
    Other robots are traffic, not obstacles. The traffic manager advises every robot on the
    loop (``/R/traffic``, :class:`~auranav.schemas.traffic_advice.TrafficAdvice`): the robot
    ahead in its lane, the gap along the loop, and whether what stands ahead may be passed
    (it stood still or drove slowly on its own for a while, and the passing side is clear).
    While the advice forbids a pass and no pass is under way (no side committed), the schema
    emits no vector and scales every schema's output through ``/R/feedback`` (sender
    ``following``) by a factor from the gap (the nearer of the front pair's reading and the
    advice's gap): the robot follows at a headway and stands behind a robot that stands. A pass
    under way whose leader the advice no longer calls passable (it drove off at speed, or is
    held) is given up: the robot falls in behind it.
    With a pass allowed, or without an advice (no traffic manager), it steers round as below.

Guard and blocked test live here rather than as a stop-only wait-for-obstacle in the transit
group, so the plan's schema groups stay the thesis's, and a robot that is blocked is reported as
blocked (the plan sequencer would count a wait-for-obstacle stop as a queue, and the order would
only fail at its time limit).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from auranav.amiro.ring_sensor import ring_distance_at
from auranav.bus import topics
from auranav.bus.bus import Bus, Publisher
from auranav.bus.messages import ActionKind, Feedback
from auranav.schemas.avoid_vector import PassingSide, avoid_vector_world, ring_activation
from auranav.schemas.config import FRONT_RING_SENSORS
from auranav.schemas.ids import SchemaId
from auranav.schemas.motor_schema import MotorSchema
from auranav.schemas.obstacle_gate import ObstacleGate
from auranav.schemas.perception import get_ring_values
from auranav.schemas.status import Status
from auranav.schemas.traffic_advice import (
    FOLLOW_SENDER,
    NO_LEADER,
    TrafficAdvice,
    traffic_advice_topic,
)

GIVE_UP_SPEED_SHARE = 0.5
"""A pass under way is given up only when the robot passed is no longer passable *and* drives
off at this share of the nominal speed or more: a robot that stands has pose noise that can
briefly reset its standing-still time, and must not make the passer give up and start over."""
YIELD_STEP = 0.02
"""Smallest change of the yield factor that is sent again (fewer feedback messages)."""
FOLLOW_STEP = 0.05
"""The follow factor is sent in steps of this size (fewer feedback messages)."""


class AvoidObstacle(MotorSchema):
    """Steer around an obstacle on the loop; stop when too close; runs until deinstantiated.

    Together with a wide stay-on-path band this makes the robot overtake (thesis 6.4.3).
    Needs ``/R/proximity_ring/values`` and the pose (for the heading); publishes the yield
    factor on ``/R/feedback``.
    """

    schema_id = SchemaId.AVOID_OBSTACLE

    @property
    def period_s(self) -> float:
        """Tick period from ``config.avoid_obstacle``."""
        return self.config.avoid_obstacle.period_s

    def setup(self, bus: Bus) -> None:
        """Subscribe to the ring sensors and the pose; publish on ``/R/feedback``.

        Parameters
        ----------
        bus : Bus
            The robot's bus.
        """
        self._ring = get_ring_values(self.robot, self.config.perception.max_ring_age_s)
        self._ring.setup(bus)
        self._pose = self.pose_source(bus)
        self._feedback: Publisher[Feedback] = bus.publisher(topics.feedback(self.robot), Feedback)
        self._gates = [ObstacleGate(guard) for guard in self.config.avoid_obstacle.guards]
        self._side = PassingSide(self.config.avoid_obstacle)
        self._yield_factor = 1.0
        self._advice = bus.latest(traffic_advice_topic(self.robot), TrafficAdvice)
        self._follow_factor = 1.0
        self._latched = False
        self.following = ""
        """The robot followed now ("" while free or passing)."""

    @property
    def blocked(self) -> bool:
        """True while the guard holds the robot."""
        return any(gate.blocked for gate in self._gates)

    def _send_yield(self, factor: float) -> None:
        if factor == self._yield_factor:
            return
        if factor != 1.0 and abs(factor - self._yield_factor) < YIELD_STEP:
            return
        self._yield_factor = factor
        recipient = SchemaId.STAY_ON_PATH.value
        self._feedback.publish(Feedback(self.name, recipient, factor, self.now_s()))

    def _send_follow(self, factor: float) -> None:
        if factor == self._follow_factor:
            return
        self._follow_factor = factor
        self._feedback.publish(Feedback(FOLLOW_SENDER, None, factor, self.now_s()))

    def _follow_advice(self) -> TrafficAdvice | None:
        """Return the advice to follow under, None when the robot may steer round.

        A pass under way is finished, unless the robot it passes is still the leader (not yet
        drawn level: within a lane's width of its line) and no longer passable: it drove off
        at speed (a robot merging or starting from a stop is slow only for a moment) or is
        held. Then the pass is given up and the robot falls in behind it; otherwise it would
        run beside a robot as fast as itself, off its line, into the next curve.
        """
        cfg = self.config.avoid_obstacle
        if not cfg.follow:
            return None
        advice = self._advice.fresh(cfg.advice_max_age_s)
        if advice is None:
            return None
        if self._side.side != 0.0:
            driving_off = advice.leader_speed_mps >= GIVE_UP_SPEED_SHARE * (
                self.config.move_robot.nominal_speed_mps
            )
            if advice.leader == NO_LEADER or advice.leader_passable or not driving_off:
                return None  # a pass is under way: finish it
            self._side.reset()  # the robot passed drives off as traffic: fall in behind it
        if advice.may_pass:
            return None
        return advice

    def _follow(self, advice: TrafficAdvice, ticks: Sequence[float]) -> None:
        """Set the follow factor from the gap ahead (front pair and the advice)."""
        cfg = self.config.avoid_obstacle
        nearest = max(ticks[3], ticks[4])
        gap = ring_distance_at(nearest) if nearest > cfg.offset_ticks else math.inf
        if advice.leader != NO_LEADER:
            gap = min(gap, advice.gap_m)
        span = cfg.follow_free_gap_m - cfg.follow_stop_gap_m
        share = min(1.0, max(0.0, (gap - cfg.follow_stop_gap_m) / span))
        factor = min(1.0, math.floor(share / FOLLOW_STEP + 1e-9) * FOLLOW_STEP)
        self._send_follow(factor)
        self.following = advice.leader or "an obstacle"
        gap_text = f"{gap:.3f} m" if math.isfinite(gap) else "clear"
        self.feedback_message = (
            f"following {self.following} ({advice.reason}): gap {gap_text}, speed x{factor:.2f}"
        )

    def initialise(self) -> None:
        """Open the guard; no side chosen; full stay-on-path; no blockage yet."""
        for gate in self._gates:
            gate.reset()
        self._side.reset()
        self._send_yield(1.0)
        self._still_since_s: float | None = None
        self._still_at = (0.0, 0.0)
        self._send_follow(1.0)
        self._latched = False
        self.following = ""

    def _blocked_for_s(self, seen: bool, position: tuple[float, float], now_s: float) -> float:
        """Return how long the robot has stood still facing something (0 if not)."""
        if not seen or self.gain == 0.0:  # nothing ahead, or held by someone else (a wait)
            self._still_since_s = None
            return 0.0
        x, y = position
        moved = math.hypot(x - self._still_at[0], y - self._still_at[1])
        if self._still_since_s is None or moved > self.config.avoid_obstacle.blocked_distance_m:
            self._still_since_s, self._still_at = now_s, position
        return now_s - self._still_since_s

    def update(self) -> Status:
        """Output the eq. 6.1 vector in the world frame, or stop; fail when blocked.

        Returns
        -------
        Status
            RUNNING, or FAILURE when the robot has stood still facing an obstacle for
            ``blocked_timeout_s`` (faults become FAILURE in the base class).
        """
        cfg = self.config.avoid_obstacle
        reading = self._ring.get()
        ticks = reading.value
        pose = self._pose.get().value
        held = False
        for gate in self._gates:  # every gate sees every reading (no short-circuit)
            held = gate.update(ticks, reading.stamp_s) or held
        advice = self._follow_advice()
        if advice is not None:
            self._follow(advice, ticks)
            self._still_since_s = None  # standing behind traffic is a wait, never "blocked"
            if held:
                self.output, self.output_kind = (0.0, 0.0), ActionKind.INTERRUPT
                self._latched = True
            elif self._latched:  # a common action releases move-robot's latch
                self.output, self._latched = (0.0, 0.0), False
            return Status.RUNNING
        self._send_follow(1.0)
        self.following = ""
        self._latched = held
        side = self._side.update(ticks, reading.stamp_s)
        near = max(ring_activation(ticks[i], cfg) for i in FRONT_RING_SENSORS)
        still_s = self._blocked_for_s(held or near > 0.0, (pose.x_m, pose.y_m), self.now_s())
        if still_s >= cfg.blocked_timeout_s:
            nearest = max(ticks[i] for i in FRONT_RING_SENSORS)
            if held:
                self.output, self.output_kind = (0.0, 0.0), ActionKind.INTERRUPT
            return self.fail(
                f"blocked: obstacle about {ring_distance_at(nearest):.3f} m ahead (front ring "
                f"{nearest:.0f} ticks), moved less than {cfg.blocked_distance_m:g} m in "
                f"{cfg.blocked_timeout_s:g} s: no way round inside the band"
            )
        if held:
            self.output, self.output_kind = (0.0, 0.0), ActionKind.INTERRUPT
            nearest = max(ticks[i] for i in FRONT_RING_SENSORS)
            self.feedback_message = (
                f"stopped: front ring {nearest:.0f} ticks (about "
                f"{ring_distance_at(nearest):.3f} m) for {still_s:.1f} s"
            )
            return Status.RUNNING
        if cfg.path_yield > 0.0:
            self._send_yield(1.0 - cfg.path_yield * near)
        self.output = avoid_vector_world(ticks, pose.heading_rad, cfg, side)
        if near == 0.0:
            self.feedback_message = "clear"
        elif side == 0.0:
            self.feedback_message = "deflecting"
        else:
            self.feedback_message = "passing " + ("left" if side > 0.0 else "right")
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        """Release move-robot's latch if the guard held it; give stay-on-path back its pull.

        Parameters
        ----------
        new_status : Status
            How the run ended.
        """
        if self.blocked and new_status is not Status.FAILURE:
            self.output, self.output_kind = (0.0, 0.0), ActionKind.COMMON
            self._publish()
        for gate in self._gates:
            gate.reset()
        self._side.reset()
        self._send_yield(1.0)
        self._send_follow(1.0)
        self.following = ""
