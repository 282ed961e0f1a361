"""Every motor schema of a robot as an actionlib server ``/R/call_<schema>`` in ROS.

A ROS goal becomes a goal of the schema's bus action (the schema controller serves it), its
feedback and end travel back: bus SUCCEEDED -> ROS SUCCEEDED, ABORTED or LOST -> ABORTED (the
text says why), CANCELED and PREEMPTED -> the ROS goal cancelled (ROS reports PREEMPTED or
RECALLED by its own state rules). A ROS cancel cancels the bus goal. Leg schemas
(move_to_target, stay_on_path) take ``auranav_msgs/LegSchema``, the others
``auranav_msgs/Schema`` (no goal fields).
"""

from __future__ import annotations

import logging
from typing import Any

from auranav.bus import topics
from auranav.bus.actions import GoalHandle
from auranav.bus.bus import Bus
from auranav.bus.messages import Empty, GoalStatus, Message
from auranav.ros.inbox import Inbox
from auranav.ros.mapping import RosMapping
from auranav.schemas.ids import SchemaId
from auranav.schemas.messages import LegGoal, SchemaFeedback, SchemaResult

LEG_SCHEMAS = frozenset({SchemaId.MOVE_TO_TARGET, SchemaId.STAY_ON_PATH})
"""The schemas whose goal is a leg of a route."""
ACCEPT_TIMEOUT_S = 5.0
"""Bus seconds within which the schema controller must accept a goal sent from ROS."""

_log = logging.getLogger(__name__)


class SchemaActionServer:
    """One schema's ROS action server, forwarding to the bus action of the same name.

    Parameters
    ----------
    bus : Bus
        The bus (used only in its own thread).
    inbox : Inbox
        Where rospy's threads leave their work.
    mapping : RosMapping
        Message conversion.
    actionlib : module
        ROS's ``actionlib`` package.
    robot : str
        Robot name.
    schema : SchemaId
        The schema.
    accept_timeout_s : float
        Bus seconds the schema controller gets to accept a goal.
    """

    def __init__(
        self,
        bus: Bus,
        inbox: Inbox,
        mapping: RosMapping,
        actionlib: Any,
        robot: str,
        schema: SchemaId,
        *,
        accept_timeout_s: float = ACCEPT_TIMEOUT_S,
    ) -> None:
        self.bus = bus
        self.accept_timeout_s = accept_timeout_s
        self.inbox = inbox
        self.mapping = mapping
        self.schema = schema
        self.name = topics.call(robot, schema)
        msgs = mapping.ros.auranav_msgs
        self.leg = schema in LEG_SCHEMAS
        prefix = "LegSchema" if self.leg else "Schema"
        self.spec = getattr(msgs, f"{prefix}Action")
        self.result_type = getattr(msgs, f"{prefix}Result")
        self.feedback_type = getattr(msgs, f"{prefix}Feedback")
        goal_type: type[Message] = LegGoal if self.leg else Empty
        self.client = bus.action_client(self.name, goal_type, SchemaFeedback, SchemaResult)
        self._handles: dict[str, GoalHandle[Any, SchemaFeedback, SchemaResult]] = {}
        self.server = actionlib.ActionServer(
            self.name, self.spec, self._on_ros_goal, self._on_ros_cancel, auto_start=False
        )
        self.server.start()

    # rospy threads -------------------------------------------------------------------------------

    def _on_ros_goal(self, ros_goal: Any) -> None:
        self.inbox.put(lambda: self._start(ros_goal))

    def _on_ros_cancel(self, ros_goal: Any) -> None:
        goal_id = ros_goal.get_goal_id().id
        self.inbox.put(lambda: self._cancel(goal_id))

    # the bus's thread ----------------------------------------------------------------------------

    def _start(self, ros_goal: Any) -> None:
        goal: Message = self.mapping.leg_goal(ros_goal.get_goal()) if self.leg else Empty()
        ros_goal.set_accepted("sent to the schema controller")
        goal_id = ros_goal.get_goal_id().id

        def on_feedback(feedback: SchemaFeedback) -> None:
            ros_goal.publish_feedback(self.mapping.schema_feedback(feedback, self.feedback_type))

        handle = self.client.send_goal(
            goal, on_feedback=on_feedback, accept_timeout_s=self.accept_timeout_s
        )
        self._handles[goal_id] = handle
        handle.add_done_callback(lambda h: self._finish(goal_id, ros_goal, h))

    def _cancel(self, goal_id: str) -> None:
        handle = self._handles.get(goal_id)
        if handle is not None:
            handle.cancel()

    def _finish(
        self, goal_id: str, ros_goal: Any, handle: GoalHandle[Any, SchemaFeedback, SchemaResult]
    ) -> None:
        self._handles.pop(goal_id, None)
        result = self.mapping.schema_result(handle.result, self.result_type)
        status = handle.status
        if status is GoalStatus.SUCCEEDED:
            ros_goal.set_succeeded(result, handle.text)
        elif status in (GoalStatus.CANCELED, GoalStatus.PREEMPTED):
            ros_goal.set_canceled(result, handle.text or status.value)
        else:
            ros_goal.set_aborted(result, handle.text or status.value)
        _log.info("%s goal %s ended %s %s", self.name, goal_id, status.name, handle.text)
