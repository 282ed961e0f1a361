"""Stop a robot when one of its motor-schema processes dies; let it resume when it returns.

A :class:`SchemaGuard` runs beside a robot's plan sequencer. It watches the liveliness tokens
``auranav/alive/<robot>/<schema>`` of the robot's motor schemas and follows the goals of their
actions ``/R/call_<schema>`` on the bus (goal, cancel, result). When a schema it has seen alive
vanishes:

1. it interrupts move-robot at once (an INTERRUPT motor action from sender
   :data:`GUARD_SENDER` on ``/R/interconnection``, repeated while the schema is down): the robot
   stops at move-robot's next tick, well within 0.5 s. Move-robot, as in the thesis, never
   needs to know which schemas run. If move-robot itself (or the whole controller) died, nobody
   commands the robot any more and the simulator's drive-command watchdog stops it (0.3 s);
2. it reports the failure: a warning and :attr:`SchemaGuard.failures`.

When the schema's token returns, the guard sends the goals the dead server held again, with
their ids, to the new process (its action server accepts them as new; the plan sequencer's
handles, still ACTIVE, get their feedback and results as before), then releases the interrupt
(a zero COMMON action, as move-robot's latch expects): the robot resumes where it stood. The
plan sequencer never sees the outage; if the process does not come back, the mission planner's
order time limit ends the order with the reason (the plan stands in its state, robot stopped).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from functools import partial

from auranav.bus import topics
from auranav.bus.bus import Bus, Publisher
from auranav.bus.messages import ActionCancel, ActionGoal, ActionKind, ActionResult, MotorAction
from auranav.bus.zenoh_liveliness import AliveEvent
from auranav.bus.zenoh_transport import ZenohTransport
from auranav.schemas.ids import SchemaId

GUARD_SENDER = "runtime_guard"
"""Sender name of the guard's motor actions."""
GUARD_RATE_HZ = 20.0
"""Rate at which the interrupt is repeated while a schema is down."""

_log = logging.getLogger(__name__)


@dataclass(frozen=True)
class SchemaFailure:
    """A motor-schema process that died.

    Parameters
    ----------
    robot : str
        Robot name.
    schema : str
        Schema id value.
    time_s : float
        Clock time at which the guard saw it vanish.
    goals : tuple of str
        Ids of the goals the dead server held (sent again when it returns).
    """

    robot: str
    schema: str
    time_s: float
    goals: tuple[str, ...]


class SchemaGuard:
    """Watch one robot's motor-schema processes (see the module docstring).

    Parameters
    ----------
    bus : Bus
        The bus of the plan sequencer's process.
    transport : ZenohTransport
        Its transport (for the liveliness watch).
    robot : str
        Robot name.
    """

    def __init__(self, bus: Bus, transport: ZenohTransport, robot: str) -> None:
        self.robot = robot
        self._bus = bus
        self._names = {schema.value for schema in SchemaId}
        self._goals: dict[str, dict[str, ActionGoal]] = {name: {} for name in self._names}
        self._seen: set[str] = set()
        self.down: set[str] = set()
        """Schemas seen alive before and gone now."""
        self.failures: list[SchemaFailure] = []
        """Every death seen, oldest first."""
        self._actions = bus.publisher(topics.interconnection(robot), MotorAction)
        self._resend: dict[str, Publisher[ActionGoal]] = {}
        for schema in SchemaId:
            action = topics.call(robot, schema)
            goals = self._goals[schema.value]
            bus.subscribe(topics.action_goal(action), ActionGoal, partial(_keep, goals))
            bus.subscribe(topics.action_cancel(action), ActionCancel, partial(_drop, goals))
            bus.subscribe(topics.action_result(action), ActionResult, partial(_drop, goals))
            self._resend[schema.value] = bus.publisher(topics.action_goal(action), ActionGoal)
        self.watch = transport.watch_alive(self._on_alive, robot=robot)

    def _on_alive(self, event: AliveEvent) -> None:
        name = event.component.component
        if name not in self._names:
            return
        now = self._bus.clock.now_s()
        if event.alive:
            self._seen.add(name)
            if name in self.down:
                self.down.discard(name)
                held = list(self._goals[name].values())
                for goal in held:
                    self._resend[name].publish(ActionGoal(goal.goal_id, goal.goal, now))
                _log.warning(
                    "%s: motor schema %s is back: %d goal(s) sent again",
                    self.robot,
                    name,
                    len(held),
                )
                if not self.down:
                    self._actions.publish(
                        MotorAction(GUARD_SENDER, 0.0, 0.0, ActionKind.COMMON, now)
                    )
            return
        if name not in self._seen or name in self.down:
            return
        self.down.add(name)
        self.tick()
        goals = tuple(sorted(self._goals[name]))
        self.failures.append(SchemaFailure(self.robot, name, now, goals))
        _log.warning(
            "%s: motor schema %s died: robot interrupted until it returns (%d goal(s) held)",
            self.robot,
            name,
            len(goals),
        )

    def tick(self) -> None:
        """Repeat the interrupt while a schema is down (schedule at :data:`GUARD_RATE_HZ`)."""
        if self.down:
            now = self._bus.clock.now_s()
            self._actions.publish(MotorAction(GUARD_SENDER, 0.0, 0.0, ActionKind.INTERRUPT, now))


def _keep(goals: dict[str, ActionGoal], message: ActionGoal) -> None:
    goals.clear()  # one goal at a time: a new goal preempts the server's current one
    goals[message.goal_id] = message


def _drop(goals: dict[str, ActionGoal], message: ActionCancel | ActionResult) -> None:
    goals.pop(message.goal_id, None)
