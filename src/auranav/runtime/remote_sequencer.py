"""A robot's plan sequencer in a process of its own, driven by the mission planner over an action.

The mission planner drives plan sequencers by method calls (``start(plan, on_finished)``,
``abort(reason)``, ``state``, ``hold``, ``plan_state()``). With the sequencers in their own
processes (``auranav node sequencer --robot R``) those calls cross the bus as the action
``/R/drive_plan``:

- :class:`PlanServer` (sequencer process) serves it: a :class:`PlanGoal` names the plan's start
  (a station or waypoint tag, or a pose: a start mark of the planner's topology travels as its
  pose) and target; the process plans the same route from its own copy of the world (every
  process loads the same scenario) and drives it with its :class:`PlanSequencer`; the
  :class:`PlanResult` carries the outcome. A cancel, or a new goal (a restarted planner resuming
  the order from where the robot stands), aborts the running plan first.
- :class:`RemoteSequencer` (planner process) is what the mission planner holds instead of a
  :class:`PlanSequencer`: ``start`` sends the goal, ``abort`` cancels it, the state comes from the
  sequencer's ``/R/plan_state``.

So a planner that dies leaves every robot driving its plan (its sequencer, schema guard and a
beacon replica live on); a restarted planner re-localises the robots and resumes the orders,
which re-plans each running plan from the robot's pose.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import ClassVar

from auranav.bus import topics
from auranav.bus.actions import ActionServer, GoalHandle
from auranav.bus.bus import Bus
from auranav.bus.messages import GoalStatus, Message
from auranav.planning.messages import PlanState, plan_state_topic
from auranav.planning.path_sequencer import PathSequencer, Plan, PlanningError
from auranav.planning.plan_sequencer import FinishedCallback, PlanOutcome, PlanSequencer
from auranav.planning.world_topology import WorldTopology

_log = logging.getLogger(__name__)

NO_POSE = float("nan")
"""Pose fields of a goal that starts at a tag (JSON carries NaN as a float)."""


@dataclass(frozen=True, slots=True)
class PlanGoal(Message):
    """Goal of ``/R/drive_plan``: drive from a tag or a pose to a station.

    Parameters
    ----------
    start_tag : int
        A station or waypoint tag; negative: start at the pose below (a start mark).
    target_tag : int
        The target station's tag.
    x_m, y_m, theta_rad : float
        The start pose when ``start_tag`` is negative (world frame).
    """

    TYPE_NAME: ClassVar[str] = "runtime.PlanGoal"
    start_tag: int
    target_tag: int
    x_m: float = 0.0
    y_m: float = 0.0
    theta_rad: float = 0.0


@dataclass(frozen=True, slots=True)
class PlanResult(Message):
    """Result of ``/R/drive_plan``: how the plan ended (a :class:`PlanOutcome` on the wire).

    Parameters
    ----------
    success : bool
        The robot stands on the target station.
    reason : str
        Why it failed ("" on success).
    last_tag : int
        Last waypoint passed (-1: none).
    states : str
        Every state entered, comma-separated.
    """

    TYPE_NAME: ClassVar[str] = "runtime.PlanResult"
    success: bool
    reason: str
    last_tag: int
    states: str


REMOTE_SEQUENCER_TYPES: tuple[type[Message], ...] = (PlanGoal, PlanResult)
"""Message types of the plan action (added to the runtime's registry)."""


def plan_action(robot: str) -> str:
    """Return ``/R/drive_plan``, the action a robot's plan sequencer process serves.

    Parameters
    ----------
    robot : str
        Robot name.

    Returns
    -------
    str
        The action name.
    """
    return topics.join(robot, "drive_plan")


class PlanServer:
    """Serve ``/R/drive_plan`` with a robot's :class:`PlanSequencer` (sequencer process).

    Parameters
    ----------
    bus : Bus
        The process's bus.
    sequencer : PlanSequencer
        The robot's plan sequencer (attached to ``bus``).
    topology : WorldTopology
        This process's copy of the world's topology (start marks are added to it).
    """

    def __init__(self, bus: Bus, sequencer: PlanSequencer, topology: WorldTopology) -> None:
        self.sequencer = sequencer
        self.topology = topology
        self.paths = PathSequencer(topology)
        self._current = 0  # serial of the goal whose plan runs (0: none)
        self._serial = 0
        self.server: ActionServer[PlanGoal, PlanState, PlanResult] = bus.action_server(
            plan_action(sequencer.robot),
            PlanGoal,
            PlanState,
            PlanResult,
            on_goal=self._on_goal,
            on_cancel=self._on_cancel,
        )

    def _on_goal(self, goal: PlanGoal) -> None:
        self._stop_running("a new plan")
        start = goal.start_tag
        if start < 0:
            start = self.topology.add_start_pose(goal.x_m, goal.y_m, goal.theta_rad)
        try:
            plan = self.paths.plan(start, goal.target_tag)
        except PlanningError as exc:
            self.server.abort(str(exc), PlanResult(False, str(exc), -1, ""))
            return
        self._serial += 1
        serial = self._current = self._serial
        _log.info("%s: driving %s", self.sequencer.robot, plan.describe())
        self.sequencer.start(plan, lambda outcome: self._finished(serial, outcome))

    def _on_cancel(self, status: GoalStatus) -> None:
        self._stop_running("cancelled by the mission planner")

    def _stop_running(self, why: str) -> None:
        if self._current and self.sequencer.busy:
            self._current = 0  # its outcome belongs to a goal that has ended
            self.sequencer.abort(why)
        self._current = 0

    def _finished(self, serial: int, outcome: PlanOutcome) -> None:
        if serial != self._current or not self.server.active:
            return
        self._current = 0
        last = -1 if outcome.last_tag is None else outcome.last_tag
        result = PlanResult(outcome.success, outcome.reason, last, ",".join(outcome.states))
        if outcome.success:
            self.server.succeed(result)
        else:
            self.server.abort(outcome.reason, result)


class RemoteSequencer:
    """The mission planner's handle on a plan sequencer in another process.

    It offers what :class:`~auranav.planning.mission_planner.MissionPlanner` uses of a
    :class:`PlanSequencer`.

    Parameters
    ----------
    bus : Bus
        The planner's bus.
    robot : str
        Robot name.
    topology : WorldTopology
        The planner's topology (the poses of its start marks).
    accept_timeout_s : float
        Bus seconds within which the sequencer process must accept a plan.
    """

    def __init__(
        self, bus: Bus, robot: str, topology: WorldTopology, *, accept_timeout_s: float
    ) -> None:
        self.robot = topics.validate_segment(robot, what="robot name")
        self.bus = bus
        self.topology = topology
        self.accept_timeout_s = accept_timeout_s
        self._client = bus.action_client(plan_action(robot), PlanGoal, PlanState, PlanResult)
        self._state = bus.latest(plan_state_topic(robot), PlanState)
        self._handle: GoalHandle[PlanGoal, PlanState, PlanResult] | None = None
        self.plan: Plan | None = None

    @property
    def state(self) -> str:
        """State of the remote plan machine (``idle`` until heard)."""
        state = self._state.value
        return state.state if state is not None else "idle"

    @property
    def hold(self) -> str:
        """Why the robot waits on purpose (from the remote plan state)."""
        state = self._state.value
        return state.hold if state is not None else ""

    @property
    def busy(self) -> bool:
        """True while a plan sent from here runs."""
        return self._handle is not None and not self._handle.done()

    def plan_state(self) -> PlanState:
        """Return the latest plan state heard (an idle one before any).

        Returns
        -------
        PlanState
        """
        state = self._state.value
        if state is not None:
            return state
        return PlanState(self.robot, "idle", -1, 0, "", -1, -1, -1, "", "", self.bus.clock.now_s())

    def start(self, plan: Plan, on_finished: FinishedCallback | None = None) -> None:
        """Send ``plan`` to the robot's sequencer process.

        Parameters
        ----------
        plan : Plan
            From the planner's path sequencer (a start mark travels as its pose).
        on_finished : callable or None
            Called once with the :class:`PlanOutcome`.
        """
        pose = self.topology.start_pose(plan.start_tag)
        goal = (
            PlanGoal(plan.start_tag, plan.target_tag, *pose)
            if pose is not None
            else PlanGoal(plan.start_tag, plan.target_tag)
        )
        self.plan = plan
        handle = self._client.send_goal(goal, accept_timeout_s=self.accept_timeout_s)
        self._handle = handle
        if on_finished is not None:
            handle.add_done_callback(lambda h: on_finished(self._outcome(h)))

    def abort(self, reason: str) -> None:
        """Cancel the running plan (harmless when none runs).

        Parameters
        ----------
        reason : str
            Why (kept by the mission planner; the sequencer logs its own).
        """
        if self._handle is not None:
            self._handle.cancel()

    def _outcome(self, handle: GoalHandle[PlanGoal, PlanState, PlanResult]) -> PlanOutcome:
        result = handle.result
        if result is not None:
            states = tuple(s for s in result.states.split(",") if s)
            last = None if result.last_tag < 0 else result.last_tag
            return PlanOutcome(result.success, result.reason, last, states)
        if handle.status is GoalStatus.LOST:
            reason = f"no plan sequencer of {self.robot} accepted the plan (is its process up?)"
        else:
            reason = handle.text or f"plan {handle.status.value}"
        return PlanOutcome(False, reason, None, ())
