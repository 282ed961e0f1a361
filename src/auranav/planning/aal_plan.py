"""The AAL plan (thesis 6.3, fig. 6.2): a python-statemachine machine over schema groups.

States and transitions are declared in one class body, so a bad plan (two initial states, an
exit from a final state, an unreachable state) fails when the class is defined, and an event
with no allowed transition raises. Each navigation state names its schema group in
:attr:`AalPlan.SCHEMA_GROUPS`; entering a state hands the group to the runner (the plan
sequencer), which deinstantiates what is no longer needed, calls what is new and re-goals
move-to-target and stay-on-path with the current leg (thesis 6.3: they are re-initialised in
every state but stay instantiated). Success control is the runner's: move-to-target's result
becomes the next event (``ascend``, ``transit``, ``descend``, ``arrive``), any schema's failure
becomes ``fault``.

The error state is reachable from every non-final state (thesis 5.2.1); from it the plan
sequencer re-plans (``replan``, into the state of the resumed leg) or gives up (``give_up``).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar, Protocol

from statemachine import State, StateMachine

from auranav.schemas.ids import SchemaId
from auranav.world.leg_kind import LegKind

_M = SchemaId.MOVE_ROBOT
_W = SchemaId.WAIT_FOR_OBSTACLE
_A = SchemaId.AVOID_OBSTACLE
_T = SchemaId.MOVE_TO_TARGET
_P = SchemaId.STAY_ON_PATH

LEG_SCHEMAS: frozenset[SchemaId] = frozenset({_T, _P})
"""Schemas that get the current leg as their goal and are re-goaled on every state entry."""


class PlanRunner(Protocol):
    """What the machine's callbacks need from the plan sequencer that runs it."""

    @property
    def leg_kind(self) -> LegKind | None:
        """Kind of the leg to drive now, None if none."""
        ...

    def instantiate(self, state: str, group: frozenset[SchemaId]) -> None:
        """Deinstantiate what is not in ``group``, call what is new, re-goal the leg schemas."""
        ...

    def deinstantiate_all(self, state: str) -> None:
        """Cancel every schema this plan instantiated."""
        ...

    def entered(self, state: str, detail: str) -> None:
        """Report a new current state (publish it)."""
        ...


class AalPlan(StateMachine):
    """Navigate from a station over the transit loop to another station (thesis fig. 6.2).

    Parameters
    ----------
    runner : PlanRunner
        The plan sequencer that executes the schema groups and knows the current leg.
    """

    enable_self_transition_entries = True  # re-entering navigate_to_descent reloads the leg

    idle = State(initial=True)
    navigate_to_gateway = State()
    navigate_to_descent = State()
    navigate_to_goal = State()
    error = State()
    done = State(final=True)
    failed = State(final=True)

    begin = (
        idle.to(navigate_to_gateway, cond="leg_leaves")
        | idle.to(navigate_to_descent, cond="leg_transits")
        | idle.to(navigate_to_goal, cond="leg_descends")
    )
    ascend = navigate_to_gateway.to(navigate_to_descent)
    transit = navigate_to_descent.to.itself()  # type: ignore[no-untyped-call]
    descend = navigate_to_descent.to(navigate_to_goal) | navigate_to_gateway.to(navigate_to_goal)
    arrive = navigate_to_goal.to(done)
    fault = (
        idle.to(error)
        | navigate_to_gateway.to(error)
        | navigate_to_descent.to(error)
        | navigate_to_goal.to(error)
    )
    replan = (
        error.to(navigate_to_gateway, cond="leg_leaves")
        | error.to(navigate_to_descent, cond="leg_transits")
        | error.to(navigate_to_goal, cond="leg_descends")
    )
    give_up = error.to(failed)
    abort = (
        idle.to(failed)
        | navigate_to_gateway.to(failed)
        | navigate_to_descent.to(failed)
        | navigate_to_goal.to(failed)
        | error.to(failed)
    )

    SCHEMA_GROUPS: ClassVar[Mapping[str, frozenset[SchemaId]]] = {
        "navigate_to_gateway": frozenset({_T, _P, _W, _M}),
        "navigate_to_descent": frozenset({_T, _P, _A, _M}),
        "navigate_to_goal": frozenset({_T, _P, _W, _M}),
    }
    """The motor schemas each navigation state instantiates (thesis 6.3)."""

    def __init__(self, runner: PlanRunner, **kwargs: Any) -> None:
        self.runner = runner
        super().__init__(**kwargs)

    # --- guards ---------------------------------------------------------------------------------

    def leg_leaves(self) -> bool:
        """Guard: the current leg leaves a station."""
        return self.runner.leg_kind is LegKind.LEAVE

    def leg_transits(self) -> bool:
        """Guard: the current leg runs along the transit loop."""
        return self.runner.leg_kind is LegKind.TRANSIT

    def leg_descends(self) -> bool:
        """Guard: the current leg descends to the target station."""
        return self.runner.leg_kind is LegKind.DESCEND

    # --- entry actions (deinstantiate, call) ------------------------------------------------

    def _navigate(self, state: str) -> None:
        self.runner.instantiate(state, self.SCHEMA_GROUPS[state])
        self.runner.entered(state, "")

    def on_enter_navigate_to_gateway(self) -> None:
        """Instantiate the gateway group on the leaving leg."""
        self._navigate("navigate_to_gateway")

    def on_enter_navigate_to_descent(self) -> None:
        """Instantiate the transit group; runs again at every exit (``transit``)."""
        self._navigate("navigate_to_descent")

    def on_enter_navigate_to_goal(self) -> None:
        """Instantiate the goal group on the descending leg."""
        self._navigate("navigate_to_goal")

    def on_enter_error(self, reason: str = "") -> None:
        """Stop every schema; the plan sequencer decides between re-plan and giving up.

        Parameters
        ----------
        reason : str
            Why the plan failed (passed with the ``fault`` event).
        """
        self.runner.deinstantiate_all("error")
        self.runner.entered("error", reason)

    def on_enter_done(self) -> None:
        """Stop every schema: the robot stands on the target."""
        self.runner.deinstantiate_all("done")
        self.runner.entered("done", "arrived")

    def on_enter_failed(self, reason: str = "") -> None:
        """Stop every schema: the plan is over without success.

        Parameters
        ----------
        reason : str
            Why (passed with ``give_up`` or ``abort``).
        """
        self.runner.deinstantiate_all("failed")
        self.runner.entered("failed", reason)


def _check_schema_groups(machine: type[AalPlan]) -> None:
    """Fail at import if a schema group names a state the machine lacks."""
    known = {state.id for state in machine.states}
    for name in machine.SCHEMA_GROUPS:
        if name not in known:
            raise TypeError(f"{machine.__name__}: schema group for unknown state {name!r}")
        if not machine.SCHEMA_GROUPS.get(name):
            raise TypeError(f"{machine.__name__}: state {name!r} has no schema group")


_check_schema_groups(AalPlan)
