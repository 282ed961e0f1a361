"""Mode ``sim``: auranav's (simulated) robots appear in ROS as the AMiRo's driver presents them.

Per robot ``R``: the bus's ``/R/odom``, ``/R/pose``, ``/R/proximity_ring/values``,
``/R/proximity_floor/values``, ``/R/rfid_tag_list`` and ``/R/plan_state`` are published in ROS
(types and conversions in :mod:`auranav.ros.mapping`; odometry also as the tf
``R/odom -> R/base_link``); a ``geometry_msgs/Twist`` on ROS's ``/R/cmd_vel`` becomes a
:class:`~auranav.bus.messages.DriveCommand` on the bus; every motor schema is an actionlib server
``/R/call_<schema>`` (:mod:`auranav.ros.schema_actions`); the mission planner's services are ROS
services (:mod:`auranav.ros.mission_services`). ``/clock`` carries the bus clock, so ROS nodes
with ``use_sim_time`` see the fleet's time.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import partial
from typing import Any

from auranav.bus import topics
from auranav.bus.bus import Bus, Publisher
from auranav.bus.executor import Executor
from auranav.bus.messages import (
    DriveCommand,
    Message,
)
from auranav.ros.inbox import Inbox
from auranav.ros.mapping import TF_TOPIC, RosMapping, robot_topics
from auranav.ros.mission_services import MissionServices
from auranav.ros.schema_actions import ACCEPT_TIMEOUT_S, SchemaActionServer
from auranav.schemas.ids import SchemaId

CLOCK_HZ = 100.0
"""Rate of ``/clock`` in bus time (rates measured against it are good to 1 %)."""
INBOX_HZ = 200.0
"""Rate at which ROS input is handed to the bus (bus time)."""
QUEUE_SIZE = 10
"""rospy publisher queue size."""


class SimBridge:
    """Publish simulated robots in ROS and take their commands, goals and orders from ROS.

    Parameters
    ----------
    bus : Bus
        The fleet's bus.
    robots : sequence of str
        The robots to bridge.
    mapping : RosMapping
        Message conversion (its time map: bus time = ROS time).
    rospy, actionlib : module
        ROS's client library and actionlib (``rospy.init_node`` already called).
    mission : bool
        Also serve the mission planner's services.
    accept_timeout_s : float
        Bus seconds the schema controller gets to accept a goal sent from ROS (more when it
        is a process of its own, see :data:`~auranav.runtime.nodes.REMOTE_ACCEPT_TIMEOUT_S`).
    """

    def __init__(
        self,
        bus: Bus,
        robots: Sequence[str],
        mapping: RosMapping,
        rospy: Any,
        actionlib: Any,
        *,
        mission: bool = True,
        accept_timeout_s: float = ACCEPT_TIMEOUT_S,
    ) -> None:
        self.bus = bus
        self.accept_timeout_s = accept_timeout_s
        self.robots = tuple(robots)
        self.mapping = mapping
        self.rospy = rospy
        self.actionlib = actionlib
        self.inbox = Inbox()
        ros = mapping.ros
        self._clock = rospy.Publisher("/clock", ros.rosgraph_msgs.Clock, queue_size=QUEUE_SIZE)
        self._out: dict[str, Any] = {
            TF_TOPIC: rospy.Publisher(TF_TOPIC, ros.tf2_msgs.TFMessage, queue_size=100)
        }
        self._commands: dict[str, Publisher[DriveCommand]] = {}
        self.actions: list[SchemaActionServer] = []
        self._ros_subscribers: list[Any] = []
        for robot in self.robots:
            self._bridge_robot(robot)
        self.mission = MissionServices(bus, self.inbox, mapping, rospy) if mission else None

    def _publisher(self, name: str, ros_type: Any) -> Any:
        return self.rospy.Publisher(name, ros_type, queue_size=QUEUE_SIZE)

    def _bridge_robot(self, robot: str) -> None:
        bus, m, ros = self.bus, self.mapping, self.mapping.ros
        for topic, bus_type, ros_type in robot_topics(ros, robot):
            self._out[topic] = self._publisher(topic, ros_type)
            bus.subscribe(topic, bus_type, partial(self._forward, topic))
        command = bus.publisher(topics.cmd_vel(robot), DriveCommand)
        self._commands[robot] = command

        def on_twist(twist: Any) -> None:
            self.inbox.put(lambda: command.publish(m.drive_command(twist, self.bus.clock.now_s())))

        self._ros_subscribers.append(
            self.rospy.Subscriber(topics.cmd_vel(robot), ros.geometry_msgs.Twist, on_twist)
        )
        for schema in SchemaId:
            self.actions.append(
                SchemaActionServer(
                    bus,
                    self.inbox,
                    m,
                    self.actionlib,
                    robot,
                    schema,
                    accept_timeout_s=self.accept_timeout_s,
                )
            )

    def _forward(self, topic: str, message: Message) -> None:
        for ros_topic, ros_message in self.mapping.to_ros(topic, message):
            self._out[ros_topic].publish(ros_message)

    def publish_clock(self) -> None:
        """Publish the bus time on ``/clock``."""
        self._clock.publish(self.mapping.clock(self.bus.clock.now_s()))

    def add_to(self, executor: Executor) -> None:
        """Schedule the inbox and ``/clock`` on the fleet's executor.

        Parameters
        ----------
        executor : Executor
            The executor of the fleet's bus.
        """
        executor.add(self.inbox.drain, rate_hz=INBOX_HZ, name="ros-inbox")
        executor.add(self.publish_clock, rate_hz=CLOCK_HZ, name="ros-clock")

    def close(self) -> None:
        """Stop the ROS side (subscribers, services)."""
        for subscriber in self._ros_subscribers:
            subscriber.unregister()
        if self.mission is not None:
            self.mission.close()
