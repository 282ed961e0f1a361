"""The schema controller of one robot: the five motor schemas, each behind its action.

Every schema is served as the action ``/R/call_<schema>`` (thesis 5.1.1): a goal instantiates
it (a new goal pre-empts the running one), a cancel deinstantiates it, its ``feedback_message``
goes out as feedback when it changes, at most every ``feedback_period_s`` (5 Hz by default: the
text is for humans and planners' progress displays, and move-robot's changes on every tick), and
its end comes back as the result (which carries the last text): SUCCEEDED with the schema's
:class:`~auranav.schemas.messages.SchemaResult`, or ABORTED with the failure reason. Each schema
ticks at its own rate on the executor; an idle schema's tick does nothing.
"""

from __future__ import annotations

import math
from functools import partial
from typing import Any

from auranav.bus import topics
from auranav.bus.actions import ActionServer
from auranav.bus.bus import Bus
from auranav.bus.clock import Clock
from auranav.bus.executor import Executor, Job
from auranav.bus.messages import GoalStatus, Message
from auranav.errors import InputError
from auranav.schemas.avoid_obstacle import AvoidObstacle
from auranav.schemas.config import SchemaConfig
from auranav.schemas.get_pose import GetPose
from auranav.schemas.ids import SchemaId
from auranav.schemas.messages import SchemaFeedback, SchemaResult
from auranav.schemas.motor_schema import MotorSchema
from auranav.schemas.move_robot import MoveRobot
from auranav.schemas.move_to_target import MoveToTarget
from auranav.schemas.status import Status
from auranav.schemas.stay_on_path import StayOnPath
from auranav.schemas.wait_for_obstacle import WaitForObstacle
from auranav.services.field_server import FieldSource

FEEDBACK_PERIOD_S = 0.2
"""Default shortest time between two action feedbacks of one schema, in seconds (5 Hz)."""


class _Slot:
    """One schema of the controller with its action server and the feedback last sent."""

    __slots__ = ("schema", "server", "sent_feedback", "sent_s")

    def __init__(self, schema: MotorSchema) -> None:
        self.schema = schema
        self.server: ActionServer[Any, SchemaFeedback, SchemaResult] | None = None
        self.sent_feedback: str | None = None
        self.sent_s = -math.inf
        """Bus time of the feedback last sent (-inf: none since the goal arrived)."""


class SchemaController:
    """Host the motor schemas of one robot behind their actions.

    Parameters
    ----------
    robot : str
        Robot name.
    config : SchemaConfig
        All schema settings of the robot.
    fields : FieldSource
        The field server handing out leg fields by key (shared cache in one process).
    feedback_period_s : float
        Shortest time between two action feedbacks of one schema, in seconds of bus time; a
        goal's first feedback goes out at once, later changes wait for the period (0: every
        change).
    """

    def __init__(
        self,
        robot: str,
        config: SchemaConfig,
        fields: FieldSource,
        *,
        feedback_period_s: float = FEEDBACK_PERIOD_S,
    ) -> None:
        if not (math.isfinite(feedback_period_s) and feedback_period_s >= 0.0):
            raise InputError(f"feedback_period_s must be >= 0 s, got {feedback_period_s}")
        self.robot = robot
        self.config = config
        self.feedback_period_s = feedback_period_s
        self.schemas: dict[SchemaId, MotorSchema] = {
            SchemaId.MOVE_ROBOT: MoveRobot(robot, config),
            SchemaId.WAIT_FOR_OBSTACLE: WaitForObstacle(robot, config),
            SchemaId.AVOID_OBSTACLE: AvoidObstacle(robot, config),
            SchemaId.MOVE_TO_TARGET: MoveToTarget(robot, config, fields),
            SchemaId.STAY_ON_PATH: StayOnPath(robot, config, fields),
        }
        self.pose = GetPose(robot, config.perception)
        """The one "get pose" of the robot, shared by the schemas that need the pose."""
        for schema in self.schemas.values():
            schema.shared_pose = self.pose
        self._slots = {schema_id: _Slot(schema) for schema_id, schema in self.schemas.items()}
        self.jobs: list[Job] = []
        self._clock: Clock  # set by attach

    def __getitem__(self, schema_id: SchemaId) -> MotorSchema:
        return self.schemas[schema_id]

    def attach(self, bus: Bus) -> None:
        """Attach every schema to ``bus`` and serve its action.

        Parameters
        ----------
        bus : Bus
            The robot's bus.
        """
        self._clock = bus.clock
        for schema_id, schema in self.schemas.items():
            schema.attach(bus)
            self._slots[schema_id].server = bus.action_server(
                topics.call(self.robot, schema_id),
                schema.goal_type,
                SchemaFeedback,
                SchemaResult,
                on_goal=partial(self._on_goal, schema_id),
                on_cancel=partial(self._on_cancel, schema_id),
            )

    def add_to(self, executor: Executor) -> list[Job]:
        """Schedule every schema's tick at its configured rate.

        Parameters
        ----------
        executor : Executor
            The executor of the robot's bus.

        Returns
        -------
        list of Job
        """
        for schema_id, schema in self.schemas.items():
            job = executor.add(
                partial(self._tick_slot, self._slots[schema_id]),
                rate_hz=1.0 / schema.period_s,
                name=f"{self.robot}/{schema_id.value}",
            )
            self.jobs.append(job)
        return self.jobs

    def _on_goal(self, schema_id: SchemaId, goal: Message) -> None:
        slot = self._slots[schema_id]
        slot.sent_feedback = None
        slot.sent_s = -math.inf
        self.schemas[schema_id].start(goal)

    def _on_cancel(self, schema_id: SchemaId, status: GoalStatus) -> None:
        self.schemas[schema_id].stop()

    def tick(self, schema_id: SchemaId) -> Status:
        """Tick one schema and report feedback and its end to the action client.

        Parameters
        ----------
        schema_id : SchemaId
            Which schema.

        Returns
        -------
        Status
            The schema's status after the tick.
        """
        return self._tick_slot(self._slots[schema_id])

    def _tick_slot(self, slot: _Slot) -> Status:
        schema = slot.schema
        if schema.status is not Status.RUNNING:
            return schema.status
        status = schema.tick()
        server = slot.server
        if server is None or not server.active:
            return status
        feedback = schema.feedback_message
        if feedback and feedback != slot.sent_feedback:
            now = self._clock.now_s()
            if now - slot.sent_s >= self.feedback_period_s - 1e-9:  # 1 ns: float rounding
                slot.sent_feedback = feedback
                slot.sent_s = now
                server.publish_feedback(SchemaFeedback(schema.name, feedback))
        if status is Status.SUCCESS:
            result = schema.result
            if not isinstance(result, SchemaResult):
                result = SchemaResult(schema.name, True)
            server.succeed(result, schema.feedback_message)
        elif status is Status.FAILURE:
            reason = schema.failure_reason or "failed"
            server.abort(reason, SchemaResult(schema.name, False, reason))
        return status
