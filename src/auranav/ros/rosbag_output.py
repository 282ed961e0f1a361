"""A run written as a ROS 1 bag, through the bridge's message mapping (Debian's rosbag).

Every robot's hardware and plan topics (the table of :mod:`auranav.ros.mapping`: odometry and
its tf, tracking pose, ring, floor, RFID, drive commands, plan states) are written under their
ROS names and types, stamped with the bus time (simulated seconds of the run, as ``/clock``
would carry them); log entries go to ``/rosout`` as ``rosgraph_msgs/Log``. ``rosbag info`` and
``rosbag play --clock`` read the file.

The writer is a :class:`~auranav.scenario.recorder.RecordingOutput`: the one recorder of a run
(:class:`~auranav.scenario.recorder.Recorder`) feeds it beside the MCAP file and the plots, so
the bag carries the recorder's log (plan-state and order changes, collisions) as the MCAP file
does. Only the ROS encoding lives here. It writes to a temporary file in the target's folder
and renames it on :meth:`close`, so an interrupted run leaves no half bag under the target name.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from auranav.bus import topics
from auranav.bus.messages import DriveCommand, Message
from auranav.errors import InputError
from auranav.ros.debian_ros import module
from auranav.ros.mapping import RosMapping, TimeMap, robot_topics
from auranav.ros.ros_modules import load_ros_modules
from auranav.scenario.fleet_frame import FleetFrame
from auranav.scenario.recorder import LogEntry, RecordingOutput, RecordingScene

ROSOUT = "/rosout"
"""Topic of the log entries in the bag."""
LOG_LEVELS = {"debug": 1, "info": 2, "warning": 4, "error": 8}
"""rosgraph_msgs/Log levels by name."""


class RosbagOutput(RecordingOutput):
    """Write bus messages of a run as a ROS 1 bag (an output of the run's recorder).

    Parameters
    ----------
    path : str or PathLike
        The bag to write (``.bag``).
    """

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        if self.path.suffix != ".bag":
            raise InputError(f"{self.path}: a ROS bag's name ends in .bag")
        if not self.path.parent.is_dir():
            raise InputError(f"{self.path}: folder {self.path.parent} does not exist")
        self.ros = load_ros_modules()
        self.mapping = RosMapping(self.ros, TimeMap(0.0))
        self._rosbag = module("rosbag")
        fd, tmp = tempfile.mkstemp(
            prefix=f".{self.path.name}.", suffix=".bag", dir=self.path.parent
        )
        os.close(fd)
        self._tmp = Path(tmp)
        self._bag: Any = self._rosbag.Bag(str(self._tmp), "w")
        self.messages = 0
        """Messages written so far."""

    def bus_topics(self, robots: Sequence[str]) -> list[tuple[str, type[Message]]]:
        """Return the bus topics recorded: the mapping's robot topics plus ``/R/cmd_vel``.

        Parameters
        ----------
        robots : sequence of str
            The fleet's robots.

        Returns
        -------
        list of (str, type)
        """
        wanted: list[tuple[str, type[Message]]] = []
        for robot in robots:
            wanted.extend((topic, bus_type) for topic, bus_type, _ in robot_topics(self.ros, robot))
            wanted.append((topics.cmd_vel(robot), DriveCommand))
        return wanted

    def open(self, scene: RecordingScene) -> None:
        """Nothing to prepare (the protocol's first call).

        Parameters
        ----------
        scene : RecordingScene
            The run's scene (unused).
        """

    def write_message(self, time_s: float, topic: str, message: Message) -> None:
        """Write one bus message (its ROS form) at bus time ``time_s``.

        Parameters
        ----------
        time_s : float
            Bus seconds.
        topic : str
            The bus topic.
        message : Message
            The message.
        """
        stamp = self.mapping.stamp(time_s)
        for ros_topic, ros_message in self.mapping.to_ros(topic, message):
            self._bag.write(ros_topic, ros_message, t=stamp)
            self.messages += 1

    def write_log(self, entry: LogEntry) -> None:
        """Write one log entry to ``/rosout``.

        Parameters
        ----------
        entry : LogEntry
            The event (bus seconds, level, who it is about, the line).
        """
        stamp = self.mapping.stamp(entry.time_s)
        log = self.ros.rosgraph_msgs.Log(
            header=self.ros.std_msgs.Header(stamp=stamp),
            level=LOG_LEVELS.get(entry.level.value, 2),
            name=entry.source,
            msg=entry.text,
        )
        self._bag.write(ROSOUT, log, t=stamp)

    def write_frame(self, frame: FleetFrame) -> None:
        """Ignore a fleet frame (the bag carries the raw topics).

        Parameters
        ----------
        frame : FleetFrame
            The frame (unused).
        """

    def close(self) -> None:
        """Finish the bag and move it into place."""
        if self._bag is None:
            return
        self._bag.close()
        self._bag = None
        os.replace(self._tmp, self.path)

    def discard(self) -> None:
        """Delete the partial bag; the target is left untouched."""
        if self._bag is not None:
            self._bag.close()
            self._bag = None
        self._tmp.unlink(missing_ok=True)
