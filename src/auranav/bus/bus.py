"""The bus facade that components use: typed topics, timers, services and actions on a clock.

Sketch::

    bus = Bus(InProcessTransport(), SimClock(), node="amiro1_controller")
    cmd = bus.publisher(topics.cmd_vel("amiro1"), DriveCommand)
    bus.subscribe(topics.odom("amiro1"), Odometry, on_odom)
    cmd.publish(DriveCommand(0.1, 0.0, bus.clock.now_s()))
    pose = bus.latest(topics.pose("amiro1"), PoseFix)   # latest value + its age
    bus.spin_once()                                     # deliver + fire due timers

Every topic has one message type. Declaring a topic (``publisher`` or ``subscribe``) with another
type than before on this bus, or publishing a message of another type, raises
:class:`~auranav.bus.errors.TopicTypeError` naming the topic and both types. A message of the
wrong type that arrives from elsewhere (another bus on the same transport, another process) is
dropped with a log line, never delivered.

Several buses may share one transport: they behave like separate processes (they share no
Python objects, only messages); ``node`` names must then differ, since ids of service calls and
action goals start with it. A bus is used from one thread (the executor's).
"""

from __future__ import annotations

import heapq
import logging
import math
from collections.abc import Callable
from typing import Generic, TypeVar

from auranav.bus.actions import ActionClient, ActionServer, CancelCallback, GoalCallback
from auranav.bus.clock import Clock, SimClock, seconds_to_ns
from auranav.bus.errors import StaleError, TopicTypeError
from auranav.bus.inprocess import InProcessTransport
from auranav.bus.messages import Message
from auranav.bus.services import ServiceClient, ServiceServer
from auranav.bus.topics import validate_segment, validate_topic
from auranav.bus.transport import Subscription, Transport

M = TypeVar("M", bound=Message)
Req = TypeVar("Req", bound=Message)
Rep = TypeVar("Rep", bound=Message)
G = TypeVar("G", bound=Message)
F = TypeVar("F", bound=Message)
R = TypeVar("R", bound=Message)

_log = logging.getLogger(__name__)


class Publisher(Generic[M]):
    """Publishes messages of one type on one topic (made by :meth:`Bus.publisher`).

    Parameters
    ----------
    bus : Bus
        The bus.
    topic : str
        The topic name.
    msg_type : type
        The message type of the topic.
    """

    __slots__ = ("_transport", "topic", "msg_type")

    def __init__(self, bus: Bus, topic: str, msg_type: type[M]) -> None:
        self._transport = bus.transport
        self.topic = topic
        self.msg_type = msg_type

    def publish(self, message: M) -> None:
        """Send ``message`` to every subscriber of the topic.

        Parameters
        ----------
        message : Message
            A message of the topic's type.

        Raises
        ------
        TopicTypeError
            If ``message`` is of another type.
        """
        if type(message) is not self.msg_type and not isinstance(message, self.msg_type):
            raise TopicTypeError(self.topic, self.msg_type.__name__, type(message).__name__)
        self._transport.publish(self.topic, message)

    def __repr__(self) -> str:
        return f"Publisher({self.topic!r}, {self.msg_type.__name__})"


class Timer:
    """A callback due at a time of the bus's clock (made by :meth:`Bus.call_at`).

    Parameters
    ----------
    due_ns : int
        When the callback is due, in clock nanoseconds.
    callback : callable
        Called with no arguments once due.
    """

    __slots__ = ("due_ns", "callback", "cancelled")

    def __init__(self, due_ns: int, callback: Callable[[], None]) -> None:
        self.due_ns = due_ns
        self.callback = callback
        self.cancelled = False

    def cancel(self) -> None:
        """Do not call the callback (harmless after it ran)."""
        self.cancelled = True


class Latest(Generic[M]):
    """The latest message of a topic and its age on the bus's clock (made by :meth:`Bus.latest`).

    Parameters
    ----------
    bus : Bus
        The bus.
    topic : str
        The topic name.
    msg_type : type
        The message type of the topic.
    """

    def __init__(self, bus: Bus, topic: str, msg_type: type[M]) -> None:
        self.topic = topic
        self.value: M | None = None
        """The latest message, ``None`` before the first."""
        self.received_s: float | None = None
        """Clock time at which :attr:`value` was delivered, in seconds."""
        self.count = 0
        """Messages received so far."""
        self._bus = bus
        self._subscription = bus.subscribe(topic, msg_type, self._on_message)

    def _on_message(self, message: M) -> None:
        self.value = message
        self.received_s = self._bus.clock.now_s()
        self.count += 1

    def age_s(self) -> float:
        """Return seconds since the latest message arrived (``inf`` before the first).

        Returns
        -------
        float
            Age on the bus's clock, in seconds.
        """
        if self.received_s is None:
            return math.inf
        return self._bus.clock.now_s() - self.received_s

    def fresh(self, max_age_s: float) -> M | None:
        """Return the latest message if it is at most ``max_age_s`` old, else ``None``.

        Parameters
        ----------
        max_age_s : float
            Allowed age in seconds.

        Returns
        -------
        Message or None
            The message, or ``None`` when missing or stale.
        """
        return self.value if self.age_s() <= max_age_s else None

    def get(self, max_age_s: float) -> M:
        """Return the latest message, raising if it is missing or older than ``max_age_s``.

        Parameters
        ----------
        max_age_s : float
            Allowed age in seconds.

        Returns
        -------
        Message
            The latest message.

        Raises
        ------
        StaleError
            Naming the topic, the age and the limit: a stale input is a fault, not a zero.
        """
        age_s = self.age_s()
        if self.value is None or age_s > max_age_s:
            raise StaleError(self.topic, age_s, max_age_s)
        return self.value

    def close(self) -> None:
        """Stop listening."""
        self._bus.unsubscribe(self._subscription)


class Bus:
    """Typed publish/subscribe, timers, services and actions over a transport, on a clock.

    Parameters
    ----------
    transport : Transport or None
        How messages move; a new :class:`InProcessTransport` when ``None``.
    clock : Clock or None
        The time source of every component on this bus; a new :class:`SimClock` when ``None``.
    node : str
        Name of this bus (a valid name segment), unique among the buses sharing a transport.
    """

    def __init__(
        self,
        transport: Transport | None = None,
        clock: Clock | None = None,
        *,
        node: str = "main",
    ) -> None:
        self.transport: Transport = InProcessTransport() if transport is None else transport
        self.clock: Clock = SimClock() if clock is None else clock
        self.node = validate_segment(node, what="node name")
        self._topic_types: dict[str, type[Message]] = {}
        self._subscriptions: list[Subscription] = []
        self._timers: list[tuple[int, int, Timer]] = []
        self._timer_count = 0
        self._id_count = 0

    # --- topics ---------------------------------------------------------------------------------

    def publisher(self, topic: str, msg_type: type[M]) -> Publisher[M]:
        """Return a publisher of ``msg_type`` messages on ``topic``.

        Parameters
        ----------
        topic : str
            A valid topic name (use the functions of :mod:`auranav.bus.topics`).
        msg_type : type
            The message type the topic carries.

        Returns
        -------
        Publisher
            Its ``publish(message)`` sends.

        Raises
        ------
        TopicTypeError
            If this bus already knows ``topic`` with another type.
        """
        self._declare(topic, msg_type)
        return Publisher(self, topic, msg_type)

    def subscribe(
        self, topic: str, msg_type: type[M], callback: Callable[[M], None]
    ) -> Subscription:
        """Call ``callback(message)`` for every message on ``topic``.

        Parameters
        ----------
        topic : str
            A valid topic name.
        msg_type : type
            The message type the topic carries; messages of other types are dropped and logged.
        callback : callable
            Called with each message, during delivery (never from inside ``publish``).

        Returns
        -------
        Subscription
            The handle for :meth:`unsubscribe`.

        Raises
        ------
        TopicTypeError
            If this bus already knows ``topic`` with another type.
        """
        self._declare(topic, msg_type)

        def deliver(message: Message) -> None:
            if type(message) is msg_type or isinstance(message, msg_type):
                callback(message)
            else:
                _log.warning(
                    "dropped a %s on %s: the topic carries %s",
                    type(message).__name__,
                    topic,
                    msg_type.__name__,
                )

        subscription = self.transport.subscribe(topic, deliver)
        self._subscriptions.append(subscription)
        return subscription

    def unsubscribe(self, subscription: Subscription) -> None:
        """Stop a subscription made by :meth:`subscribe`.

        Parameters
        ----------
        subscription : Subscription
            The handle (unsubscribing twice is harmless).
        """
        self.transport.unsubscribe(subscription)
        if subscription in self._subscriptions:
            self._subscriptions.remove(subscription)

    def latest(self, topic: str, msg_type: type[M]) -> Latest[M]:
        """Return a :class:`Latest` that keeps the newest message of ``topic`` and its age.

        Parameters
        ----------
        topic : str
            A valid topic name.
        msg_type : type
            The message type the topic carries.

        Returns
        -------
        Latest
            ``value``, ``age_s()``, ``fresh(max_age_s)``, ``get(max_age_s)``.
        """
        return Latest(self, topic, msg_type)

    def topic_type(self, topic: str) -> type[Message] | None:
        """Return the message type this bus knows for ``topic``, or ``None``.

        Parameters
        ----------
        topic : str
            A topic name.

        Returns
        -------
        type or None
            The declared type.
        """
        return self._topic_types.get(topic)

    def _declare(self, topic: str, msg_type: type[Message]) -> None:
        validate_topic(topic)
        if not (isinstance(msg_type, type) and issubclass(msg_type, Message)):
            raise TypeError(
                f"topic {topic}: message type must be a Message subclass, got {msg_type!r}"
            )
        known = self._topic_types.setdefault(topic, msg_type)
        if known is not msg_type:
            raise TopicTypeError(topic, known.__name__, msg_type.__name__)

    # --- timers ---------------------------------------------------------------------------------

    def call_at(self, t_s: float, callback: Callable[[], None]) -> Timer:
        """Call ``callback()`` once the clock reaches ``t_s`` (during :meth:`spin_once`).

        Parameters
        ----------
        t_s : float
            Clock time in seconds.
        callback : callable
            Called with no arguments.

        Returns
        -------
        Timer
            Its ``cancel()`` withdraws the call.
        """
        return self._add_timer(seconds_to_ns(t_s), callback)

    def call_later(self, delay_s: float, callback: Callable[[], None]) -> Timer:
        """Call ``callback()`` ``delay_s`` seconds of the bus's clock from now.

        Parameters
        ----------
        delay_s : float
            Delay in seconds, >= 0.
        callback : callable
            Called with no arguments.

        Returns
        -------
        Timer
            Its ``cancel()`` withdraws the call.
        """
        if not (delay_s >= 0 and math.isfinite(delay_s)):
            raise ValueError(f"delay_s must be finite and >= 0, got {delay_s!r}")
        return self._add_timer(self.clock.now_ns() + seconds_to_ns(delay_s), callback)

    def next_timer_ns(self) -> int | None:
        """Return when the next timer is due, in clock nanoseconds (``None`` if none).

        Returns
        -------
        int or None
            Due time of the earliest live timer.
        """
        while self._timers and self._timers[0][2].cancelled:
            heapq.heappop(self._timers)
        return self._timers[0][0] if self._timers else None

    def _add_timer(self, due_ns: int, callback: Callable[[], None]) -> Timer:
        timer = Timer(due_ns, callback)
        self._timer_count += 1
        heapq.heappush(self._timers, (due_ns, self._timer_count, timer))
        return timer

    def _fire_due_timers(self) -> int:
        now_ns = self.clock.now_ns()
        fired = 0
        while self._timers and self._timers[0][0] <= now_ns:
            _, _, timer = heapq.heappop(self._timers)
            if not timer.cancelled:
                timer.cancelled = True
                timer.callback()
                fired += 1
        return fired

    # --- running --------------------------------------------------------------------------------

    def spin_once(self) -> int:
        """Deliver pending messages and fire due timers until neither is left.

        Returns
        -------
        int
            Messages delivered plus timers fired.
        """
        count = 0
        while True:
            count += self.transport.deliver()
            fired = self._fire_due_timers()
            count += fired
            if not fired and self.transport.pending() == 0:
                return count

    def new_serial(self) -> int:
        """Return the next number of this bus's deterministic counter (1, 2, 3, ...).

        Returns
        -------
        int
            A number never returned before by this bus.
        """
        self._id_count += 1
        return self._id_count

    def new_id(self) -> str:
        """Return an id unique on this bus and, with unique node names, across buses.

        Returns
        -------
        str
            ``"<node>/<serial>"``, numbered deterministically from 1.
        """
        return f"{self.node}/{self.new_serial()}"

    def close(self) -> None:
        """Drop this bus's subscriptions and timers (the transport stays open)."""
        for subscription in list(self._subscriptions):
            self.unsubscribe(subscription)
        self._timers.clear()

    # --- services and actions -------------------------------------------------------------------

    def serve(
        self,
        name: str,
        request_type: type[Req],
        reply_type: type[Rep],
        handler: Callable[[Req], Rep],
    ) -> ServiceServer[Req, Rep]:
        """Answer calls of service ``name`` with ``handler(request) -> reply``.

        Parameters
        ----------
        name : str
            The service name (a topic name).
        request_type, reply_type : type
            Message types of request and reply.
        handler : callable
            Computes the reply; an exception becomes a ``ServiceError`` at the caller.

        Returns
        -------
        ServiceServer
            Its ``close()`` stops serving.
        """
        return ServiceServer(self, name, request_type, reply_type, handler)

    def service_client(
        self, name: str, request_type: type[Req], reply_type: type[Rep]
    ) -> ServiceClient[Req, Rep]:
        """Return a client of service ``name``; its ``call(request, timeout_s)`` returns a Future.

        Parameters
        ----------
        name : str
            The service name.
        request_type, reply_type : type
            Message types of request and reply.

        Returns
        -------
        ServiceClient
            The client.
        """
        return ServiceClient(self, name, request_type, reply_type)

    def action_server(
        self,
        name: str,
        goal_type: type[G],
        feedback_type: type[F],
        result_type: type[R],
        *,
        on_goal: GoalCallback[G],
        on_cancel: CancelCallback | None = None,
    ) -> ActionServer[G, F, R]:
        """Serve action ``name`` (one goal at a time; a new goal preempts the current one).

        Parameters
        ----------
        name : str
            The action name, e.g. ``topics.call("amiro1", SchemaId.STAY_ON_PATH)``.
        goal_type, feedback_type, result_type : type
            Message types of goal, feedback and result.
        on_goal : callable
            ``on_goal(goal)``: a goal became active.
        on_cancel : callable or None
            ``on_cancel(status)``: the active goal ends by CANCELED or PREEMPTED.

        Returns
        -------
        ActionServer
            ``publish_feedback``, ``succeed``, ``abort``, ``goal``, ``active``.
        """
        return ActionServer(
            self, name, goal_type, feedback_type, result_type, on_goal=on_goal, on_cancel=on_cancel
        )

    def action_client(
        self, name: str, goal_type: type[G], feedback_type: type[F], result_type: type[R]
    ) -> ActionClient[G, F, R]:
        """Return a client of action ``name``; its ``send_goal(goal)`` returns a GoalHandle.

        Parameters
        ----------
        name : str
            The action name.
        goal_type, feedback_type, result_type : type
            Message types of goal, feedback and result.

        Returns
        -------
        ActionClient
            The client.
        """
        return ActionClient(self, name, goal_type, feedback_type, result_type)
