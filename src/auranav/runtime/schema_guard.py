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
(a zero COMMON action, as move-robot's latch expects): the robot resumes where it stood
(:attr:`SchemaGuard.on_back` lets the planner send a traffic hold again first). The
plan sequencer never sees the outage; if the process does not come back, the mission planner's
order time limit ends the order with the reason (the plan stands in its state, robot stopped),
or, with an ``outage_limit_s``, the guard's :attr:`SchemaGuard.on_outage` callbacks once a
schema has been gone that long (a lost link between machines looks the same as a dead process:
its tokens vanish; the planner then fails the robot's order with the reason).
"""

from __future__ import annotations

import logging
from collections.abc import Callable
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
    outage_limit_s : float or None
        Bus seconds a schema may be gone before :attr:`on_outage` is called (None: never).
    """

    def __init__(
        self,
        bus: Bus,
        transport: ZenohTransport,
        robot: str,
        *,
        outage_limit_s: float | None = None,
    ) -> None:
        self.robot = robot
        self.outage_limit_s = outage_limit_s
        self.on_outage: list[Callable[[str], None]] = []
        """Called once per outage with a reason, when a schema stays gone past the limit."""
        self._down_since: dict[str, float] = {}
        self._reported: set[str] = set()
        self.on_back: list[Callable[[str], None]] = []
        """Called with the schema's name when a schema returns, before its goals are sent again
        (e.g. to send it a traffic hold again: a new process starts with no feedback factors)."""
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
                self._down_since.pop(name, None)
                self._reported.discard(name)
                for callback in self.on_back:
                    callback(name)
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
        self._down_since[name] = now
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
            if self.outage_limit_s is not None:
                self._check_outage(now, self.outage_limit_s)

    def _check_outage(self, now_s: float, limit_s: float) -> None:
        late = sorted(
            name
            for name, since in self._down_since.items()
            if now_s - since > limit_s and name not in self._reported
        )
        if not late:
            return
        self._reported.update(late)
        reason = (
            f"motor schema{'s' * (len(late) > 1)} {', '.join(late)} of {self.robot} "
            f"unreachable for more than {limit_s:g} s (process or link down)"
        )
        _log.warning("%s", reason)
        for callback in self.on_outage:
            callback(reason)


def _keep(goals: dict[str, ActionGoal], message: ActionGoal) -> None:
    goals.clear()  # one goal at a time: a new goal preempts the server's current one
    goals[message.goal_id] = message


def _drop(goals: dict[str, ActionGoal], message: ActionCancel | ActionResult) -> None:
    goals.pop(message.goal_id, None)
