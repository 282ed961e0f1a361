"""Base of the leg-following motor schemas (move-to-target, stay-on-path)."""

from __future__ import annotations

from typing import ClassVar

from auranav.bus.bus import Bus
from auranav.bus.messages import Message
from auranav.schemas.config import SchemaConfig
from auranav.schemas.get_vectorfield import GetVectorField
from auranav.schemas.messages import LegGoal
from auranav.schemas.motor_schema import MotorSchema
from auranav.services.field_server import FieldSource


class LegSchema(MotorSchema):
    """A motor schema driven by a :class:`LegGoal` and the fields of that goal's current leg.

    The base connects "get pose" and "get vectorfield" in :meth:`setup` and asks for the leg in
    :meth:`initialise`; subclasses extend both with ``super()`` and write ``update()``.

    Parameters
    ----------
    robot : str
        Robot name.
    config : SchemaConfig
        All schema settings.
    fields : FieldSource
        The field server handing out leg fields by key.
    """

    goal_type: ClassVar[type[Message]] = LegGoal

    def __init__(self, robot: str, config: SchemaConfig, fields: FieldSource) -> None:
        super().__init__(robot, config)
        self._fields = fields

    def setup(self, bus: Bus) -> None:
        """Connect the pose and the beacon (the leg's fields).

        Parameters
        ----------
        bus : Bus
            The robot's bus.
        """
        self._pose = self.pose_source(bus)
        self._vectorfield = GetVectorField(self._fields, self.config.service_timeout_s)
        self._vectorfield.setup(bus)

    def initialise(self) -> None:
        """Ask the beacon for the goal's leg."""
        assert isinstance(self.goal, LegGoal)
        self._vectorfield.request(self.goal)
        self.feedback_message = "asking the beacon for the leg"
