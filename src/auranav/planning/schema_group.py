"""Instantiate and deinstantiate groups of motor schemas through their actions.

One :class:`SchemaGroupClient` per robot holds an action client of every motor schema
(``/R/call_<schema>``) and the goal handle of each schema it instantiated. Applying a group:
cancel the schemas outside it (*deinstantiate*), send goals to the ones not yet running
(*call*), and send the current leg again to move-to-target and stay-on-path (a new goal
pre-empts the running one, so they reload their leg). The end of every handle it still owns is
reported to ``on_end``; the ends of handles it replaced or cancelled itself are not.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import partial
from typing import Any

from auranav.bus import topics
from auranav.bus.actions import ActionClient, GoalHandle
from auranav.bus.bus import Bus
from auranav.bus.messages import Empty, Message
from auranav.planning.aal_plan import LEG_SCHEMAS
from auranav.schemas.ids import SchemaId
from auranav.schemas.messages import LegGoal, SchemaFeedback, SchemaResult

Handle = GoalHandle[Any, SchemaFeedback, SchemaResult]
EndCallback = Callable[[SchemaId, Handle], None]


class SchemaGroupClient:
    """The plan sequencer's side of the schema actions of one robot.

    Parameters
    ----------
    robot : str
        Robot name.
    bus : Bus
        The bus the schema controller serves its actions on.
    on_end : callable
        ``on_end(schema_id, handle)`` when a goal this client still owns ends (succeeded,
        aborted, lost, or pre-empted by somebody else).
    accept_timeout_s : float
        Seconds within which a schema's server must accept a goal (else LOST).
    """

    def __init__(
        self, robot: str, bus: Bus, on_end: EndCallback, *, accept_timeout_s: float = 1.0
    ) -> None:
        self.robot = robot
        self._on_end = on_end
        self._accept_timeout_s = accept_timeout_s
        self._clients: dict[SchemaId, ActionClient[Any, SchemaFeedback, SchemaResult]] = {
            schema_id: bus.action_client(
                topics.call(robot, schema_id),
                LegGoal if schema_id in LEG_SCHEMAS else Empty,
                SchemaFeedback,
                SchemaResult,
            )
            for schema_id in SchemaId
        }
        self._handles: dict[SchemaId, Handle] = {}
        self.calls: list[tuple[str, SchemaId]] = []
        """Every ``("call" | "regoal" | "cancel", schema)`` sent, in order (for tests and logs)."""

    @property
    def active(self) -> frozenset[SchemaId]:
        """The schemas instantiated by this client and not ended."""
        return frozenset(s for s, h in self._handles.items() if not h.done())

    def handle(self, schema_id: SchemaId) -> Handle | None:
        """Return the current goal handle of ``schema_id`` (None if not instantiated).

        Parameters
        ----------
        schema_id : SchemaId
            Which schema.

        Returns
        -------
        GoalHandle or None
        """
        return self._handles.get(schema_id)

    def apply(self, group: frozenset[SchemaId], leg: LegGoal) -> None:
        """Make ``group`` the instantiated set, with ``leg`` as the goal of the leg schemas.

        Parameters
        ----------
        group : frozenset of SchemaId
            The schemas the new state needs.
        leg : LegGoal
            The current leg (route ends and last waypoint passed).
        """
        for schema_id in sorted(self.active - group, key=lambda s: s.value):
            self._cancel(schema_id)
        for schema_id in sorted(group, key=lambda s: s.value):
            if schema_id in LEG_SCHEMAS:
                kind = "regoal" if schema_id in self.active else "call"
                self._send(schema_id, leg, kind)
            elif schema_id not in self.active:
                self._send(schema_id, Empty(), "call")

    def cancel_all(self) -> None:
        """Deinstantiate every schema this client instantiated."""
        for schema_id in sorted(self.active, key=lambda s: s.value):
            self._cancel(schema_id)

    def _cancel(self, schema_id: SchemaId) -> None:
        handle = self._handles.pop(schema_id)
        self.calls.append(("cancel", schema_id))
        handle.cancel()

    def _send(self, schema_id: SchemaId, goal: Message, kind: str) -> None:
        self._handles.pop(schema_id, None)  # a re-goal pre-empts the old handle: not ours now
        self.calls.append((kind, schema_id))
        handle = self._clients[schema_id].send_goal(goal, accept_timeout_s=self._accept_timeout_s)
        self._handles[schema_id] = handle
        handle.add_done_callback(partial(self._ended, schema_id))

    def _ended(self, schema_id: SchemaId, handle: Handle) -> None:
        if self._handles.get(schema_id) is handle:
            self._on_end(schema_id, handle)
