"""The "get pose" estimate: tracking fixes in the map frame, odometry carrying it between them."""

from __future__ import annotations

from typing import NamedTuple

from auranav.schemas.planar import Pose2, wrap_angle


class PoseEstimate(NamedTuple):
    """A fused pose with the ages of its sources (an immutable named tuple).

    Parameters
    ----------
    pose : Pose2
        Map-frame pose.
    stamp_s : float
        Bus time the pose refers to (the latest odometry or fix used), in seconds.
    fix_stamp_s : float
        Bus time of the last tracking fix used, in seconds.
    """

    pose: Pose2
    stamp_s: float
    fix_stamp_s: float


class PoseFusion:
    """Fuse wheel odometry (drifting, frequent) with tracking fixes (map frame, ~15 Hz).

    On each fix the odom->map offset ``T = fix * odom(t_fix)^-1`` is stored (with the latest
    odometry at or before the fix); between fixes the estimate is ``T * odom_latest``. With
    ``fix_weight < 1`` each fix moves the stored offset only part of the way (a low-pass on the
    fix noise). Without odometry (``use_odometry=False``) the estimate is the last fix.

    Parameters
    ----------
    use_odometry : bool
        Carry the estimate between fixes with odometry.
    fix_weight : float
        In (0, 1]: share of each fix in the stored offset.
    """

    def __init__(self, *, use_odometry: bool = True, fix_weight: float = 1.0) -> None:
        if not 0.0 < fix_weight <= 1.0:
            raise ValueError(f"fix_weight must be in (0, 1], got {fix_weight}")
        self.use_odometry = use_odometry
        self.fix_weight = fix_weight
        self._odom: Pose2 | None = None
        self._odom_stamp_s = 0.0
        self._offset: Pose2 | None = None
        self._fix: Pose2 | None = None
        self._fix_stamp_s = 0.0
        self._estimate: PoseEstimate | None = None
        """The estimate of the current inputs (None: not computed since the last input)."""

    def add_odometry(self, odom: Pose2, stamp_s: float) -> None:
        """Store the latest odometry pose (odom frame).

        Parameters
        ----------
        odom : Pose2
            Pose integrated from the wheels, odom frame.
        stamp_s : float
            Bus time of the measurement, in seconds.
        """
        self._odom = odom
        self._odom_stamp_s = stamp_s
        self._estimate = None
        if self._offset is None and self._fix is not None:
            self._offset = self._fix.compose(odom.inverse())  # first odometry after a fix

    def add_fix(self, fix: Pose2, stamp_s: float) -> None:
        """Take a tracking fix (map frame) and update the odom->map offset.

        Parameters
        ----------
        fix : Pose2
            Tracked pose, map frame.
        stamp_s : float
            Bus time of the fix, in seconds.
        """
        self._fix = fix
        self._fix_stamp_s = stamp_s
        self._estimate = None
        if self._odom is None:
            return
        measured = fix.compose(self._odom.inverse())
        if self._offset is None or self.fix_weight == 1.0:
            self._offset = measured
            return
        w = self.fix_weight
        old = self._offset
        # Blend the offsets as rigid motions seen at the current odometry pose, so that a
        # heading correction does not swing the position about the odom origin.
        old_here = old.compose(self._odom)
        heading = old_here.heading_rad + w * wrap_angle(fix.heading_rad - old_here.heading_rad)
        here = Pose2(
            old_here.x_m + w * (fix.x_m - old_here.x_m),
            old_here.y_m + w * (fix.y_m - old_here.y_m),
            heading,
        )
        self._offset = here.compose(self._odom.inverse())

    def estimate(self) -> PoseEstimate | None:
        """Return the current estimate, or None before the first fix.

        Returns
        -------
        PoseEstimate or None
        """
        if self._estimate is not None or self._fix is None:
            return self._estimate
        if not self.use_odometry or self._odom is None or self._offset is None:
            self._estimate = PoseEstimate(self._fix, self._fix_stamp_s, self._fix_stamp_s)
        else:
            pose = self._offset.compose(self._odom)
            stamp = max(self._odom_stamp_s, self._fix_stamp_s)
            self._estimate = PoseEstimate(pose, stamp, self._fix_stamp_s)
        return self._estimate
