"""wait-for-obstacle (thesis 6.4.2): queue behind a robot by inhibiting every schema."""

from __future__ import annotations

from auranav.bus import topics
from auranav.bus.bus import Bus, Publisher
from auranav.bus.messages import Feedback
from auranav.schemas.ids import SchemaId
from auranav.schemas.motor_schema import MotorSchema
from auranav.schemas.obstacle_gate import ObstacleGate
from auranav.schemas.perception import get_ring_values
from auranav.schemas.status import Status


class WaitForObstacle(MotorSchema):
    """Send factor 0 to all schemas while the gap ahead is too small, factor 1 when it opens.

    The decision is :class:`~auranav.schemas.obstacle_gate.ObstacleGate` (two thresholds and a
    hold time, so it does not chatter). It emits no motor action itself. When it is cancelled
    or pre-empted it releases (factor 1); when it fails (e.g. the ring sensors go stale) it
    keeps everyone stopped (factor 0): a robot that cannot see ahead must not drive on.
    """

    schema_id = SchemaId.WAIT_FOR_OBSTACLE
    publishes_actions = False

    @property
    def period_s(self) -> float:
        """Tick period from ``config.wait_for_obstacle``."""
        return self.config.wait_for_obstacle.period_s

    def setup(self, bus: Bus) -> None:
        """Subscribe to the ring sensors; publish on ``/R/feedback``.

        Parameters
        ----------
        bus : Bus
            The robot's bus.
        """
        self._ring = get_ring_values(self.robot, self.config.perception.max_ring_age_s)
        self._ring.setup(bus)
        self._feedback: Publisher[Feedback] = bus.publisher(topics.feedback(self.robot), Feedback)
        self._gate = ObstacleGate(self.config.wait_for_obstacle)

    @property
    def blocked(self) -> bool:
        """True while the robot is held."""
        return self._gate.blocked

    def _send(self, factor: float) -> None:
        self._feedback.publish(Feedback(self.name, None, factor, self.now_s()))

    def initialise(self) -> None:
        """Open the gate and tell everyone (factor 1)."""
        self._gate.reset()
        self._send(1.0)

    def update(self) -> Status:
        """Feed the latest ring reading to the gate; send a factor when its state changes.

        Returns
        -------
        Status
            Always RUNNING (faults become FAILURE in the base class).
        """
        reading = self._ring.get()
        was_blocked = self._gate.blocked
        blocked = self._gate.update(reading.value, reading.stamp_s)
        if blocked != was_blocked:
            self._send(0.0 if blocked else 1.0)
        cfg = self.config.wait_for_obstacle
        nearest = max(reading.value[i] for i in cfg.sensors)
        state = "waiting" if blocked else "clear"
        self.feedback_message = f"{state}: front ring max {nearest:.0f} ticks"
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        """Release on cancel/pre-emption; hold everyone on failure.

        Parameters
        ----------
        new_status : Status
            How the run ended.
        """
        self._send(0.0 if new_status is Status.FAILURE else 1.0)
        self._gate.reset()
