"""move-to-target (thesis 6.4.4): follow the along-path field; report waypoints from RFID tags."""

from __future__ import annotations

import math

from auranav.bus.bus import Bus, Publisher
from auranav.bus.future import Future
from auranav.bus.messages import Message
from auranav.errors import InputError
from auranav.schemas.ids import SchemaId
from auranav.schemas.leg_schema import LegSchema
from auranav.schemas.messages import LegGoal, SchemaResult
from auranav.schemas.path_curvature import PathCurvature, along_curvature, path_curvature_topic
from auranav.schemas.perception import get_floor_values, get_rfid
from auranav.schemas.status import Status
from auranav.services.beacon_messages import (
    BEACON_WAYPOINT,
    Waypoint,
    WaypointAnswer,
    WaypointQuery,
)

WHEEL_FLOOR_SENSORS = (1, 2)
"""WHEEL_RIGHT and WHEEL_LEFT: both must see the station's crossbar."""


class MoveToTarget(LegSchema):
    """Drive along the current leg; succeed when the beacon says its end waypoint is reached.

    Output: ``speed_mps`` times the direction of the leg's along field at the pose (no output
    outside the field's corridor). Every tag that comes into RFID range goes to the beacon
    (``/beacon/waypoint``); the first read of the leg's end tag ends the run with SUCCESS and a
    :class:`SchemaResult` carrying the event (ASCEND, DESCEND) and the next leg's key. On the
    final leg the target tag (STOP) must be followed by the crossbar under both wheel floor
    sensors (<= ``crossbar_max_ticks``). The path curvature ahead goes to move-robot on
    ``/R/path_curvature``.

    Parameters
    ----------
    robot : str
        Robot name.
    config : SchemaConfig
        All schema settings.
    fields : FieldSource
        The field server handing out leg fields by key.
    """

    schema_id = SchemaId.MOVE_TO_TARGET

    @property
    def period_s(self) -> float:
        """Tick period from ``config.move_to_target``."""
        return self.config.move_to_target.period_s

    def check_goal(self, goal: Message) -> None:
        """Refuse a negative target tag (a route from a station back to itself is a lap, allowed).

        A negative ``initial_tag`` is a start mark (a robot's pose on the line between tags,
        :meth:`auranav.planning.world_topology.WorldTopology.add_start_pose`), which the beacon
        routes from; a target must be a real tag.

        Parameters
        ----------
        goal : Message
            A :class:`LegGoal`.
        """
        assert isinstance(goal, LegGoal)
        if goal.target_tag < 0:
            raise InputError(f"the target tag id must be >= 0 (a real tag), got {goal}")

    def setup(self, bus: Bus) -> None:
        """Connect pose, RFID, floor sensors, the beacon and the curvature publisher.

        Parameters
        ----------
        bus : Bus
            The robot's bus.
        """
        super().setup(bus)
        p = self.config.perception
        self._rfid = get_rfid(self.robot, p.max_rfid_age_s)
        self._rfid.setup(bus)
        self._floor = get_floor_values(self.robot, p.max_floor_age_s)
        self._floor.setup(bus)
        self._waypoints = bus.service_client(BEACON_WAYPOINT, WaypointQuery, WaypointAnswer)
        self._curvature: Publisher[PathCurvature] = bus.publisher(
            path_curvature_topic(self.robot), PathCurvature
        )

    def initialise(self) -> None:
        """Ask for the leg; forget tags seen in an earlier run."""
        super().initialise()
        self._in_range: set[int] = set()
        self._pending: list[Future[WaypointAnswer]] = []
        self._stop_tag: int | None = None

    def _ask_about_new_tags(self) -> None:
        assert isinstance(self.goal, LegGoal)
        tags = set(self._rfid.get().value)
        for tag in sorted(tags - self._in_range):
            query = WaypointQuery(
                self.goal.initial_tag, self.goal.target_tag, self.goal.last_tag, tag
            )
            self._pending.append(
                self._waypoints.call(query, timeout_s=self.config.service_timeout_s)
            )
        self._in_range = tags

    def _waypoint_reached(self) -> WaypointAnswer | None:
        while self._pending and self._pending[0].done():
            answer = self._pending.pop(0).result()
            if answer.reached:
                self._pending.clear()
                return answer
        return None

    def _crossbar(self) -> bool:
        ticks = self._floor.get().value
        limit = self.config.move_to_target.crossbar_max_ticks
        return all(ticks[i] <= limit for i in WHEEL_FLOOR_SENSORS)

    def update(self) -> Status:
        """Output the along-field direction; check waypoints and the goal.

        Returns
        -------
        Status
            RUNNING, or SUCCESS when the leg's end waypoint is reached.
        """
        leg = self._vectorfield.poll()
        if leg is None:
            return Status.RUNNING
        self._ask_about_new_tags()
        reached = self._waypoint_reached()
        if reached is not None:
            if reached.event is not Waypoint.STOP:
                return self._succeed(reached)
            self._stop_tag = reached.tag_id
        if self._stop_tag is not None and self._crossbar():
            return self._succeed(WaypointAnswer(self._stop_tag, Waypoint.STOP, True, None))
        pose = self._pose.get().value
        dx, dy = leg.along.at_xy(pose.x_m, pose.y_m)
        norm = math.hypot(dx, dy)
        info = self._vectorfield.leg
        where = f"leg {info.index + 1}/{info.count} to tag {info.end_tag}" if info else "leg"
        if norm == 0.0:
            self.feedback_message = (
                f"{where}: outside the along field at ({pose.x_m:.3f}, {pose.y_m:.3f})"
            )
            return Status.RUNNING
        speed = self.config.move_to_target.speed_mps
        self.output = (speed * dx / norm, speed * dy / norm)
        kappa = along_curvature(
            leg.along, pose.x_m, pose.y_m, self.config.move_to_target.lookahead_m, (dx, dy)
        )
        self._curvature.publish(PathCurvature(self.name, kappa, self.now_s()))
        waiting = " (station tag read, looking for the crossbar)" if self._stop_tag else ""
        self.feedback_message = f"{where}{waiting}"
        return Status.RUNNING

    def _succeed(self, answer: WaypointAnswer) -> Status:
        self.result = SchemaResult(
            self.name, True, "", answer.event, answer.tag_id, answer.next_leg_key
        )
        self.feedback_message = f"reached tag {answer.tag_id} ({answer.event.value})"
        return Status.SUCCESS
