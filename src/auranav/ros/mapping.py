"""The message mapping between auranav's bus and ROS 1, converted once, here, at the edge.

==============================  ===========================  ==============================
auranav topic (bus type)        ROS topic                    ROS type
==============================  ===========================  ==============================
``/R/cmd_vel`` DriveCommand     ``/R/cmd_vel``               geometry_msgs/Twist
``/R/odom`` Odometry            ``/R/odom`` and ``/tf``      nav_msgs/Odometry, TFMessage
``/R/pose`` PoseFix             ``/R/pose``                  geometry_msgs/PoseStamped
``/R/proximity_ring/values``    ``/R/proximity_ring/values``  std_msgs/UInt16MultiArray
``/R/proximity_floor/values``   ``/R/proximity_floor/values``  std_msgs/UInt16MultiArray
``/R/rfid_tag_list``            ``/R/rfid_tag_list``         std_msgs/UInt32MultiArray
``/R/plan_state`` PlanState     ``/R/plan_state``            auranav_msgs/PlanState
the bus clock                   ``/clock``                   rosgraph_msgs/Clock
==============================  ===========================  ==============================

Twist: ``linear.x`` is the forward speed (m/s), ``angular.z`` the turn rate (rad/s), the
other components are ignored. Odometry: frame ``R/odom``, child ``R/base_link``, the same
transform on ``/tf``. Tracking pose: frame ``map``. The arrays carry the raw readings by
sensor index with an empty layout, the AMiRo's indices (ring: 8, index 0 at the rear left,
yaw +157.5 deg, then clockwise in 45 deg steps; floor: 4, 0 FRONT_RIGHT, 1 WHEEL_RIGHT,
2 WHEEL_LEFT, 3 FRONT_LEFT); the RFID array the tag ids in range, nearest first. The AMiRo's
own driver wraps the two arrays with a header (``amiro_msgs/UInt16MultiArrayStamped``); see
the README.

Headings are yaw angles about +z (counter-clockwise from the frame's x axis), carried in ROS
as unit quaternions ``(0, 0, sin(yaw/2), cos(yaw/2))``. Stamps: a bus time ``t`` (seconds)
is ROS time ``t + offset_s`` (:class:`TimeMap`); ROS messages without a header get the bus
time of their arrival. The README's "ROS 1 bridge" section holds the same table.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, TypeVar

from auranav.bus import topics
from auranav.bus.messages import (
    FLOOR_SENSOR_COUNT,
    RAW_TICKS_MAX,
    RING_SENSOR_COUNT,
    DriveCommand,
    FloorValues,
    Message,
    Odometry,
    Pose2D,
    PoseFix,
    RfidReading,
    RingValues,
)
from auranav.errors import InputError
from auranav.planning.messages import OrderReport, PlanState, plan_state_topic
from auranav.schemas.messages import LegGoal, SchemaFeedback, SchemaResult
from auranav.services.beacon_messages import Waypoint

MAP_FRAME = "map"
"""The world frame (x right, y up, origin at the map's lower-left corner)."""
TF_TOPIC = "/tf"
"""The tf topic (tf2_msgs/TFMessage)."""
NO_TAG = -1
"""ROS stand-in for "no tag" (``None`` on the bus) in integer fields."""

Readings = TypeVar("Readings", RingValues, FloorValues)
"""The bus types of the ROS ``UInt16MultiArray`` topics (ring and floor)."""


def odom_frame(robot: str) -> str:
    """Return the odometry frame of ``robot`` (``R/odom``).

    Parameters
    ----------
    robot : str
        Robot name.

    Returns
    -------
    str
        The tf frame id.
    """
    return f"{robot}/odom"


def base_frame(robot: str) -> str:
    """Return the body frame of ``robot`` (``R/base_link``).

    Parameters
    ----------
    robot : str
        Robot name.

    Returns
    -------
    str
        The tf frame id.
    """
    return f"{robot}/base_link"


def yaw_to_quaternion(yaw_rad: float) -> tuple[float, float, float, float]:
    """Return the unit quaternion ``(x, y, z, w)`` of a rotation by ``yaw_rad`` about +z.

    Parameters
    ----------
    yaw_rad : float
        Counter-clockwise angle in radians.

    Returns
    -------
    tuple of 4 float
        ``(0, 0, sin(yaw/2), cos(yaw/2))``.
    """
    return 0.0, 0.0, math.sin(yaw_rad / 2.0), math.cos(yaw_rad / 2.0)


def quaternion_to_yaw(x: float, y: float, z: float, w: float) -> float:
    """Return the yaw (rotation about +z) of a quaternion, in radians in (-pi, pi].

    Parameters
    ----------
    x, y, z, w : float
        The quaternion (need not be normalised).

    Returns
    -------
    float
        Yaw in radians.
    """
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def same_fields(message: Message, ros_type: Any, **converted: Any) -> Any:
    """Return the ROS message of ``ros_type`` whose fields are the bus message's of one name.

    For auranav's own ROS messages (``auranav_msgs``), written with the bus types' field names.

    Parameters
    ----------
    message : Message
        The bus message.
    ros_type : type
        A generated ROS message class (its ``__slots__`` are its fields).
    **converted : Any
        Values that replace the bus message's (e.g. an enum's text).

    Returns
    -------
    ROS message
    """
    values = {name: converted.get(name, getattr(message, name)) for name in ros_type.__slots__}
    return ros_type(**values)


@dataclass(frozen=True)
class TimeMap:
    """Bus time <-> ROS time: ``ros_s = bus_s + offset_s``.

    Parameters
    ----------
    offset_s : float
        ROS time of bus time 0, in seconds (0 when the bridge publishes the bus clock on
        ``/clock``).
    """

    offset_s: float = 0.0

    def to_ros_s(self, bus_s: float) -> float:
        """Return the ROS time of bus time ``bus_s``.

        Parameters
        ----------
        bus_s : float
            Seconds of the bus clock.

        Returns
        -------
        float
            Seconds of ROS time.
        """
        return bus_s + self.offset_s

    def to_bus_s(self, ros_s: float) -> float:
        """Return the bus time of ROS time ``ros_s``.

        Parameters
        ----------
        ros_s : float
            Seconds of ROS time.

        Returns
        -------
        float
            Seconds of the bus clock.
        """
        return ros_s - self.offset_s


def robot_topics(ros: Any, robot: str) -> list[tuple[str, type[Message], Any]]:
    """Return the robot's topics the bus publishes and ROS receives: (name, bus type, ROS type).

    Parameters
    ----------
    ros : RosModules
        The ROS message modules.
    robot : str
        Robot name.

    Returns
    -------
    list of (str, type, type)
        Odometry, tracking pose, ring, floor, RFID and plan state (the drive command goes the
        other way in mode sim).
    """
    return [
        (topics.odom(robot), Odometry, ros.nav_msgs.Odometry),
        (topics.pose(robot), PoseFix, ros.geometry_msgs.PoseStamped),
        (topics.proximity_ring(robot), RingValues, ros.std_msgs.UInt16MultiArray),
        (topics.proximity_floor(robot), FloorValues, ros.std_msgs.UInt16MultiArray),
        (topics.rfid_tag_list(robot), RfidReading, ros.std_msgs.UInt32MultiArray),
        (plan_state_topic(robot), PlanState, ros.auranav_msgs.PlanState),
    ]


class RosMapping:
    """Convert messages between the bus and ROS (ROS's message modules injected).

    Parameters
    ----------
    ros : Any
        An object with the ROS message modules as attributes ``std_msgs``, ``geometry_msgs``,
        ``nav_msgs``, ``tf2_msgs``, ``rosgraph_msgs``, ``auranav_msgs`` (each the package's
        ``msg`` module) and ``Time`` (``genpy.Time`` or ``rospy.Time``); see
        :func:`auranav.ros.ros_modules.load_ros_modules`.
    time : TimeMap
        How bus stamps become ROS stamps.
    """

    def __init__(self, ros: Any, time: TimeMap) -> None:
        self.ros = ros
        self.time = time

    # --- stamps ---------------------------------------------------------------------------------

    def stamp(self, bus_s: float) -> Any:
        """Return the ROS time of bus time ``bus_s`` (never negative).

        Parameters
        ----------
        bus_s : float
            Seconds of the bus clock.

        Returns
        -------
        genpy.Time
        """
        return self.ros.Time.from_sec(max(0.0, self.time.to_ros_s(bus_s)))

    def header(self, bus_s: float, frame_id: str) -> Any:
        """Return a ``std_msgs/Header`` stamped at ``bus_s`` in ``frame_id``.

        Parameters
        ----------
        bus_s : float
            Seconds of the bus clock.
        frame_id : str
            The frame.

        Returns
        -------
        std_msgs/Header
        """
        return self.ros.std_msgs.Header(stamp=self.stamp(bus_s), frame_id=frame_id)

    def clock(self, bus_s: float) -> Any:
        """Return the ``rosgraph_msgs/Clock`` of bus time ``bus_s``.

        Parameters
        ----------
        bus_s : float
            Seconds of the bus clock.

        Returns
        -------
        rosgraph_msgs/Clock
        """
        return self.ros.rosgraph_msgs.Clock(clock=self.stamp(bus_s))

    # --- bus -> ROS -----------------------------------------------------------------------------

    def twist(self, command: DriveCommand) -> Any:
        """Return the ``geometry_msgs/Twist`` of a drive command.

        Parameters
        ----------
        command : DriveCommand
            Forward speed and turn rate.

        Returns
        -------
        geometry_msgs/Twist
        """
        g = self.ros.geometry_msgs
        return g.Twist(
            linear=g.Vector3(command.v_mps, 0.0, 0.0),
            angular=g.Vector3(0.0, 0.0, command.omega_radps),
        )

    def _pose(self, pose: Pose2D) -> Any:
        g = self.ros.geometry_msgs
        return g.Pose(
            position=g.Point(pose.x_m, pose.y_m, 0.0),
            orientation=g.Quaternion(*yaw_to_quaternion(pose.theta_rad)),
        )

    def odometry(self, robot: str, odom: Odometry) -> Any:
        """Return the ``nav_msgs/Odometry`` of ``robot``'s wheel odometry.

        Parameters
        ----------
        robot : str
            Robot name (frames ``R/odom`` -> ``R/base_link``).
        odom : Odometry
            The bus message.

        Returns
        -------
        nav_msgs/Odometry
        """
        g, n = self.ros.geometry_msgs, self.ros.nav_msgs
        return n.Odometry(
            header=self.header(odom.stamp_s, odom_frame(robot)),
            child_frame_id=base_frame(robot),
            pose=g.PoseWithCovariance(pose=self._pose(odom.pose)),
            twist=g.TwistWithCovariance(
                twist=g.Twist(
                    linear=g.Vector3(odom.v_mps, 0.0, 0.0),
                    angular=g.Vector3(0.0, 0.0, odom.omega_radps),
                )
            ),
        )

    def odom_transform(self, robot: str, odom: Odometry) -> Any:
        """Return the ``tf2_msgs/TFMessage`` with the transform ``R/odom`` -> ``R/base_link``.

        Parameters
        ----------
        robot : str
            Robot name.
        odom : Odometry
            The bus message.

        Returns
        -------
        tf2_msgs/TFMessage
        """
        g = self.ros.geometry_msgs
        pose = odom.pose
        transform = g.TransformStamped(
            header=self.header(odom.stamp_s, odom_frame(robot)),
            child_frame_id=base_frame(robot),
            transform=g.Transform(
                translation=g.Vector3(pose.x_m, pose.y_m, 0.0),
                rotation=g.Quaternion(*yaw_to_quaternion(pose.theta_rad)),
            ),
        )
        return self.ros.tf2_msgs.TFMessage(transforms=[transform])

    def pose_stamped(self, fix: PoseFix) -> Any:
        """Return the ``geometry_msgs/PoseStamped`` of a tracking fix (frame ``map``).

        Parameters
        ----------
        fix : PoseFix
            The bus message.

        Returns
        -------
        geometry_msgs/PoseStamped
        """
        return self.ros.geometry_msgs.PoseStamped(
            header=self.header(fix.stamp_s, fix.frame), pose=self._pose(fix.pose)
        )

    def sensor_array(self, reading: RingValues | FloorValues | RfidReading) -> Any:
        """Return the ROS array of a ring, floor or RFID reading (a plain array, empty layout).

        Parameters
        ----------
        reading : RingValues, FloorValues or RfidReading
            The bus message.

        Returns
        -------
        std_msgs/UInt16MultiArray or std_msgs/UInt32MultiArray
            Ring and floor: ``data[i]`` is sensor ``i``'s raw value (ring: 8, 0 at the rear
            left, then clockwise; floor: 4, 0 FRONT_RIGHT .. 3 FRONT_LEFT) in a
            ``UInt16MultiArray``; RFID: the tag ids in range, nearest first, in a
            ``UInt32MultiArray``.
        """
        std = self.ros.std_msgs
        if isinstance(reading, RfidReading):
            return std.UInt32MultiArray(data=list(reading.tag_ids))
        return std.UInt16MultiArray(data=list(reading.ticks))

    def plan_state(self, state: PlanState) -> Any:
        """Return the ``auranav_msgs/PlanState`` of a plan sequencer's state.

        Parameters
        ----------
        state : PlanState
            The bus message.

        Returns
        -------
        auranav_msgs/PlanState
        """
        return same_fields(state, self.ros.auranav_msgs.PlanState)

    def order_report(self, report: OrderReport) -> Any:
        """Return the ``auranav_msgs/OrderReport`` of an order's status.

        Parameters
        ----------
        report : OrderReport
            The bus message.

        Returns
        -------
        auranav_msgs/OrderReport
        """
        return same_fields(report, self.ros.auranav_msgs.OrderReport, status=report.status.value)

    def schema_result(self, result: SchemaResult | None, result_type: Any) -> Any:
        """Return an action result (``auranav_msgs/<Action>Result``) of a schema's result.

        Parameters
        ----------
        result : SchemaResult or None
            The bus result (None: an empty result).
        result_type : type
            The generated result class.

        Returns
        -------
        auranav_msgs/LegSchemaResult or auranav_msgs/SchemaResult
        """
        if result is None:
            return result_type(tag_id=NO_TAG)
        return result_type(
            schema=result.schema,
            success=result.success,
            reason=result.reason,
            event=result.event.value if result.event is not None else "",
            tag_id=NO_TAG if result.tag_id is None else result.tag_id,
            next_leg_key=result.next_leg_key or "",
        )

    def schema_feedback(self, feedback: SchemaFeedback, feedback_type: Any) -> Any:
        """Return an action feedback of a schema's feedback.

        Parameters
        ----------
        feedback : SchemaFeedback
            The bus feedback.
        feedback_type : type
            The generated feedback class.

        Returns
        -------
        auranav_msgs/LegSchemaFeedback or auranav_msgs/SchemaFeedback
        """
        return feedback_type(schema=feedback.schema, text=feedback.text)

    def to_ros(self, topic: str, message: Message) -> list[tuple[str, Any]]:
        """Return the ROS (topic, message) pairs of one bus message on ``topic`` (the table).

        Parameters
        ----------
        topic : str
            The bus topic (``/R/...``: its first segment names the robot).
        message : Message
            A message of the table's bus types.

        Returns
        -------
        list of (str, ROS message)
            Odometry gives two (``/R/odom`` and ``/tf``), the others one; a type outside the
            table gives none.
        """
        robot = topic.split("/")[1]
        if isinstance(message, Odometry):
            return [
                (topic, self.odometry(robot, message)),
                (TF_TOPIC, self.odom_transform(robot, message)),
            ]
        converters: dict[type[Message], Any] = {
            PoseFix: self.pose_stamped,
            RingValues: self.sensor_array,
            FloorValues: self.sensor_array,
            RfidReading: self.sensor_array,
            DriveCommand: self.twist,
            PlanState: self.plan_state,
        }
        convert = converters.get(type(message))
        return [] if convert is None else [(topic, convert(message))]

    # --- ROS -> bus -----------------------------------------------------------------------------

    @staticmethod
    def drive_command(twist: Any, stamp_s: float) -> DriveCommand:
        """Return the drive command of a ``geometry_msgs/Twist`` (other components ignored).

        Parameters
        ----------
        twist : geometry_msgs/Twist
            The ROS message.
        stamp_s : float
            Bus time of its arrival.

        Returns
        -------
        DriveCommand
        """
        return DriveCommand(float(twist.linear.x), float(twist.angular.z), stamp_s)

    @staticmethod
    def pose2d(pose: Any) -> Pose2D:
        """Return the planar pose of a ``geometry_msgs/Pose`` (x, y, yaw).

        Parameters
        ----------
        pose : geometry_msgs/Pose
            The ROS pose.

        Returns
        -------
        Pose2D
        """
        return RosMapping.planar(pose.position, pose.orientation)

    @staticmethod
    def planar(position: Any, orientation: Any) -> Pose2D:
        """Return the planar pose of a position and an orientation (x, y, yaw; z dropped).

        Parameters
        ----------
        position : geometry_msgs/Point or Vector3
            Position in metres.
        orientation : geometry_msgs/Quaternion
            Orientation.

        Returns
        -------
        Pose2D
        """
        q = orientation
        return Pose2D(float(position.x), float(position.y), quaternion_to_yaw(q.x, q.y, q.z, q.w))

    def bus_odometry(self, odom: Any, stamp_s: float) -> Odometry:
        """Return the bus odometry of a ``nav_msgs/Odometry``.

        Parameters
        ----------
        odom : nav_msgs/Odometry
            The ROS message.
        stamp_s : float
            Its bus time (from its header, see :meth:`RosBridge.bus_stamp`).

        Returns
        -------
        Odometry
        """
        twist = odom.twist.twist
        return Odometry(
            self.pose2d(odom.pose.pose),
            float(twist.linear.x),
            float(twist.angular.z),
            stamp_s,
        )

    def bus_pose_fix(self, pose: Any, stamp_s: float) -> PoseFix:
        """Return the tracking fix of a ``geometry_msgs/PoseStamped`` in ``map``.

        Parameters
        ----------
        pose : geometry_msgs/PoseStamped
            The ROS message; its frame must be ``map`` (or empty).
        stamp_s : float
            Its bus time.

        Returns
        -------
        PoseFix

        Raises
        ------
        InputError
            If the pose is in another frame.
        """
        frame = pose.header.frame_id.lstrip("/")
        if frame not in ("", MAP_FRAME):
            raise InputError(f"a map pose must be in frame {MAP_FRAME!r}, got {frame!r}")
        return PoseFix(self.pose2d(pose.pose), stamp_s, MAP_FRAME)

    @staticmethod
    def readings(array: Any, kind: type[Readings], stamp_s: float, what: str) -> Readings:
        """Return the ring or floor readings of a ``UInt16MultiArray`` (clamped to 0..65535).

        Parameters
        ----------
        array : std_msgs/UInt16MultiArray
            The ROS message (plain array or with a one-dimensional layout: ``data_offset``
            values are skipped).
        kind : type
            :class:`RingValues` (8 readings) or :class:`FloorValues` (4).
        stamp_s : float
            Bus time of its arrival.
        what : str
            Topic, for the error.

        Returns
        -------
        RingValues or FloorValues

        Raises
        ------
        InputError
            If it holds another number of readings.
        """
        count = RING_SENSOR_COUNT if kind is RingValues else FLOOR_SENSOR_COUNT
        data = list(array.data)[array.layout.data_offset :]
        if len(data) != count:
            raise InputError(f"{what}: expected {count} readings, got {len(data)}")
        return kind(tuple(min(RAW_TICKS_MAX, max(0, int(v))) for v in data), stamp_s)

    @staticmethod
    def rfid_reading(array: Any, stamp_s: float) -> RfidReading:
        """Return the tags of a ``UInt32MultiArray``.

        Parameters
        ----------
        array : std_msgs/UInt32MultiArray
            The ROS message.
        stamp_s : float
            Bus time of its arrival.

        Returns
        -------
        RfidReading
        """
        return RfidReading(tuple(int(v) for v in array.data), stamp_s)

    @staticmethod
    def leg_goal(goal: Any) -> LegGoal:
        """Return the bus goal of an ``auranav_msgs/LegSchemaGoal`` (``last_tag`` -1: None).

        Parameters
        ----------
        goal : auranav_msgs/LegSchemaGoal
            The ROS goal.

        Returns
        -------
        LegGoal
        """
        last = int(goal.last_tag)
        return LegGoal(int(goal.initial_tag), int(goal.target_tag), None if last < 0 else last)


WAYPOINT_NAMES = tuple(w.value for w in Waypoint)
"""The values ``event`` of a move-to-target result takes (besides "")."""
