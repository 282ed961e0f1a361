"""Watch every robot on the bus: motor actions, feedback, plan states, odometry and sensor readings.

The observer only subscribes, so it works on any bus: the in-process bus of ``auranav run`` and
a client's bus of a distributed fleet over zenoh (the recorder node, ``auranav view``). It keeps
the latest message of each kind per robot and builds :class:`~auranav.scenario.fleet_frame.
FleetFrame` snapshots from them (:meth:`FleetObserver.snapshot`) and video frames
(:meth:`FleetObserver.frames`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from auranav.bus import topics
from auranav.bus.bus import Bus
from auranav.bus.messages import (
    ActionKind,
    Feedback,
    FloorValues,
    MotorAction,
    Odometry,
    PoseFix,
    RfidReading,
    RingValues,
)
from auranav.planning.messages import OrderReport, PlanState, plan_state_topic
from auranav.scenario.fleet_frame import FleetFrame, Reservation, RobotSnapshot
from auranav.viz.video import RobotFrame

Pose = tuple[float, float, float]
"""(x_m, y_m, heading_rad) in the map frame."""


class _Latest:
    """The latest messages of one robot."""

    __slots__ = ("actions", "factors", "floor", "odom", "plan", "pose", "rfid", "ring")

    def __init__(self) -> None:
        self.actions: dict[str, MotorAction] = {}
        self.factors: dict[tuple[str, str], Feedback] = {}
        self.plan: PlanState | None = None
        self.odom: Odometry | None = None
        self.pose: PoseFix | None = None
        self.ring: RingValues | None = None
        self.floor: FloorValues | None = None
        self.rfid: RfidReading | None = None


class FleetObserver:
    """Keep the latest bus messages of every robot.

    Parameters
    ----------
    bus : Bus
        The fleet's bus.
    robots : sequence of str
        Robot names.
    window_s : float
        An action older than this (bus time) no longer counts as active, seconds.
    sensors : bool
        Also subscribe to plan states, feedback, odometry, tracking fixes and the ring, floor
        and RFID readings (for snapshots); False keeps only the motor actions (the video).
    """

    def __init__(
        self, bus: Bus, robots: Sequence[str], *, window_s: float = 0.1, sensors: bool = True
    ) -> None:
        self.bus = bus
        self.robots = tuple(robots)
        self.window_s = window_s
        self._latest: dict[str, _Latest] = {r: _Latest() for r in self.robots}
        for robot in self.robots:
            latest = self._latest[robot]
            bus.subscribe(topics.interconnection(robot), MotorAction, self._on_action(latest))
            if not sensors:
                continue
            bus.subscribe(topics.feedback(robot), Feedback, self._on_feedback(latest))
            bus.subscribe(plan_state_topic(robot), PlanState, self._setter(latest, "plan"))
            bus.subscribe(topics.odom(robot), Odometry, self._setter(latest, "odom"))
            bus.subscribe(topics.pose(robot), PoseFix, self._setter(latest, "pose"))
            bus.subscribe(topics.proximity_ring(robot), RingValues, self._setter(latest, "ring"))
            bus.subscribe(topics.proximity_floor(robot), FloorValues, self._setter(latest, "floor"))
            bus.subscribe(topics.rfid_tag_list(robot), RfidReading, self._setter(latest, "rfid"))

    @staticmethod
    def _on_action(latest: _Latest) -> Callable[[MotorAction], None]:
        def on_action(message: MotorAction) -> None:
            latest.actions[message.sender] = message

        return on_action

    @staticmethod
    def _on_feedback(latest: _Latest) -> Callable[[Feedback], None]:
        def on_feedback(message: Feedback) -> None:
            latest.factors[(message.sender, message.recipient or "*")] = message

        return on_feedback

    @staticmethod
    def _setter(latest: _Latest, slot: str) -> Callable[[Any], None]:
        def store(message: Any) -> None:
            setattr(latest, slot, message)

        return store

    def plan_state(self, robot: str) -> PlanState | None:
        """Return the latest plan state heard from ``robot`` (None before the first).

        Parameters
        ----------
        robot : str
            Robot name.

        Returns
        -------
        PlanState or None
        """
        return self._latest[robot].plan

    def fix_pose(self, robot: str) -> Pose | None:
        """Return the latest tracking fix of ``robot`` (None before the first).

        Parameters
        ----------
        robot : str
            Robot name.

        Returns
        -------
        tuple of float or None
            (x_m, y_m, heading_rad).
        """
        fix = self._latest[robot].pose
        if fix is None:
            return None
        return (fix.pose.x_m, fix.pose.y_m, fix.pose.theta_rad)

    def active_vectors(self, robot: str) -> list[tuple[str, float, float]]:
        """Return the active actions of ``robot`` as (sender, vx_mps, vy_mps), by sender name.

        Parameters
        ----------
        robot : str
            Robot name.

        Returns
        -------
        list of (str, float, float)
            An interrupt is drawn as a zero vector of its sender.
        """
        now = self.bus.clock.now_s()
        out = []
        actions = self._latest[robot].actions
        for sender in sorted(actions):
            action = actions[sender]
            if now - action.stamp_s > self.window_s:
                continue
            if action.kind is ActionKind.INTERRUPT:
                out.append((sender, 0.0, 0.0))
            else:
                out.append((sender, action.x_mps, action.y_mps))
        return out

    def _interrupted(self, robot: str) -> bool:
        now = self.bus.clock.now_s()
        return any(
            a.kind is ActionKind.INTERRUPT and now - a.stamp_s <= self.window_s
            for a in self._latest[robot].actions.values()
        )

    def frames(self, true_pose: NDArray[np.float64], states: Mapping[str, str]) -> list[RobotFrame]:
        """Return the video frames of every robot.

        Parameters
        ----------
        true_pose : (N, 3) float64 array
            True poses in the order of ``robots``.
        states : mapping
            Robot name -> plan state name.

        Returns
        -------
        list of RobotFrame
        """
        return [
            RobotFrame(
                name,
                float(x),
                float(y),
                float(th),
                self.active_vectors(name),
                states.get(name, ""),
            )
            for name, (x, y, th) in zip(self.robots, true_pose.tolist(), strict=True)
        ]

    def snapshot(
        self,
        poses: Mapping[str, Pose],
        *,
        orders: Sequence[OrderReport] = (),
        notes: Mapping[str, str] | None = None,
        reservations: Sequence[Reservation] = (),
    ) -> FleetFrame:
        """Return the fleet now, at the bus clock's time.

        Parameters
        ----------
        poses : mapping
            Robot name -> (x_m, y_m, heading_rad); robots without a pose are left out.
        orders : sequence of OrderReport
            The mission planner's orders.
        notes : mapping or None
            Robot name -> text for humans.
        reservations : sequence of Reservation
            Shared places held.

        Returns
        -------
        FleetFrame
        """
        robots = []
        for name in self.robots:
            pose = poses.get(name)
            if pose is None:
                continue
            latest = self._latest[name]
            robots.append(
                RobotSnapshot(
                    name,
                    float(pose[0]),
                    float(pose[1]),
                    float(pose[2]),
                    speed_mps=latest.odom.v_mps if latest.odom is not None else float("nan"),
                    vectors=tuple(self.active_vectors(name)),
                    plan=latest.plan,
                    factors=tuple(
                        (f.sender, f.recipient or "*", f.factor)
                        for f in sorted(latest.factors.values(), key=lambda f: f.sender)
                    ),
                    ring_ticks=latest.ring.ticks if latest.ring is not None else (),
                    floor_ticks=latest.floor.ticks if latest.floor is not None else (),
                    rfid_tags=latest.rfid.tag_ids if latest.rfid is not None else (),
                    note=(notes or {}).get(name, ""),
                    interrupted=self._interrupted(name),
                )
            )
        return FleetFrame(self.bus.clock.now_s(), tuple(robots), tuple(orders), tuple(reservations))
