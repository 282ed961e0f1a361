"""The perceptual schema "get pose": tracking fixes fused with wheel odometry (``PoseFusion``)."""

from __future__ import annotations

import math

from auranav.bus import topics
from auranav.bus.bus import Bus
from auranav.bus.messages import Odometry, PoseFix
from auranav.schemas.config import PerceptionConfig
from auranav.schemas.errors import StaleInput
from auranav.schemas.perception import Reading
from auranav.schemas.planar import Pose2
from auranav.schemas.pose_fusion import PoseEstimate, PoseFusion


class GetPose:
    """Map-frame pose of a robot from ``/R/pose`` (fixes) and ``/R/odom`` (odometry).

    With ``odometry_between_fixes`` the odometry carries the estimate between fixes; the fix
    must still be at most ``max_fix_age_s`` old and the odometry ``max_odom_age_s``. The schemas
    of one robot share one instance (:class:`~auranav.schemas.controller.SchemaController`
    hands it to them): they see the same messages, so one fusion serves them all.

    Parameters
    ----------
    robot : str
        Robot name.
    config : PerceptionConfig
        Ages, pose source, fix weight.
    """

    def __init__(self, robot: str, config: PerceptionConfig) -> None:
        self.robot = robot
        self.config = config
        self.fusion = PoseFusion(
            use_odometry=config.odometry_between_fixes, fix_weight=config.fix_weight
        )
        self._bus: Bus | None = None
        self._odom_seen = False
        self._pose_topic = topics.pose(robot)
        self._odom_topic = topics.odom(robot)

    def setup(self, bus: Bus) -> None:
        """Subscribe to the pose topics (once: several schemas of a robot may share one).

        Parameters
        ----------
        bus : Bus
            The robot's bus.
        """
        if self._bus is bus:
            return
        if self._bus is not None:
            raise RuntimeError(f"get pose of {self.robot} is already set up on another bus")
        self._bus = bus
        bus.subscribe(self._pose_topic, PoseFix, self._on_fix)
        if self.config.odometry_between_fixes:
            bus.subscribe(self._odom_topic, Odometry, self._on_odom)

    def _on_odom(self, message: Odometry) -> None:
        p = message.pose
        self.fusion.add_odometry(Pose2(p.x_m, p.y_m, p.theta_rad), message.stamp_s)
        self._odom_seen = True

    def _on_fix(self, message: PoseFix) -> None:
        p = message.pose
        self.fusion.add_fix(Pose2(p.x_m, p.y_m, p.theta_rad), message.stamp_s)

    def get(self) -> Reading[Pose2]:
        """Return the pose estimate with its age.

        Returns
        -------
        Reading
            Value: the map-frame :class:`~auranav.schemas.planar.Pose2`.

        Raises
        ------
        StaleInput
            No fix yet, a fix older than ``max_fix_age_s``, or (odometry mode) odometry missing
            or older than ``max_odom_age_s``.
        """
        if self._bus is None:
            raise RuntimeError("get pose used before setup(bus)")
        now = self._bus.clock.now_s()
        estimate: PoseEstimate | None = self.fusion.estimate()
        pose_topic = self._pose_topic
        if estimate is None:
            raise StaleInput(pose_topic, math.inf, self.config.max_fix_age_s)
        fix_age = now - estimate.fix_stamp_s
        if fix_age > self.config.max_fix_age_s:
            raise StaleInput(pose_topic, fix_age, self.config.max_fix_age_s)
        if self.config.odometry_between_fixes:
            odom_topic = self._odom_topic
            if not self._odom_seen:
                raise StaleInput(odom_topic, math.inf, self.config.max_odom_age_s)
            odom_age = now - estimate.stamp_s
            if odom_age > self.config.max_odom_age_s:
                raise StaleInput(odom_topic, odom_age, self.config.max_odom_age_s)
        return Reading(estimate.pose, estimate.stamp_s, now - estimate.stamp_s)
