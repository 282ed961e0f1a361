"""One moment of a fleet as the recorder, the plots and the web view see it (plain data, SI units).

A :class:`FleetFrame` is built by :meth:`auranav.scenario.fleet_observer.FleetObserver.snapshot`
from what the bus carries (plan states, motor actions, feedback, odometry, sensor readings) plus
a pose per robot (the simulator's true pose in-process, the latest tracking fix of a distributed
fleet) and the mission planner's order reports. Nothing in it refers to a live object, so a frame
may be handed to another thread or turned into JSON (:meth:`FleetFrame.to_json`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from auranav.planning.messages import OrderReport, PlanState, Reservation

__all__ = ["FleetFrame", "Reservation", "RobotSnapshot", "order_json"]


@dataclass(frozen=True)
class RobotSnapshot:
    """One robot at one moment.

    Parameters
    ----------
    name : str
        Robot name.
    x_m, y_m, heading_rad : float
        Pose in the map frame.
    speed_mps : float
        Forward speed from odometry (NaN before the first odometry message).
    vectors : tuple of (str, float, float)
        Active motor actions (sender, vx_mps, vy_mps) in the world frame; an interrupt is a
        zero vector of its sender.
    plan : PlanState or None
        The latest plan state heard (None before the first).
    factors : tuple of (str, str, float)
        Feedback in force: (sender, recipient or ``"*"`` for all, factor).
    ring_ticks, floor_ticks : tuple of int
        Latest raw proximity readings (empty before the first).
    rfid_tags : tuple of int
        Tags read in the latest RFID reading.
    note : str
        Free text for humans (e.g. where and why the robot parks).
    interrupted : bool
        An interrupt motor action is active (move-robot stops the robot).
    """

    name: str
    x_m: float
    y_m: float
    heading_rad: float
    speed_mps: float = math.nan
    vectors: tuple[tuple[str, float, float], ...] = ()
    plan: PlanState | None = None
    factors: tuple[tuple[str, str, float], ...] = ()
    ring_ticks: tuple[int, ...] = ()
    floor_ticks: tuple[int, ...] = ()
    rfid_tags: tuple[int, ...] = ()
    note: str = ""
    interrupted: bool = False

    @property
    def state(self) -> str:
        """The plan state id ("" before the first plan state)."""
        return self.plan.state if self.plan is not None else ""

    @property
    def hold(self) -> str:
        """Why the robot waits ("" while it drives or without a plan state)."""
        return self.plan.hold if self.plan is not None else ""

    @property
    def summed_vector(self) -> tuple[float, float]:
        """The sum of the active motor actions (zero while an interrupt is active), m/s."""
        if self.interrupted:
            return (0.0, 0.0)
        return (sum(v[1] for v in self.vectors), sum(v[2] for v in self.vectors))

    def to_json(self) -> dict[str, Any]:
        """Return the robot as a JSON-ready mapping (NaN as None).

        Returns
        -------
        dict
        """
        plan = self.plan
        sx, sy = self.summed_vector
        return {
            "name": self.name,
            "x_m": self.x_m,
            "y_m": self.y_m,
            "heading_rad": self.heading_rad,
            "speed_mps": None if math.isnan(self.speed_mps) else self.speed_mps,
            "vectors": [{"sender": s, "x_mps": x, "y_mps": y} for s, x, y in self.vectors],
            "sum": {"x_mps": sx, "y_mps": sy},
            "interrupted": self.interrupted,
            "state": self.state,
            "hold": self.hold,
            "leg": None
            if plan is None or plan.leg_kind == ""
            else {
                "kind": plan.leg_kind,
                "index": plan.leg_index,
                "count": plan.leg_count,
                "start_tag": plan.start_tag,
                "end_tag": plan.end_tag,
                "key": plan.leg_key,
            },
            "target_tag": plan.target_tag if plan is not None else -1,
            "detail": plan.detail if plan is not None else "",
            "factors": [{"sender": s, "recipient": r, "factor": f} for s, r, f in self.factors],
            "ring_ticks": list(self.ring_ticks),
            "floor_ticks": list(self.floor_ticks),
            "rfid_tags": list(self.rfid_tags),
            "note": self.note,
        }


@dataclass(frozen=True)
class FleetFrame:
    """The fleet at one moment.

    Parameters
    ----------
    time_s : float
        Bus time of the frame, seconds.
    robots : tuple of RobotSnapshot
        Every robot, in a fixed order.
    orders : tuple of OrderReport
        Every order the mission planner knows, oldest first.
    reservations : tuple of Reservation
        Shared places held (empty where the traffic manager's state is not visible).
    """

    time_s: float
    robots: tuple[RobotSnapshot, ...]
    orders: tuple[OrderReport, ...] = ()
    reservations: tuple[Reservation, ...] = field(default=())

    def robot(self, name: str) -> RobotSnapshot:
        """Return the snapshot of robot ``name``.

        Parameters
        ----------
        name : str
            Robot name.

        Returns
        -------
        RobotSnapshot
        """
        for robot in self.robots:
            if robot.name == name:
                return robot
        raise KeyError(f"no robot {name!r} in the frame; robots: {[r.name for r in self.robots]}")

    def to_json(self) -> dict[str, Any]:
        """Return the frame as a JSON-ready mapping.

        Returns
        -------
        dict
        """
        return {
            "time_s": self.time_s,
            "robots": [r.to_json() for r in self.robots],
            "orders": [order_json(o) for o in self.orders],
            "reservations": [{"place": r.place, "robot": r.robot} for r in self.reservations],
        }


def order_json(report: OrderReport) -> dict[str, Any]:
    """Return one order report as a JSON-ready mapping.

    Parameters
    ----------
    report : OrderReport
        The report.

    Returns
    -------
    dict
        Times of what has not happened yet are None.
    """

    def time(value: float) -> float | None:
        return value if value >= 0 else None

    return {
        "order_id": report.order_id,
        "robot": report.robot,
        "station": report.station,
        "target_tag": report.target_tag,
        "status": report.status.value,
        "reason": report.reason,
        "submitted_s": time(report.submitted_s),
        "started_s": time(report.started_s),
        "ended_s": time(report.ended_s),
    }
