"""Mode ``robot``: auranav drives robots that live in ROS (an AMiRo, any diff-drive robot).

Per robot ``R`` the bridge reads ROS's ``/R/odom`` (nav_msgs/Odometry),
``/R/proximity_ring/values`` and ``/R/proximity_floor/values`` (std_msgs/UInt16MultiArray), the
map pose (``/R/pose`` geometry_msgs/PoseStamped in ``map``, or the tf ``map`` -> ``R/base_link``)
and ``/R/rfid_tag_list`` (std_msgs/UInt32MultiArray) and publishes them on the bus; the bus's
drive commands go to ROS's ``/R/cmd_vel`` (geometry_msgs/Twist).

- **Stamps**: a ROS header stamp keeps its *age*: bus stamp = bus time of arrival minus
  (ROS now - header stamp), so a late message looks late to the schemas whatever the two
  clocks are. Messages without a header are stamped on arrival.
- **Watchdog**: when no drive command came for :data:`WATCHDOG_S` (0.3 s, as the simulator's),
  the bridge publishes one zero Twist (again after every new command that then stops).
- **Stale inputs**: nothing is invented: when a robot's topics stop, the bus topics stop, and
  the schemas fail the order for a stale input, as in simulation.
- **No RFID** (``rfid=False``): the bridge reads the tags itself from the map pose: every tag
  within the robot's RFID range (0.10 m) of the pose, nearest first, so the plan switches legs
  by the robot's position along the leg instead of a tag read.
- :meth:`RobotBridge.stop_robots` publishes a zero Twist to every robot (the bridge's last act
  on SIGTERM).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from typing import Any

from auranav.bus import topics
from auranav.bus.bus import Bus, Publisher
from auranav.bus.executor import Executor
from auranav.bus.messages import (
    DriveCommand,
    FloorValues,
    Odometry,
    PoseFix,
    RfidReading,
    RingValues,
)
from auranav.ros.inbox import Inbox
from auranav.ros.mapping import MAP_FRAME, RosMapping, base_frame
from auranav.ros.mission_services import MissionServices

WATCHDOG_S = 0.3
"""No drive command for this long (bus seconds): the bridge sends a zero Twist."""
WATCHDOG_HZ = 50.0
"""Rate of the watchdog check."""
INBOX_HZ = 500.0
"""Rate at which ROS input is handed to the bus."""
TF_POSE_HZ = 15.0
"""Rate of the map pose looked up from tf (the tracking rate of the Teleworkbench)."""
RFID_RANGE_M = 0.10
"""Reading range of the AMiRo's RFID reader (a tag reads within this of the robot centre)."""
QUEUE_SIZE = 10
"""rospy queue size."""

_log = logging.getLogger(__name__)


class _Drive:
    """A robot's drive: the Twist publisher and the watchdog's state."""

    def __init__(self, publisher: Any) -> None:
        self.publisher = publisher
        self.last_command_s = -math.inf
        self.zeroed = True


class RobotBridge:
    """Feed robots' ROS topics to the bus and their drive commands back to ROS.

    Parameters
    ----------
    bus : Bus
        The bus of the schema controllers and planners (a wall clock).
    robots : sequence of str
        The robots.
    mapping : RosMapping
        Message conversion.
    rospy : module
        ROS's client library (node initialised).
    tags : sequence
        The world's tags (``id``, ``x_m``, ``y_m``), for robots without RFID.
    rfid : bool
        The robots publish ``/R/rfid_tag_list``; False: tag reads from the map pose.
    pose_source : str
        ``topic`` (``/R/pose``) or ``tf`` (``map`` -> ``R/base_link``).
    mission : bool
        Also serve the mission planner's services in ROS.
    """

    def __init__(
        self,
        bus: Bus,
        robots: Sequence[str],
        mapping: RosMapping,
        rospy: Any,
        *,
        tags: Sequence[Any] = (),
        rfid: bool = True,
        pose_source: str = "topic",
        mission: bool = True,
    ) -> None:
        self.bus = bus
        self.robots = tuple(robots)
        self.mapping = mapping
        self.rospy = rospy
        self.rfid = rfid
        self.pose_source = pose_source
        self.tags = tuple((int(t.id), float(t.x_m), float(t.y_m)) for t in tags)
        self.inbox = Inbox()
        self.drives: dict[str, _Drive] = {}
        self._fix_out: dict[str, Publisher[PoseFix]] = {}
        self._rfid_out: dict[str, Publisher[RfidReading]] = {}
        self._subscribers: list[Any] = []
        self._tf_buffer: Any = None
        if pose_source == "tf":
            import importlib

            tf2_ros = importlib.import_module("tf2_ros")
            self._tf_buffer = tf2_ros.Buffer()
            self._tf_listener = tf2_ros.TransformListener(self._tf_buffer)
        for robot in self.robots:
            self._bridge_robot(robot)
        self.mission = MissionServices(bus, self.inbox, mapping, rospy) if mission else None

    # --- wiring -----------------------------------------------------------------------------

    def _subscribe(self, name: str, ros_type: Any, on_message: Any) -> None:
        self._subscribers.append(
            self.rospy.Subscriber(name, ros_type, on_message, queue_size=QUEUE_SIZE)
        )

    def _arrival(self, header: Any | None) -> float:
        """Bus stamp of a message arriving now (rospy thread): its ROS age kept."""
        now_s = self.bus.clock.now_s()
        if header is None or header.stamp.is_zero():
            return now_s
        age_s = float(self.rospy.get_time() - header.stamp.to_sec())
        return now_s - max(0.0, age_s)

    def _bridge_robot(self, robot: str) -> None:
        bus, m, ros, put = self.bus, self.mapping, self.mapping.ros, self.inbox.put
        odom_out = bus.publisher(topics.odom(robot), Odometry)
        ring_out = bus.publisher(topics.proximity_ring(robot), RingValues)
        floor_out = bus.publisher(topics.proximity_floor(robot), FloorValues)
        self._fix_out[robot] = bus.publisher(topics.pose(robot), PoseFix)
        self._rfid_out[robot] = bus.publisher(topics.rfid_tag_list(robot), RfidReading)
        ring_name, floor_name = topics.proximity_ring(robot), topics.proximity_floor(robot)

        def on_odom(msg: Any) -> None:
            stamp = self._arrival(msg.header)
            put(lambda: odom_out.publish(m.bus_odometry(msg, stamp)))

        def on_ring(msg: Any) -> None:
            stamp = self._arrival(None)
            put(lambda: ring_out.publish(m.readings(msg, RingValues, stamp, ring_name)))

        def on_floor(msg: Any) -> None:
            stamp = self._arrival(None)
            put(lambda: floor_out.publish(m.readings(msg, FloorValues, stamp, floor_name)))

        self._subscribe(topics.odom(robot), ros.nav_msgs.Odometry, on_odom)
        self._subscribe(ring_name, ros.std_msgs.UInt16MultiArray, on_ring)
        self._subscribe(floor_name, ros.std_msgs.UInt16MultiArray, on_floor)
        if self.pose_source == "topic":

            def on_pose(msg: Any) -> None:
                stamp = self._arrival(msg.header)
                put(lambda: self._publish_fix(robot, m.bus_pose_fix(msg, stamp)))

            self._subscribe(topics.pose(robot), ros.geometry_msgs.PoseStamped, on_pose)
        if self.rfid:
            rfid_out = self._rfid_out[robot]

            def on_rfid(msg: Any) -> None:
                stamp = self._arrival(None)
                put(lambda: rfid_out.publish(m.rfid_reading(msg, stamp)))

            self._subscribe(topics.rfid_tag_list(robot), ros.std_msgs.UInt32MultiArray, on_rfid)
        drive = _Drive(
            self.rospy.Publisher(
                topics.cmd_vel(robot), ros.geometry_msgs.Twist, queue_size=QUEUE_SIZE
            )
        )
        self.drives[robot] = drive

        def on_command(command: DriveCommand) -> None:
            drive.publisher.publish(m.twist(command))
            drive.last_command_s = self.bus.clock.now_s()
            drive.zeroed = command.v_mps == 0.0 and command.omega_radps == 0.0

        bus.subscribe(topics.cmd_vel(robot), DriveCommand, on_command)

    def _publish_fix(self, robot: str, fix: PoseFix) -> None:
        self._fix_out[robot].publish(fix)
        if not self.rfid:
            self._rfid_out[robot].publish(RfidReading(self.tags_in_range(fix), fix.stamp_s))

    def tags_in_range(self, fix: PoseFix) -> tuple[int, ...]:
        """Return the tags within :data:`RFID_RANGE_M` of a map pose, nearest first.

        Parameters
        ----------
        fix : PoseFix
            The map pose.

        Returns
        -------
        tuple of int
        """
        x, y = fix.pose.x_m, fix.pose.y_m
        near = sorted(
            (math.hypot(tx - x, ty - y), tag_id)
            for tag_id, tx, ty in self.tags
            if math.hypot(tx - x, ty - y) <= RFID_RANGE_M
        )
        return tuple(tag_id for _, tag_id in near)

    # --- jobs -------------------------------------------------------------------------------

    def watchdog(self) -> None:
        """Send a zero Twist to every robot whose commands stopped :data:`WATCHDOG_S` ago."""
        now = self.bus.clock.now_s()
        for robot, drive in self.drives.items():
            if not drive.zeroed and now - drive.last_command_s > WATCHDOG_S:
                drive.publisher.publish(self.mapping.twist(DriveCommand(0.0, 0.0, now)))
                drive.zeroed = True
                _log.warning("%s: no drive command for %.2f s: zero Twist sent", robot, WATCHDOG_S)

    def poll_tf(self) -> None:
        """Look the map poses up in tf (pose source ``tf``)."""
        if self._tf_buffer is None:
            return
        rospy = self.rospy
        for robot in self.robots:
            try:
                transform = self._tf_buffer.lookup_transform(
                    MAP_FRAME, base_frame(robot), rospy.Time(0)
                )
            except Exception:  # not (yet) in tf: the fix simply goes stale
                continue
            t = transform.transform
            header = transform.header
            stamp = self._arrival(header)
            pose = self.mapping.planar(t.translation, t.rotation)
            self._publish_fix(robot, PoseFix(pose, stamp, MAP_FRAME))

    def add_to(self, executor: Executor) -> None:
        """Schedule the inbox, the watchdog and (pose source tf) the tf look-ups.

        Parameters
        ----------
        executor : Executor
            The executor of the bus.
        """
        executor.add(self.inbox.drain, rate_hz=INBOX_HZ, name="ros-inbox")
        executor.add(self.watchdog, rate_hz=WATCHDOG_HZ, name="ros-watchdog")
        if self._tf_buffer is not None:
            executor.add(self.poll_tf, rate_hz=TF_POSE_HZ, name="ros-tf-pose")

    def stop_robots(self) -> None:
        """Publish a zero Twist to every robot (before the bridge goes)."""
        now = self.bus.clock.now_s()
        for robot, drive in self.drives.items():
            drive.publisher.publish(self.mapping.twist(DriveCommand(0.0, 0.0, now)))
            drive.zeroed = True
            _log.info("%s: zero Twist sent (bridge stopping)", robot)

    def close(self) -> None:
        """Stop the ROS side."""
        for subscriber in self._subscribers:
            subscriber.unregister()
        if self.mission is not None:
            self.mission.close()
