"""The one name of every motor schema (DESIGN.md section 5: one name per thing)."""

from __future__ import annotations

from enum import Enum


class SchemaId(Enum):
    """Identity of a motor schema; ``value`` is its sender name on the bus.

    The action of schema ``s`` on robot ``R`` is ``/R/call_<s.value>``.
    """

    MOVE_ROBOT = "move_robot"
    WAIT_FOR_OBSTACLE = "wait_for_obstacle"
    AVOID_OBSTACLE = "avoid_obstacle"
    MOVE_TO_TARGET = "move_to_target"
    STAY_ON_PATH = "stay_on_path"

    @classmethod
    def from_sender(cls, sender: str) -> SchemaId:
        """Return the schema whose sender name is ``sender``.

        Parameters
        ----------
        sender : str
            A sender name as carried by a motor action or a feedback message.

        Returns
        -------
        SchemaId
        """
        try:
            return cls(sender)
        except ValueError:
            valid = ", ".join(s.value for s in cls)
            raise ValueError(f"unknown schema sender {sender!r}; expected one of {valid}") from None
