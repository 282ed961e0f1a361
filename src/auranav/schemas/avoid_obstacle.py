"""avoid-obstacle (thesis 6.4.3): front ring readings push the robot aside (eq. 6.1)."""

from __future__ import annotations

from auranav.bus.bus import Bus
from auranav.schemas.avoid_vector import avoid_vector_world
from auranav.schemas.ids import SchemaId
from auranav.schemas.motor_schema import MotorSchema
from auranav.schemas.perception import get_ring_values
from auranav.schemas.status import Status


class AvoidObstacle(MotorSchema):
    """Steer around an obstacle on the loop; runs until deinstantiated.

    Together with a wide stay-on-path band this makes the robot overtake (thesis 6.4.3).
    Needs ``/R/proximity_ring/values`` and the pose (for the heading).
    """

    schema_id = SchemaId.AVOID_OBSTACLE

    @property
    def period_s(self) -> float:
        """Tick period from ``config.avoid_obstacle``."""
        return self.config.avoid_obstacle.period_s

    def setup(self, bus: Bus) -> None:
        """Subscribe to the ring sensors and the pose.

        Parameters
        ----------
        bus : Bus
            The robot's bus.
        """
        self._ring = get_ring_values(self.robot, self.config.perception.max_ring_age_s)
        self._ring.setup(bus)
        self._pose = self.pose_source(bus)

    def update(self) -> Status:
        """Output the eq. 6.1 vector rotated into the world frame.

        Returns
        -------
        Status
            Always RUNNING (faults become FAILURE in the base class).
        """
        ticks = self._ring.get().value
        heading = self._pose.get().value.heading_rad
        self.output = avoid_vector_world(ticks, heading, self.config.avoid_obstacle)
        return Status.RUNNING
