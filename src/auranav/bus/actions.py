"""Actions: long-running goals with feedback, result, cancel and preemption, built on topics.

Wire layout under the action name ``A`` (e.g. ``/amiro1/call_stay_on_path``): the client
publishes :class:`~auranav.bus.messages.ActionGoal` on ``A/goal`` and
:class:`~auranav.bus.messages.ActionCancel` on ``A/cancel``; the server publishes
:class:`~auranav.bus.messages.ActionStatus` (ACTIVE) on ``A/status``,
:class:`~auranav.bus.messages.ActionFeedback` on ``A/feedback`` and the terminal
:class:`~auranav.bus.messages.ActionResult` on ``A/result``. Clients pick their own goals by id.
Only messages cross, so server and client may live in different processes.

Lifecycle of a goal (:class:`~auranav.bus.messages.GoalStatus`)::

    PENDING --accepted--> ACTIVE --succeed()--> SUCCEEDED
                                 --abort()----> ABORTED
                                 --cancel()---> CANCELED
                                 --new goal---> PREEMPTED
    PENDING --no server within accept_timeout_s--> LOST

A server pursues one goal at a time (like the thesis's simple action servers): a new goal, from
any client, preempts the active one, whose client sees PREEMPTED; the active goal sent again
(same id) changes nothing (its ACTIVE status is sent again). Server sketch::

    server = bus.action_server(topics.call("amiro1", "stay_on_path"),
                               StayOnPathGoal, StayOnPathFeedback, StayOnPathResult,
                               on_goal=schema.start, on_cancel=schema.stop)
    server.publish_feedback(StayOnPathFeedback(...)); server.succeed(StayOnPathResult(...))

Client sketch::

    client = bus.action_client(name, StayOnPathGoal, StayOnPathFeedback, StayOnPathResult)
    handle = client.send_goal(StayOnPathGoal(leg_key), on_feedback=print)
    ...; handle.status, handle.feedback, handle.result, handle.cancel()
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from typing import Generic, TypeVar

from auranav.bus.endpoint import Cancellable, Endpoint
from auranav.bus.errors import ActionStateError, TopicTypeError
from auranav.bus.messages import (
    ActionCancel,
    ActionFeedback,
    ActionGoal,
    ActionResult,
    ActionStatus,
    GoalStatus,
    Message,
)
from auranav.bus.topics import (
    action_cancel,
    action_feedback,
    action_goal,
    action_result,
    action_status,
    validate_topic,
)

G = TypeVar("G", bound=Message)
F = TypeVar("F", bound=Message)
R = TypeVar("R", bound=Message)

GoalCallback = Callable[[G], None]
"""``on_goal(goal)``: a new goal is active (the previous one, if any, was already preempted)."""
CancelCallback = Callable[[GoalStatus], None]
"""``on_cancel(status)``: the active goal ends by CANCELED or PREEMPTED; stop pursuing it."""

_log = logging.getLogger(__name__)


class ActionServer(Generic[G, F, R]):
    """Serves one action, one goal at a time (made by :meth:`Bus.action_server`).

    Parameters
    ----------
    bus : Endpoint
        The bus.
    name : str
        The action name.
    goal_type, feedback_type, result_type : type
        Message types of goal, feedback and result.
    on_goal : callable
        ``on_goal(goal)``, called once a goal is active. It may call :meth:`succeed` or
        :meth:`abort` at once. If it raises, the goal is aborted with the exception's text.
    on_cancel : callable or None
        ``on_cancel(status)`` with CANCELED or PREEMPTED, called before the result goes out,
        while :attr:`goal` still is the ending goal.
    """

    def __init__(
        self,
        bus: Endpoint,
        name: str,
        goal_type: type[G],
        feedback_type: type[F],
        result_type: type[R],
        *,
        on_goal: GoalCallback[G],
        on_cancel: CancelCallback | None = None,
    ) -> None:
        self.name = validate_topic(name)
        self.goal_type = goal_type
        self.feedback_type = feedback_type
        self.result_type = result_type
        self._bus = bus
        self._on_goal = on_goal
        self._on_cancel = on_cancel
        self._goal: G | None = None
        self._goal_id: str | None = None
        self._status = bus.publisher(action_status(name), ActionStatus)
        self._feedback = bus.publisher(action_feedback(name), ActionFeedback)
        self._result = bus.publisher(action_result(name), ActionResult)
        self._subscriptions = [
            bus.subscribe(action_goal(name), ActionGoal, self._on_goal_message),
            bus.subscribe(action_cancel(name), ActionCancel, self._on_cancel_message),
        ]

    # --- state ----------------------------------------------------------------------------------

    @property
    def active(self) -> bool:
        """Whether a goal is being pursued."""
        return self._goal_id is not None

    @property
    def goal(self) -> G | None:
        """The active goal, ``None`` when idle."""
        return self._goal

    @property
    def goal_id(self) -> str | None:
        """Id of the active goal, ``None`` when idle."""
        return self._goal_id

    # --- methods for the implementation ---------------------------------------------------------

    def publish_feedback(self, feedback: F) -> None:
        """Send progress of the active goal to its client.

        Parameters
        ----------
        feedback : Message
            A message of the feedback type.

        Raises
        ------
        ActionStateError
            If no goal is active.
        TopicTypeError
            If ``feedback`` is of another type.
        """
        goal_id = self._require_active("publish_feedback")
        if not isinstance(feedback, self.feedback_type):
            raise TopicTypeError(self.name, self.feedback_type.__name__, type(feedback).__name__)
        self._feedback.publish(ActionFeedback(goal_id, feedback, self._bus.clock.now_s()))

    def succeed(self, result: R | None = None, text: str = "") -> None:
        """End the active goal as SUCCEEDED.

        Parameters
        ----------
        result : Message or None
            A message of the result type.
        text : str
            Detail for the client.
        """
        self._finish(GoalStatus.SUCCEEDED, result, text, "succeed")

    def abort(self, text: str, result: R | None = None) -> None:
        """End the active goal as ABORTED.

        Parameters
        ----------
        text : str
            Why (for the client and the log), e.g. ``"left the tolerance band"``.
        result : Message or None
            A message of the result type, if there is something to report.
        """
        self._finish(GoalStatus.ABORTED, result, text, "abort")

    def close(self) -> None:
        """Stop serving; an active goal is aborted."""
        if self.active:
            self.abort("action server closed")
        for subscription in self._subscriptions:
            self._bus.unsubscribe(subscription)

    # --- internals ------------------------------------------------------------------------------

    def _require_active(self, what: str) -> str:
        if self._goal_id is None:
            raise ActionStateError(f"action {self.name}: {what}() without an active goal")
        return self._goal_id

    def _finish(self, status: GoalStatus, result: R | None, text: str, what: str) -> None:
        goal_id = self._require_active(what)
        if result is not None and not isinstance(result, self.result_type):
            raise TopicTypeError(self.name, self.result_type.__name__, type(result).__name__)
        self._goal = None
        self._goal_id = None
        self._result.publish(ActionResult(goal_id, status, result, text, self._bus.clock.now_s()))

    def _end_by_client(self, status: GoalStatus, text: str) -> None:
        """End the active goal as CANCELED or PREEMPTED, telling the implementation first."""
        if self._on_cancel is not None:
            self._on_cancel(status)
        if self.active:  # on_cancel may have finished the goal itself
            self._finish(status, None, text, status.name.lower())

    def _on_goal_message(self, envelope: ActionGoal) -> None:
        now_s = self._bus.clock.now_s()
        goal = envelope.goal
        if not isinstance(goal, self.goal_type):
            text = f"action {self.name} takes {self.goal_type.__name__}, got {type(goal).__name__}"
            _log.warning("%s (goal %s)", text, envelope.goal_id)
            self._result.publish(
                ActionResult(envelope.goal_id, GoalStatus.ABORTED, None, text, now_s)
            )
            return
        if self._goal_id == envelope.goal_id:
            # the goal it pursues, sent again (a schema guard after a lost link): still ACTIVE
            self._status.publish(ActionStatus(envelope.goal_id, GoalStatus.ACTIVE, "", now_s))
            return
        if self._goal_id is not None:
            self._end_by_client(GoalStatus.PREEMPTED, f"preempted by goal {envelope.goal_id}")
        self._goal = goal
        self._goal_id = envelope.goal_id
        self._status.publish(ActionStatus(envelope.goal_id, GoalStatus.ACTIVE, "", now_s))
        try:
            self._on_goal(goal)
        except Exception as exc:  # the failure is the goal's outcome, reported to its client
            text = f"on_goal failed: {type(exc).__name__}: {exc}"
            _log.warning("action %s, goal %s: %s", self.name, envelope.goal_id, text)
            if self._goal_id == envelope.goal_id:
                self.abort(text)

    def _on_cancel_message(self, envelope: ActionCancel) -> None:
        if envelope.goal_id != self._goal_id:
            _log.debug(
                "action %s: cancel of goal %s ignored (not active)", self.name, envelope.goal_id
            )
            return
        self._end_by_client(GoalStatus.CANCELED, "canceled by the client")


class GoalHandle(Generic[G, F, R]):
    """The client's view of one goal (returned by :meth:`ActionClient.send_goal`).

    Parameters
    ----------
    client : ActionClient
        The client that sent the goal.
    goal_id : str
        The goal's id.
    goal : Message
        The goal.
    """

    def __init__(self, client: ActionClient[G, F, R], goal_id: str, goal: G) -> None:
        self.goal_id = goal_id
        self.goal = goal
        self.status = GoalStatus.PENDING
        """Current status."""
        self.text = ""
        """Detail of the latest status (why it aborted, which goal preempted it)."""
        self.feedback: F | None = None
        """Latest feedback, ``None`` before the first."""
        self.result: R | None = None
        """The result, once the goal ended with one."""
        self.feedback_count = 0
        """Feedback messages received."""
        self._client = client
        self._callbacks: list[Callable[[GoalHandle[G, F, R]], None]] = []

    def done(self) -> bool:
        """Return whether the goal has ended (status terminal).

        Returns
        -------
        bool
            True once SUCCEEDED, ABORTED, CANCELED, PREEMPTED or LOST.
        """
        return self.status.terminal

    def cancel(self) -> None:
        """Ask the server to cancel the goal (the status becomes CANCELED when it confirms)."""
        if not self.done():
            self._client._send_cancel(self.goal_id)

    def add_done_callback(self, callback: Callable[[GoalHandle[G, F, R]], None]) -> None:
        """Call ``callback(handle)`` when the goal ends (at once if it has).

        Parameters
        ----------
        callback : callable
            Called with this handle.
        """
        if self.done():
            callback(self)
        else:
            self._callbacks.append(callback)

    def _end(self, status: GoalStatus, result: R | None, text: str) -> None:
        self.status = status
        self.result = result
        self.text = text
        callbacks, self._callbacks = self._callbacks, []
        for callback in callbacks:
            callback(self)

    def __repr__(self) -> str:
        return f"GoalHandle({self.goal_id!r}, {self.status.name})"


class ActionClient(Generic[G, F, R]):
    """Sends goals to one action (made by :meth:`Bus.action_client`).

    Parameters
    ----------
    bus : Endpoint
        The bus.
    name : str
        The action name.
    goal_type, feedback_type, result_type : type
        Message types of goal, feedback and result.
    """

    def __init__(
        self,
        bus: Endpoint,
        name: str,
        goal_type: type[G],
        feedback_type: type[F],
        result_type: type[R],
    ) -> None:
        self.name = validate_topic(name)
        self.goal_type = goal_type
        self.feedback_type = feedback_type
        self.result_type = result_type
        self._bus = bus
        self._handles: dict[str, tuple[GoalHandle[G, F, R], Callable[[F], None] | None]] = {}
        self._accept_timers: dict[str, Cancellable] = {}
        self._goals = bus.publisher(action_goal(name), ActionGoal)
        self._cancels = bus.publisher(action_cancel(name), ActionCancel)
        self._subscriptions = [
            bus.subscribe(action_status(name), ActionStatus, self._on_status),
            bus.subscribe(action_feedback(name), ActionFeedback, self._on_feedback),
            bus.subscribe(action_result(name), ActionResult, self._on_result),
        ]

    def send_goal(
        self,
        goal: G,
        *,
        on_feedback: Callable[[F], None] | None = None,
        accept_timeout_s: float = 1.0,
    ) -> GoalHandle[G, F, R]:
        """Send ``goal`` (preempting whatever goal the server pursues).

        Parameters
        ----------
        goal : Message
            A message of the goal type.
        on_feedback : callable or None
            Called with each feedback message of this goal.
        accept_timeout_s : float
            Seconds of the bus's clock within which a server must accept the goal; otherwise
            the goal is LOST (and a cancel is sent, in case a server accepts it late).

        Returns
        -------
        GoalHandle
            ``status``, ``feedback``, ``result``, ``text``, ``done()``, ``cancel()``.

        Raises
        ------
        TopicTypeError
            If ``goal`` is not of the goal type.
        """
        if not isinstance(goal, self.goal_type):
            raise TopicTypeError(self.name, self.goal_type.__name__, type(goal).__name__)
        if not (accept_timeout_s > 0 and math.isfinite(accept_timeout_s)):
            raise ValueError(f"accept_timeout_s must be finite and > 0, got {accept_timeout_s!r}")
        goal_id = self._bus.new_id()
        handle: GoalHandle[G, F, R] = GoalHandle(self, goal_id, goal)
        self._handles[goal_id] = (handle, on_feedback)
        self._accept_timers[goal_id] = self._bus.call_later(
            accept_timeout_s, lambda: self._on_accept_timeout(goal_id, accept_timeout_s)
        )
        self._goals.publish(ActionGoal(goal_id, goal, self._bus.clock.now_s()))
        return handle

    @property
    def active_goals(self) -> tuple[GoalHandle[G, F, R], ...]:
        """Handles of this client's goals that have not ended."""
        return tuple(handle for handle, _ in self._handles.values())

    def close(self) -> None:
        """Stop listening (goals still running on the server are not cancelled)."""
        for subscription in self._subscriptions:
            self._bus.unsubscribe(subscription)
        for timer in self._accept_timers.values():
            timer.cancel()

    def _send_cancel(self, goal_id: str) -> None:
        self._cancels.publish(ActionCancel(goal_id, self._bus.clock.now_s()))

    def _on_status(self, message: ActionStatus) -> None:
        entry = self._handles.get(message.goal_id)
        if entry is None:
            return
        handle = entry[0]
        if message.status is GoalStatus.ACTIVE and handle.status is GoalStatus.PENDING:
            handle.status = GoalStatus.ACTIVE
            handle.text = message.text
            timer = self._accept_timers.pop(message.goal_id, None)
            if timer is not None:
                timer.cancel()

    def _on_feedback(self, message: ActionFeedback) -> None:
        entry = self._handles.get(message.goal_id)
        if entry is None:
            return
        handle, on_feedback = entry
        feedback = message.feedback
        if not isinstance(feedback, self.feedback_type):
            _log.warning(
                "action %s: dropped feedback %s of goal %s (expected %s)",
                self.name,
                type(feedback).__name__,
                message.goal_id,
                self.feedback_type.__name__,
            )
            return
        handle.feedback = feedback
        handle.feedback_count += 1
        if on_feedback is not None:
            on_feedback(feedback)

    def _on_result(self, message: ActionResult) -> None:
        entry = self._handles.pop(message.goal_id, None)
        if entry is None:
            return
        timer = self._accept_timers.pop(message.goal_id, None)
        if timer is not None:
            timer.cancel()
        handle = entry[0]
        result = message.result
        if result is not None and not isinstance(result, self.result_type):
            text = (
                f"result of type {type(result).__name__}, expected {self.result_type.__name__}"
                f" (status {message.status.name}: {message.text})"
            )
            handle._end(GoalStatus.ABORTED, None, text)
            return
        handle._end(message.status, result, message.text)

    def _on_accept_timeout(self, goal_id: str, timeout_s: float) -> None:
        self._accept_timers.pop(goal_id, None)
        entry = self._handles.get(goal_id)
        if entry is None or entry[0].status is not GoalStatus.PENDING:
            return
        del self._handles[goal_id]
        self._send_cancel(goal_id)
        entry[0]._end(
            GoalStatus.LOST, None, f"no server of {self.name} accepted the goal in {timeout_s:g} s"
        )
