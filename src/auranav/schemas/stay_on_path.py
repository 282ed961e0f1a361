"""stay-on-path (thesis 6.4.5): pull back to the centre line; leaving the band stops the robot."""

from __future__ import annotations

from auranav.bus.messages import ActionKind
from auranav.schemas.ids import SchemaId
from auranav.schemas.leg_schema import LegSchema
from auranav.schemas.status import Status


class StayOnPath(LegSchema):
    """Output ``gain_mps`` times the leg's toward field at the pose.

    Outside the field's tolerance band the robot is stopped (an INTERRUPT action, which
    move-robot latches) and the schema fails with the reason. It never succeeds by itself: the
    plan sequencer re-goals it at every waypoint (thesis 6.4.5).

    Parameters
    ----------
    robot : str
        Robot name.
    config : SchemaConfig
        All schema settings.
    fields : FieldSource
        The field server handing out leg fields by key.
    """

    schema_id = SchemaId.STAY_ON_PATH

    @property
    def period_s(self) -> float:
        """Tick period from ``config.stay_on_path``."""
        return self.config.stay_on_path.period_s

    def initialise(self) -> None:
        """Ask for the leg."""
        super().initialise()
        self._used: tuple[object, object, tuple[float, float]] | None = None
        """(pose, leg, output) of the last vector computed."""

    def update(self) -> Status:
        """Output the toward-field vector, or stop and fail outside the band.

        Returns
        -------
        Status
            RUNNING, or FAILURE when the robot left the tolerance band.
        """
        leg = self._vectorfield.poll()
        if leg is None:
            return Status.RUNNING
        pose = self._pose.get().value
        used = self._used
        if used is not None and used[0] is pose and used[1] is leg:
            # The same estimate (it changes with odometry and fixes, not every tick) on the
            # same leg: the same vector, and it was inside the band.
            self.output = used[2]
            return Status.RUNNING
        vx, vy = leg.toward.at_xy(pose.x_m, pose.y_m)
        key = self._vectorfield.leg.leg_key if self._vectorfield.leg else "?"
        # A nonzero sample lies inside the band (the field is 0 outside it); only a zero one
        # (outside, or exactly on the centre line) needs the mask test.
        if vx == 0.0 and vy == 0.0 and not leg.toward.contains_xy(pose.x_m, pose.y_m):
            self.output = (0.0, 0.0)
            self.output_kind = ActionKind.INTERRUPT
            return self.fail(
                f"left the tolerance band (+-{leg.band_m:.3f} m) of leg {key} at "
                f"({pose.x_m:.3f}, {pose.y_m:.3f}) m"
            )
        gain = self.config.stay_on_path.gain_mps
        self.output = (gain * vx, gain * vy)
        self._used = (pose, leg, self.output)
        self.feedback_message = f"on leg {key}"
        return Status.RUNNING
