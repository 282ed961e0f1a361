"""An MCAP recording with Foxglove's well-known schemas: opens in Foxglove as it is.

Written with the official ``foxglove-sdk`` (its typed message classes and MCAP writer, protobuf
encoding, schemas embedded in the file), on a context of its own per recording (no global SDK
state). Every message is stamped with its bus time (``log_time``, nanoseconds) and carries the
same time in its header. Channels, all in frame ``map`` (world frame, metres, z up):

============  ======================  ===========================================================
topic         schema                  content
============  ======================  ===========================================================
``/map``      ``foxglove.SceneUpdate``  once: every track's centre line (line strips, the drawn
                                      line width), tags (small cubes) and station names
``/robots``   ``foxglove.SceneUpdate``  every frame: one entity per robot: body (cylinder,
                                      0.099 m), heading arrow, label ``name: state (hold)``
``/vectors``  ``foxglove.SceneUpdate``  every frame: per robot one arrow per active motor
                                      schema (2 s per m/s long) and their sum (black)
``/legs``     ``foxglove.SceneUpdate``  when a robot's leg changes: the leg's centre line
``/R/pose``   ``foxglove.PoseInFrame``  every frame, per robot
``/events``   ``foxglove.Log``          plan state and hold changes, order status changes,
                                      collisions
============  ======================  ===========================================================

Open the file in Foxglove, add a 3D panel (display frame ``map``) and a Log panel.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import foxglove
from foxglove.channels import LogChannel, PoseInFrameChannel, SceneUpdateChannel
from foxglove.messages import (
    ArrowPrimitive,
    Color,
    CubePrimitive,
    CylinderPrimitive,
    LinePrimitive,
    LinePrimitiveLineType,
    Log,
    Point3,
    Pose,
    PoseInFrame,
    Quaternion,
    SceneEntity,
    SceneEntityDeletion,
    SceneEntityDeletionType,
    SceneUpdate,
    TextPrimitive,
    Timestamp,
    Vector3,
)
from foxglove.messages import LogLevel as FoxgloveLogLevel

from auranav.errors import InputError
from auranav.scenario.fleet_frame import FleetFrame, RobotSnapshot
from auranav.scenario.recorder import LogEntry, LogLevel, RecordingOutput, RecordingScene
from auranav.viz.video import OTHER_COLOUR, ROBOT_COLOURS, SCHEMA_COLOURS

FRAME_ID = "map"
"""The frame of every entity and pose."""
ROBOT_RADIUS_M = 0.0495
"""AMiRo body radius."""
ROBOT_HEIGHT_M = 0.04
"""Height of the drawn body."""
ARROW_S = 2.0
"""A motor action of v m/s is drawn ``ARROW_S * v`` metres long (as in the video)."""

_LEVELS = {
    LogLevel.DEBUG: FoxgloveLogLevel.Debug,
    LogLevel.INFO: FoxgloveLogLevel.Info,
    LogLevel.WARNING: FoxgloveLogLevel.Warning,
    LogLevel.ERROR: FoxgloveLogLevel.Error,
}


def _stamp(time_s: float) -> Timestamp:
    ns = max(0, int(round(time_s * 1e9)))
    return Timestamp(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)


def _ns(time_s: float) -> int:
    return max(0, int(round(time_s * 1e9)))


def _colour(rgb: tuple[int, int, int], alpha: float = 1.0) -> Color:
    return Color(r=rgb[0] / 255, g=rgb[1] / 255, b=rgb[2] / 255, a=alpha)


def _yaw(heading_rad: float) -> Quaternion:
    return Quaternion(x=0.0, y=0.0, z=math.sin(heading_rad / 2), w=math.cos(heading_rad / 2))


def _pose(x_m: float, y_m: float, z_m: float = 0.0, heading_rad: float = 0.0) -> Pose:
    return Pose(position=Vector3(x=x_m, y=y_m, z=z_m), orientation=_yaw(heading_rad))


def _arrow(
    x_m: float, y_m: float, vx: float, vy: float, colour: Color, z_m: float
) -> ArrowPrimitive:
    length = ARROW_S * math.hypot(vx, vy)
    head = min(0.03, 0.4 * length)
    return ArrowPrimitive(
        pose=_pose(x_m, y_m, z_m, math.atan2(vy, vx)),
        shaft_length=max(0.0, length - head),
        shaft_diameter=0.006,
        head_length=head,
        head_diameter=0.018,
        color=colour,
    )


class McapOutput(RecordingOutput):
    """Write a run to an MCAP file with Foxglove schemas.

    Parameters
    ----------
    path : str or path-like
        Target ``.mcap`` file; its folder must exist. Written under a temporary name and moved
        into place on :meth:`close`.
    """

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        self._tmp = self.path.with_name(f".{self.path.name}.part")
        self._context: foxglove.Context | None = None
        self._writer: foxglove.mcap.MCAPWriter | None = None
        self._colours: dict[str, tuple[int, int, int]] = {}
        self._legs: dict[str, str] = {}
        self._scene: RecordingScene | None = None
        self._poses: dict[str, PoseInFrameChannel] = {}
        self.messages = 0
        """Messages written so far."""

    def open(self, scene: RecordingScene) -> None:
        """Create the file and its channels.

        Parameters
        ----------
        scene : RecordingScene
            The world and robots.
        """
        self._scene = scene
        self._context = context = foxglove.Context()
        try:
            self._writer = foxglove.open_mcap(self._tmp, allow_overwrite=True, context=context)
        except Exception as error:  # the SDK raises its own error types
            raise InputError(f"recording {self.path}: cannot write: {error}") from None
        self._map = SceneUpdateChannel("/map", context=context)
        self._robots = SceneUpdateChannel("/robots", context=context)
        self._vectors = SceneUpdateChannel("/vectors", context=context)
        self._leg_channel = SceneUpdateChannel("/legs", context=context)
        self._events = LogChannel("/events", context=context)
        for i, robot in enumerate(scene.robots):
            self._colours[robot] = ROBOT_COLOURS[i % len(ROBOT_COLOURS)]
            self._poses[robot] = PoseInFrameChannel(f"/{robot}/pose", context=context)
        self._map_written = False

    def _map_update(self, time_s: float) -> SceneUpdate:
        scene = self._scene
        assert scene is not None
        stamp = _stamp(time_s)
        width = scene.graph.network.line_width_m
        grey = Color(r=0.15, g=0.15, b=0.15, a=1.0)
        lines = [
            LinePrimitive(
                type=LinePrimitiveLineType.LineStrip,
                pose=_pose(0.0, 0.0),
                thickness=width,
                scale_invariant=False,
                points=[Point3(x=float(x), y=float(y), z=0.0) for x, y in edge.points.tolist()],
                color=grey,
            )
            for edge in scene.graph.network.edges
        ]
        cubes = [
            CubePrimitive(
                pose=_pose(tag.x_m, tag.y_m, 0.002),
                size=Vector3(x=0.02, y=0.02, z=0.004),
                color=Color(r=0.9, g=0.6, b=0.0, a=1.0),
            )
            for tag in scene.world.tags
        ]
        texts = [
            TextPrimitive(
                pose=_pose(tag.x_m, tag.y_m, 0.05),
                billboard=True,
                font_size=0.05 if tag.station else 0.025,
                scale_invariant=False,
                color=Color(r=0.1, g=0.1, b=0.1, a=1.0),
                text=tag.station or str(tag.id),
            )
            for tag in scene.world.tags
        ]
        entity = SceneEntity(
            timestamp=stamp, frame_id=FRAME_ID, id="map", lines=lines, cubes=cubes, texts=texts
        )
        return SceneUpdate(entities=[entity])

    def _robot_entity(self, robot: RobotSnapshot, time_s: float) -> SceneEntity:
        colour = _colour(self._colours.get(robot.name, OTHER_COLOUR))
        label = robot.name
        if robot.state:
            label += f": {robot.state}" + (f" ({robot.hold})" if robot.hold else "")
        return SceneEntity(
            timestamp=_stamp(time_s),
            frame_id=FRAME_ID,
            id=robot.name,
            cylinders=[
                CylinderPrimitive(
                    pose=_pose(robot.x_m, robot.y_m, ROBOT_HEIGHT_M / 2, robot.heading_rad),
                    size=Vector3(x=2 * ROBOT_RADIUS_M, y=2 * ROBOT_RADIUS_M, z=ROBOT_HEIGHT_M),
                    bottom_scale=1.0,
                    top_scale=1.0,
                    color=colour,
                )
            ],
            arrows=[
                ArrowPrimitive(
                    pose=_pose(robot.x_m, robot.y_m, ROBOT_HEIGHT_M + 0.005, robot.heading_rad),
                    shaft_length=ROBOT_RADIUS_M,
                    shaft_diameter=0.008,
                    head_length=0.02,
                    head_diameter=0.02,
                    color=Color(r=1.0, g=1.0, b=1.0, a=1.0),
                )
            ],
            texts=[
                TextPrimitive(
                    pose=_pose(robot.x_m, robot.y_m, 0.12),
                    billboard=True,
                    font_size=0.04,
                    scale_invariant=False,
                    color=Color(r=0.05, g=0.05, b=0.05, a=1.0),
                    text=label,
                )
            ],
        )

    def _vector_entity(self, robot: RobotSnapshot, time_s: float) -> SceneEntity:
        z = ROBOT_HEIGHT_M + 0.01
        arrows = [
            _arrow(robot.x_m, robot.y_m, vx, vy, _colour(SCHEMA_COLOURS.get(s, OTHER_COLOUR)), z)
            for s, vx, vy in robot.vectors
            if vx or vy
        ]
        sx, sy = robot.summed_vector
        if sx or sy:
            arrows.append(
                _arrow(robot.x_m, robot.y_m, sx, sy, Color(r=0.0, g=0.0, b=0.0, a=1.0), z + 0.005)
            )
        return SceneEntity(
            timestamp=_stamp(time_s), frame_id=FRAME_ID, id=f"{robot.name}/vectors", arrows=arrows
        )

    def _leg_update(self, frame: FleetFrame) -> SceneUpdate | None:
        scene = self._scene
        assert scene is not None
        entities = []
        deletions = []
        for robot in frame.robots:
            key = robot.plan.leg_key if robot.plan is not None else ""
            if self._legs.get(robot.name, "") == key:
                continue
            self._legs[robot.name] = key
            entity_id = f"{robot.name}/leg"
            if not key:
                deletions.append(
                    SceneEntityDeletion(
                        timestamp=_stamp(frame.time_s),
                        type=SceneEntityDeletionType.MatchingId,
                        id=entity_id,
                    )
                )
                continue
            colour = _colour(self._colours.get(robot.name, OTHER_COLOUR), 0.5)
            points = scene.leg_polyline(key)
            entities.append(
                SceneEntity(
                    timestamp=_stamp(frame.time_s),
                    frame_id=FRAME_ID,
                    id=entity_id,
                    lines=[
                        LinePrimitive(
                            type=LinePrimitiveLineType.LineStrip,
                            pose=_pose(0.0, 0.0, 0.001),
                            thickness=0.008,
                            scale_invariant=False,
                            points=[Point3(x=float(x), y=float(y), z=0.0) for x, y in points],
                            color=colour,
                        )
                    ],
                )
            )
        if not entities and not deletions:
            return None
        return SceneUpdate(deletions=deletions, entities=entities)

    def write_frame(self, frame: FleetFrame) -> None:
        """Write the robots, vectors, poses (and the map before the first frame).

        Parameters
        ----------
        frame : FleetFrame
            The fleet now.
        """
        if self._writer is None:
            raise RuntimeError(f"recording {self.path} is not open")
        t = frame.time_s
        log_time = _ns(t)
        if not self._map_written:
            self._map.log(self._map_update(t), log_time=log_time)
            self._map_written = True
            self.messages += 1
        self._robots.log(
            SceneUpdate(entities=[self._robot_entity(r, t) for r in frame.robots]),
            log_time=log_time,
        )
        self._vectors.log(
            SceneUpdate(entities=[self._vector_entity(r, t) for r in frame.robots]),
            log_time=log_time,
        )
        self.messages += 2
        legs = self._leg_update(frame)
        if legs is not None:
            self._leg_channel.log(legs, log_time=log_time)
            self.messages += 1
        for robot in frame.robots:
            channel = self._poses.get(robot.name)
            if channel is None:
                continue
            channel.log(
                PoseInFrame(
                    timestamp=_stamp(t),
                    frame_id=FRAME_ID,
                    pose=_pose(robot.x_m, robot.y_m, 0.0, robot.heading_rad),
                ),
                log_time=log_time,
            )
            self.messages += 1

    def write_log(self, entry: LogEntry) -> None:
        """Write one event as a ``foxglove.Log``.

        Parameters
        ----------
        entry : LogEntry
            The event.
        """
        if self._writer is None:
            raise RuntimeError(f"recording {self.path} is not open")
        self._events.log(
            Log(
                timestamp=_stamp(entry.time_s),
                level=_LEVELS[entry.level],
                message=entry.text,
                name=entry.source,
            ),
            log_time=_ns(entry.time_s),
        )
        self.messages += 1

    def close(self) -> None:
        """Finish the file and move it to ``path``."""
        if self._writer is None:
            return
        writer, self._writer = self._writer, None
        writer.close()
        os.replace(self._tmp, self.path)

    def discard(self) -> None:
        """Drop the partial file (``path`` is left untouched)."""
        if self._writer is not None:
            writer, self._writer = self._writer, None
            writer.close()
        self._tmp.unlink(missing_ok=True)
