"""The plan sequencer of one robot (thesis 4.2.3, 5.2, 6.3): runs the AAL plan over its legs.

It executes the :class:`~auranav.planning.aal_plan.AalPlan` machine: on entry of a state the
machine hands over the state's schema group, which this class applies through the schemas'
actions (:class:`~auranav.planning.schema_group.SchemaGroupClient`); *success control* turns
move-to-target's result into the next event and any schema's failure into ``fault``.

Exception handling, bottom up (thesis 4.2.5):

1. *schema level*: a robot that is not progressing
   (:class:`~auranav.planning.progress.ProgressMonitor`; waiting in a queue or for traffic
   is not a stall) first gets the escape behaviour, a noise vector on ``/R/interconnection``
   for a while (:class:`~auranav.planning.escape.Escape`);
2. *plan level*: still stuck, or a schema failed (left the band, stale sensor, beacon error):
   the machine goes to ``error``, all schemas are cancelled, and the plan sequencer re-plans
   from the last waypoint passed (a new route from there, or the same leg again) up to
   ``replan_budget`` times;
3. then it gives up (``failed``) and reports the reason to the mission planner.

The current state is a property (:attr:`PlanSequencer.state`) and is published on
``/R/plan_state`` (:class:`~auranav.planning.messages.PlanState`) at every change. With a traffic
manager on the bus (``traffic=True``) it asks for permits: to merge while leaving a station, to
enter the side track at a descent fork, and it releases the gateway once passed. A hold stops the
robot through ``/R/feedback`` (factor 0 from sender ``traffic``).
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from auranav.bus import topics
from auranav.bus.bus import Bus, Latest
from auranav.bus.errors import BusError
from auranav.bus.executor import Executor, Job
from auranav.bus.future import Future
from auranav.bus.messages import Feedback, GoalStatus, PoseFix
from auranav.planning.aal_plan import AalPlan
from auranav.planning.config import PlanningConfig
from auranav.planning.escape import Escape
from auranav.planning.messages import (
    TRAFFIC_PERMIT,
    TRAFFIC_SENDER,
    PermitAnswer,
    PermitKind,
    PermitRequest,
    PlanState,
    plan_state_topic,
)
from auranav.planning.path_sequencer import PathSequencer, Plan, PlannedLeg, PlanningError
from auranav.planning.progress import Progress, ProgressMonitor
from auranav.planning.schema_group import Handle, SchemaGroupClient
from auranav.schemas.ids import SchemaId
from auranav.schemas.messages import LegGoal, SchemaResult
from auranav.schemas.traffic_advice import FOLLOW_SENDER
from auranav.services.beacon_messages import Waypoint
from auranav.world.leg_kind import LegKind

_log = logging.getLogger(__name__)

ESCAPE_RATE_HZ = 50.0
"""Rate of the escape behaviour's motor actions (faster than move-robot's 40 ms window)."""


@dataclass(frozen=True)
class PlanOutcome:
    """How a plan ended.

    Parameters
    ----------
    success : bool
        True when the robot stands on the target station.
    reason : str
        Why it failed ("" on success).
    last_tag : int or None
        Last waypoint passed (the target on success); where a next plan can start from.
    states : tuple of str
        Every state entered, in order.
    """

    success: bool
    reason: str
    last_tag: int | None
    states: tuple[str, ...]


FinishedCallback = Callable[[PlanOutcome], None]


class PlanSequencer:
    """Drive one robot through plans, one at a time.

    Parameters
    ----------
    robot : str
        Robot name (topic prefix).
    path_sequencer : PathSequencer
        For re-plans from the last waypoint.
    config : PlanningConfig
        Settings.
    rng : numpy.random.Generator
        Noise of the escape behaviour.
    traffic : bool
        Ask the traffic manager (service ``/traffic/permit``) for merges and side tracks.
    """

    def __init__(
        self,
        robot: str,
        path_sequencer: PathSequencer,
        config: PlanningConfig,
        rng: np.random.Generator,
        *,
        traffic: bool = False,
    ) -> None:
        self.robot = topics.validate_segment(robot, what="robot name")
        self.path_sequencer = path_sequencer
        self.config = config
        self.traffic = traffic
        self._rng = rng
        self._bus: Bus | None = None
        self._machine: AalPlan | None = None
        self.plan: Plan | None = None
        self.leg_index = -1
        self.last_tag: int | None = None
        self.history: list[str] = []
        """States entered during the current plan, in order."""
        self.detail = ""
        self.hold = ""
        """Why the robot waits on purpose ("" while it may drive)."""
        self._on_finished: FinishedCallback | None = None
        self._failure = ""
        self._replans = 0
        self._escapes_on_leg = 0
        self._queue_factor = 1.0
        self._follow_factor = 1.0
        self._pending_descend: tuple[int, int] | None = None  # (next leg index, fork tag)
        self._permit_call: Future[PermitAnswer] | None = None
        self._monitor = ProgressMonitor(config.stall_window_s, config.stall_distance_m)

    # --- wiring ---------------------------------------------------------------------------------

    def attach(self, bus: Bus) -> None:
        """Connect to the robot's bus: schema actions, pose, feedback, plan state, traffic.

        Parameters
        ----------
        bus : Bus
            The bus the robot's schema controller serves on.
        """
        if self._bus is not None:
            raise RuntimeError(f"plan sequencer of {self.robot} is already attached")
        self._bus = bus
        self.schemas = SchemaGroupClient(
            self.robot, bus, self._on_schema_end, accept_timeout_s=self.config.accept_timeout_s
        )
        self._pose: Latest[PoseFix] = bus.latest(topics.pose(self.robot), PoseFix)
        self._feedback = bus.publisher(topics.feedback(self.robot), Feedback)
        bus.subscribe(topics.feedback(self.robot), Feedback, self._on_feedback)
        self._state_pub = bus.publisher(plan_state_topic(self.robot), PlanState)
        self._permits = (
            bus.service_client(TRAFFIC_PERMIT, PermitRequest, PermitAnswer)
            if self.traffic
            else None
        )
        self.escape = Escape(
            self.robot,
            bus,
            self._rng,
            speed_mps=self.config.escape_speed_mps,
            duration_s=self.config.escape_s,
            period_s=self.config.escape_period_s,
        )

    def add_to(self, executor: Executor) -> list[Job]:
        """Schedule the plan sequencer's tick and the escape behaviour.

        Parameters
        ----------
        executor : Executor
            The executor of the robot's bus.

        Returns
        -------
        list of Job
        """
        return [
            executor.add(self.tick, self.config.tick_rate_hz, name=f"{self.robot}/plan"),
            executor.add(self.escape.tick, ESCAPE_RATE_HZ, name=f"{self.robot}/escape"),
        ]

    @property
    def bus(self) -> Bus:
        """The robot's bus."""
        if self._bus is None:
            raise RuntimeError(f"plan sequencer of {self.robot} is not attached (call attach)")
        return self._bus

    # --- observable state -----------------------------------------------------------------------

    @property
    def state(self) -> str:
        """Id of the current state of the plan machine (``idle`` without a plan)."""
        if self._machine is None:
            return "idle"
        return next(iter(self._machine.configuration)).id

    @property
    def busy(self) -> bool:
        """True while a plan runs (not yet done or failed)."""
        return self._machine is not None and not self._machine.is_terminated

    @property
    def leg(self) -> PlannedLeg | None:
        """The leg driven now."""
        if self.plan is None or not 0 <= self.leg_index < len(self.plan.legs):
            return None
        return self.plan.legs[self.leg_index]

    @property
    def leg_kind(self) -> LegKind | None:
        """Kind of the leg driven now (None without one)."""
        leg = self.leg
        return leg.kind if leg is not None else None

    def plan_state(self) -> PlanState:
        """Return the current :class:`PlanState` message.

        Returns
        -------
        PlanState
        """
        leg = self.leg
        return PlanState(
            robot=self.robot,
            state=self.state,
            leg_index=self.leg_index,
            leg_count=len(self.plan.legs) if self.plan else 0,
            leg_kind=leg.kind.name if leg else "",
            start_tag=leg.start_tag if leg else -1,
            end_tag=leg.end_tag if leg else -1,
            target_tag=self.plan.target_tag if self.plan else -1,
            hold=self.hold or self._waiting_hold(),
            detail=self.detail,
            stamp_s=self.bus.clock.now_s(),
            leg_key=leg.key if leg else "",
        )

    # --- commands -------------------------------------------------------------------------------

    def start(self, plan: Plan, on_finished: FinishedCallback | None = None) -> None:
        """Drive ``plan`` from its first leg.

        Parameters
        ----------
        plan : Plan
            From the path sequencer.
        on_finished : callable or None
            Called once with the :class:`PlanOutcome`.

        Raises
        ------
        RuntimeError
            If a plan is still running.
        """
        if self.busy:
            raise RuntimeError(f"{self.robot} is still running a plan (state {self.state})")
        self.bus  # noqa: B018 - fail early when not attached
        self.plan = plan
        self.leg_index = 0
        self.last_tag = None
        self.history = []
        self.detail = ""
        self._on_finished = on_finished
        self._failure = ""
        self._replans = 0
        self._escapes_on_leg = 0
        self._pending_descend = None
        self._set_hold("")
        self._monitor.reset(None, None)
        self._machine = AalPlan(self)
        self._machine.send("begin")

    def abort(self, reason: str) -> None:
        """End the running plan as failed with ``reason`` (harmless when none runs).

        Parameters
        ----------
        reason : str
            Why, e.g. the mission planner's time limit.
        """
        if self.busy:
            assert self._machine is not None
            self._failure = reason
            self._machine.send("abort", reason=reason)

    # --- the machine's runner interface -------------------------------------------------------

    def leg_goal(self) -> LegGoal:
        """Return the goal of move-to-target and stay-on-path for the current leg.

        Returns
        -------
        LegGoal
        """
        assert self.plan is not None
        last = None if self.leg_index == 0 else self.plan.legs[self.leg_index].start_tag
        return LegGoal(self.plan.start_tag, self.plan.target_tag, last)

    def instantiate(self, state: str, group: frozenset[SchemaId]) -> None:
        """Deinstantiate, call and re-goal for a navigation state (machine callback).

        Parameters
        ----------
        state : str
            The state entered.
        group : frozenset of SchemaId
            Its schemas.
        """
        self._escapes_on_leg = 0
        self._monitor.reset(None, None)
        self.escape.stop()
        self.schemas.apply(group, self.leg_goal())

    def deinstantiate_all(self, state: str) -> None:
        """Cancel every schema and any escape (machine callback).

        Parameters
        ----------
        state : str
            The state entered (``error``, ``done``, ``failed``).
        """
        self.escape.stop()
        self._pending_descend = None
        self.schemas.cancel_all()
        self._set_hold("")

    def entered(self, state: str, detail: str) -> None:
        """Record and publish a state entry; report the end of the plan (machine callback).

        Parameters
        ----------
        state : str
            The state entered.
        detail : str
            The event's detail (failure reason, ...).
        """
        self.history.append(state)
        self.detail = detail
        self._publish_state()
        if state in ("done", "failed") and self._on_finished is not None:
            callback, self._on_finished = self._on_finished, None
            success = state == "done"
            callback(
                PlanOutcome(success, "" if success else detail, self.last_tag, tuple(self.history))
            )

    # --- success control ------------------------------------------------------------------------

    def _on_schema_end(self, schema_id: SchemaId, handle: Handle) -> None:
        if not self.busy or self.state in ("error", "idle"):
            return
        if schema_id is SchemaId.MOVE_TO_TARGET and handle.status is GoalStatus.SUCCEEDED:
            result = handle.result
            if isinstance(result, SchemaResult) and result.event is not None:
                self._waypoint(result)
                return
        text = handle.text or (handle.result.reason if handle.result else "")
        self._fault(f"{schema_id.value} {handle.status.value}: {text}".rstrip(": "))

    def _waypoint(self, result: SchemaResult) -> None:
        assert self.plan is not None
        leg = self.plan.legs[self.leg_index]
        if result.tag_id != leg.end_tag:
            self._fault(
                f"move_to_target reported tag {result.tag_id}, but the leg "
                f"{leg.start_tag} -> {leg.end_tag} ends at {leg.end_tag}"
            )
            return
        self.last_tag = result.tag_id
        if result.event is Waypoint.STOP:
            if self.leg_index != len(self.plan.legs) - 1:
                self._fault(f"reached the station tag {result.tag_id} before the last leg")
                return
            self._send("arrive")
            return
        following = self.leg_index + 1
        if following >= len(self.plan.legs):
            event = result.event.value if result.event else "a waypoint"
            self._fault(f"beacon reports {event} at {result.tag_id} after the last leg")
            return
        kind = self.plan.legs[following].kind
        if self.state == "navigate_to_gateway" and self._permits is not None:
            self._ask(PermitKind.RELEASE, leg.end_tag)
        if kind is LegKind.DESCEND:
            if self._permits is None:
                self._advance(following, "descend")
            else:
                self._pending_descend = (following, result.tag_id)
                self._ask(PermitKind.ENTER_SPUR, result.tag_id)
        elif kind is LegKind.TRANSIT:
            self._advance(following, "ascend" if self.state == "navigate_to_gateway" else "transit")
        else:
            self._fault(f"unexpected {kind.name} leg after tag {result.tag_id}")

    def _advance(self, following: int, event: str) -> None:
        self.leg_index = following
        self._send(event)

    def _send(self, event: str, **kwargs: Any) -> None:
        assert self._machine is not None
        try:
            self._machine.send(event, **kwargs)
        except self._machine.TransitionNotAllowed as exc:
            self._fault(f"plan cannot {event} in {self.state}: {exc}")

    def _fault(self, reason: str) -> None:
        if not self.busy or self.state == "error":
            return
        _log.info("%s: fault in %s: %s", self.robot, self.state, reason)
        self._failure = reason
        assert self._machine is not None
        self._machine.send("fault", reason=reason)

    # --- the tick: error handling, progress, traffic ------------------------------------------

    def tick(self) -> None:
        """Re-plan or give up after an error; watch progress; ask for traffic permits."""
        if not self.busy:
            return
        state = self.state
        if state == "error":
            self._recover()
            return
        if state == "idle":
            return
        if self._pending_descend is not None:
            if self._permit_call is None:
                self._ask(PermitKind.ENTER_SPUR, self._pending_descend[1])
        elif state == "navigate_to_gateway" and self._permits is not None:
            leg = self.leg
            if leg is not None and self._permit_call is None:
                self._ask(PermitKind.MERGE, leg.end_tag)
        self._watch_progress()

    def _queued(self) -> bool:
        return (
            self._queue_factor == 0.0 and SchemaId.WAIT_FOR_OBSTACLE in self.schemas.active
            if self._bus is not None
            else False
        )

    def _watch_progress(self) -> None:
        now = self.bus.clock.now_s()
        fix = self._pose.fresh(self.config.pose_max_age_s)
        position = (fix.pose.x_m, fix.pose.y_m) if fix is not None else None
        waiting = bool(self.hold or self._waiting_hold()) or self._pending_descend is not None
        verdict = self._monitor.observe(now, position, waiting=waiting)
        if verdict is not Progress.STALLED:
            return
        if self._escapes_on_leg < self.config.escapes_per_leg:
            self._escapes_on_leg += 1
            self.detail = f"stalled ({self._monitor.describe()}): escaping"
            self.escape.start()
            self._monitor.reset(now, position)
            self._publish_state()
            return
        self._fault(f"stalled in {self.state}: {self._monitor.describe()}, escape did not help")

    def _recover(self) -> None:
        assert self._machine is not None and self.plan is not None
        if self._replans >= self.config.replan_budget:
            reason = self._failure
            if self.config.replan_budget:
                reason += f" (after {self._replans} re-plan{'s' * (self._replans != 1)})"
            self._machine.send("give_up", reason=reason)
            return
        self._replans += 1
        if self.last_tag is not None and self.last_tag != self.plan.target_tag:
            try:
                self.plan = self.path_sequencer.plan(self.last_tag, self.plan.target_tag)
                self.leg_index = 0
            except PlanningError as exc:  # no route from that tag: drive the same leg again
                _log.info("%s: re-plan from %s impossible (%s)", self.robot, self.last_tag, exc)
        self._send("replan")

    # --- traffic --------------------------------------------------------------------------------

    def _ask(self, kind: PermitKind, tag_id: int) -> None:
        if self._permits is None:
            return
        future = self._permits.call(
            PermitRequest(self.robot, kind, tag_id), timeout_s=self.config.traffic_timeout_s
        )
        if kind is PermitKind.RELEASE:
            return
        self._permit_call = future
        future.add_done_callback(lambda f: self._on_permit(kind, f))

    def _on_permit(self, kind: PermitKind, future: Future[PermitAnswer]) -> None:
        if self._permit_call is future:
            self._permit_call = None
        if not self.busy:
            return
        try:
            answer = future.result()
        except BusError as exc:
            self._set_hold(f"no answer from the traffic manager: {exc}")
            return
        if not answer.granted:
            self._set_hold(answer.reason or f"{kind.value} not granted")
            return
        self._set_hold("")
        if kind is PermitKind.ENTER_SPUR and self._pending_descend is not None:
            following, _ = self._pending_descend
            self._pending_descend = None
            if self.state == "navigate_to_descent" or self.state == "navigate_to_gateway":
                self._advance(following, "descend")

    def _set_hold(self, reason: str) -> None:
        if reason == self.hold:
            return
        was_held = bool(self.hold)
        self.hold = reason
        if self._bus is not None and was_held != bool(reason):
            factor = 0.0 if reason else 1.0
            self._feedback.publish(Feedback(TRAFFIC_SENDER, None, factor, self.bus.clock.now_s()))
        if self._bus is not None:
            self._publish_state()

    def _on_feedback(self, message: Feedback) -> None:
        if message.recipient is not None:
            return
        before = self._waiting_hold()
        if message.sender == SchemaId.WAIT_FOR_OBSTACLE.value:
            self._queue_factor = message.factor
        elif message.sender == FOLLOW_SENDER:
            self._follow_factor = message.factor
        else:
            return
        if self._bus is not None and self._waiting_hold() != before:
            self._publish_state()

    @property
    def waiting(self) -> str:
        """Why the robot waits now ("" if it may drive): a hold, ``queue`` or ``following``."""
        return self.hold or self._waiting_hold()

    def _waiting_hold(self) -> str:
        """Why the robot waits in traffic ("" if it does not): queued, or following."""
        if self._bus is None:
            return ""
        if self._queued():
            return "queue"
        if self._follow_factor < 1.0 and SchemaId.AVOID_OBSTACLE in self.schemas.active:
            return "following"
        return ""

    def _publish_state(self) -> None:
        self._state_pub.publish(self.plan_state())
