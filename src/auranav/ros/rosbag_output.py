"""A run written as a ROS 1 bag, through the bridge's message mapping (Debian's rosbag).

Every robot's hardware and plan topics (the table of :mod:`auranav.ros.mapping`: odometry and
its tf, tracking pose, ring, floor, RFID, drive commands, plan states) are written under their
ROS names and types, stamped with the bus time (simulated seconds of the run, as ``/clock``
would carry them); log entries go to ``/rosout`` as ``rosgraph_msgs/Log``. ``rosbag info`` and
``rosbag play --clock`` read the file.

The writer follows the recording-output protocol (``bus_topics``, ``open``, ``write_message``,
``write_log``, ``write_frame``, ``close``, ``discard``); :class:`BusTap` feeds it from a bus.
It writes to a temporary file in the target's folder and renames it on :meth:`close`, so an
interrupted run leaves no half bag under the target name.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from auranav.bus import topics
from auranav.bus.bus import Bus
from auranav.bus.messages import DriveCommand, Message
from auranav.errors import InputError
from auranav.files import KeptOnSuccess
from auranav.ros.debian_ros import module
from auranav.ros.mapping import RosMapping, TimeMap, robot_topics
from auranav.ros.ros_modules import load_ros_modules

ROSOUT = "/rosout"
"""Topic of the log entries in the bag."""
LOG_LEVELS = {"debug": 1, "info": 2, "warning": 4, "error": 8}
"""rosgraph_msgs/Log levels by name."""


class RosbagOutput(KeptOnSuccess):
    """Write bus messages of a run as a ROS 1 bag.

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

    def open(self, scene: Any) -> None:
        """Nothing to prepare (the protocol's first call).

        Parameters
        ----------
        scene : object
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

    def write_log(self, time_s: float, level: str, source: str, text: str) -> None:
        """Write one log entry to ``/rosout``.

        Parameters
        ----------
        time_s : float
            Bus seconds.
        level : str
            ``debug``, ``info``, ``warning`` or ``error``.
        source : str
            Who it is about.
        text : str
            The line.
        """
        stamp = self.mapping.stamp(time_s)
        log = self.ros.rosgraph_msgs.Log(
            header=self.ros.std_msgs.Header(stamp=stamp),
            level=LOG_LEVELS.get(level, 2),
            name=source,
            msg=text,
        )
        self._bag.write(ROSOUT, log, t=stamp)

    def write_frame(self, frame: Any) -> None:
        """Ignore a fleet frame (the bag carries the raw topics).

        Parameters
        ----------
        frame : object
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


class BusTap:
    """Feed an output's bus topics from a bus, stamped with the bus clock.

    Parameters
    ----------
    bus : Bus
        The run's bus.
    output : RosbagOutput
        Where the messages go.
    robots : sequence of str
        The fleet's robots.
    """

    def __init__(self, bus: Bus, output: RosbagOutput, robots: Sequence[str]) -> None:
        clock = bus.clock
        for topic, bus_type in output.bus_topics(robots):

            def on_message(message: Message, topic: str = topic) -> None:
                output.write_message(clock.now_s(), topic, message)

            bus.subscribe(topic, bus_type, on_message)


def record_fleet_run(fleet: Any, output: RosbagOutput) -> None:
    """Record an in-process fleet run into ``output``: its robot topics and order reports.

    Parameters
    ----------
    fleet : FleetRun
        The run, before :meth:`~auranav.scenario.runner.FleetRun.run`.
    output : RosbagOutput
        The bag.
    """
    bus = fleet.rig.bus
    BusTap(bus, output, fleet.rig.robot_names)

    def on_report(report: Any) -> None:
        reason = f": {report.reason}" if report.reason else ""
        output.write_log(
            bus.clock.now_s(),
            "warning" if report.status.value == "failed" else "info",
            report.robot,
            f"order {report.order_id} {report.robot} -> {report.station}: "
            f"{report.status.value}{reason}",
        )

    fleet.mission.on_report.append(on_report)
