"""The zenoh transport: the bus's topics between processes and machines.

A :class:`ZenohTransport` implements :class:`~auranav.bus.transport.Transport` on a zenoh
session. A topic ``/R/cmd_vel`` is the key expression ``R/cmd_vel``; each topic gets one zenoh
publisher (declared on first publish) and one zenoh subscriber (declared with its first local
subscription, shared by all of them). A received sample is decoded with the
:class:`~auranav.bus.codec.Codec` in zenoh's own thread and queued; :meth:`ZenohTransport.deliver`
runs the callbacks in the calling (executor) thread, so component code never runs concurrently.
A sample that fails to decode, or carries another type than a bus in this process declared for
its topic, is dropped with a warning naming topic, sender and reason; nothing else happens. The
warnings are rate-limited per topic (at most :data:`DROP_LOG_BURST` per
:data:`DROP_LOG_PERIOD_S`, the first of the next period saying how many were not warned about),
so a foreign publisher flooding a topic with garbage cannot flood the log; ``dropped_count``
and ``dropped_by_topic`` count every drop.

Own messages come back through zenoh like anybody's (zenoh delivers a session's publications to
its own subscribers), so several buses may share one transport, exactly as on the in-process
transport. Order: per publisher, FIFO (zenoh's reliable channel); across publishers, arrival order.

Services and actions stay on topics (:mod:`auranav.bus.services`, :mod:`auranav.bus.actions`)
rather than zenoh queryables: their timeouts then run on the bus's clock (simulated or scaled
wall time alike), handlers run in the executor thread like every other callback, late replies
and preemption behave exactly as in-process, and a test on the in-process bus covers the wire
protocol of the distributed one. The cost is a reply topic per client, declared once.

Liveliness: :meth:`ZenohTransport.declare_alive` holds a token ``auranav/alive/<robot>/<name>``
while the process lives; :meth:`ZenohTransport.watch_alive` reports appearing and vanishing
components to a callback, also from the executor thread (through :meth:`deliver`).

Sketch::

    transport = ZenohTransport.open(ZenohSettings(), Codec(registry), sender="amiro1_move_robot")
    bus = Bus(transport, WallClock(start_ns=...), node="amiro1_move_robot")
    transport.add_type_source(bus.topic_type)
    token = transport.declare_alive(ComponentId("amiro1", "move_robot"))
"""

from __future__ import annotations

import logging
import math
import os
import threading
import time
from collections import deque
from collections.abc import Callable
from typing import Any

import zenoh

from auranav.bus.codec import Codec
from auranav.bus.errors import BusError, DecodeError
from auranav.bus.inprocess import MAX_DELIVERIES_PER_CALL
from auranav.bus.messages import Message
from auranav.bus.topics import key_expr, validate_topic
from auranav.bus.transport import MessageCallback, SubscriberTable, Subscription
from auranav.bus.zenoh_config import ZenohSettings, open_session
from auranav.bus.zenoh_liveliness import AliveEvent, ComponentId, watch_key
from auranav.bus.zenoh_wire import decode_frame, encode_frame

TypeSource = Callable[[str], type[Message] | None]
"""``topic -> declared message type or None`` (e.g. :meth:`Bus.topic_type`)."""
AliveCallback = Callable[[AliveEvent], None]
"""Called with each appearing or vanishing component."""

_log = logging.getLogger(__name__)
_UNKNOWN_SENDER = "an unknown sender"
DROP_LOG_PERIOD_S = 10.0
"""Period of the drop-warning rate limit, in monotonic seconds."""
DROP_LOG_BURST = 10
"""Most warnings about dropped samples on one topic within one period."""
_REASON_CHARS = 200
"""Longest reason quoted in a drop warning."""


class AliveWatch:
    """A running watch of liveliness tokens (made by :meth:`ZenohTransport.watch_alive`).

    Parameters
    ----------
    callback : callable
        Called with each :class:`AliveEvent`, in the executor thread.
    """

    def __init__(self, callback: AliveCallback) -> None:
        self.callback = callback
        self.active = True
        self.alive: set[ComponentId] = set()
        """Components alive as of the events delivered so far."""
        self._subscriber: Any = None

    def close(self) -> None:
        """Stop watching (no further callbacks)."""
        self.active = False
        if self._subscriber is not None:
            self._subscriber.undeclare()
            self._subscriber = None


class ZenohTransport:
    """Move the bus's messages over a zenoh session (see the module docstring).

    Parameters
    ----------
    session : zenoh.Session
        An open session.
    codec : Codec
        Encodes and decodes every message (its registry must know all types in use).
    sender : str or None
        This process's name in the attachment of every sample (for the logs of receivers);
        default ``pid<pid>``.
    owns_session : bool
        Close the session in :meth:`close`.
    monotonic : callable
        The clock of the drop-warning rate limit (seconds; default ``time.monotonic``).
    """

    def __init__(
        self,
        session: zenoh.Session,
        codec: Codec,
        *,
        sender: str | None = None,
        owns_session: bool = False,
        monotonic: Callable[[], float] = time.monotonic,
    ) -> None:
        self.session = session
        self.codec = codec
        self.sender = f"pid{os.getpid()}" if sender is None else sender
        self.role = "external"
        """How the session joined: ``hub``, ``member``, ``file`` or ``external`` (given)."""
        self._attachment = self.sender.encode("utf-8")
        self._owns_session = owns_session
        self._condition = threading.Condition()
        self._queue: deque[tuple[str, Any]] = deque()
        self._subscribers = SubscriberTable()
        self._zenoh_subscribers: dict[str, Any] = {}
        self._publishers: dict[str, zenoh.Publisher] = {}
        self._publisher_lock = threading.Lock()
        self._type_sources: list[TypeSource] = []
        self._tokens: list[zenoh.LivelinessToken] = []
        self._watches: list[AliveWatch] = []
        self._woken = False
        self._closed = False
        self.delivered_count = 0
        """Messages and liveliness events delivered so far."""
        self.dropped_count = 0
        """Received samples dropped (undecodable or of the wrong type)."""
        self.dropped_by_topic: dict[str, int] = {}
        """Dropped samples per topic."""
        self._monotonic = monotonic
        self._drop_lock = threading.Lock()
        self._drop_log: dict[str, tuple[float, int, int]] = {}
        """Topic -> (start of its warning period, warnings in it, drops not warned about)."""

    @classmethod
    def open(
        cls, settings: ZenohSettings, codec: Codec, *, sender: str | None = None
    ) -> ZenohTransport:
        """Open a session as ``settings`` say and return a transport that owns it.

        Parameters
        ----------
        settings : ZenohSettings
            Hub, role, extra endpoints or a configuration file.
        codec : Codec
            The codec of the message registry.
        sender : str or None
            This process's name for the receivers' logs.

        Returns
        -------
        ZenohTransport
            The transport; its ``role`` says whether it became the hub.
        """
        session, role = open_session(settings)
        transport = cls(session, codec, sender=sender, owns_session=True)
        transport.role = role
        return transport

    # --- the Transport protocol -----------------------------------------------------------------

    def publish(self, topic: str, message: Message) -> None:
        """Encode ``message`` and put it on ``topic``'s key expression.

        Parameters
        ----------
        topic : str
            A valid topic name.
        message : Message
            A message of a type the codec knows.

        Raises
        ------
        EncodeError
            If the message cannot be encoded (raised here, at the publisher's call site).
        BusError
            If the transport is closed.
        """
        self._check_open()
        payload = encode_frame(self.codec, message)
        publisher = self._publishers.get(topic)
        if publisher is None:
            publisher = self._declare_publisher(topic)
        publisher.put(payload, attachment=self._attachment)

    def subscribe(self, topic: str, callback: MessageCallback) -> Subscription:
        """Call ``callback`` with every message of ``topic`` delivered from now on.

        Parameters
        ----------
        topic : str
            A valid topic name.
        callback : callable
            Called with the message, in the thread that calls :meth:`deliver`.

        Returns
        -------
        Subscription
            The handle for :meth:`unsubscribe`.
        """
        self._check_open()
        validate_topic(topic)
        subscription = Subscription(topic, callback)
        with self._condition:
            self._subscribers.add(subscription)
            needs_zenoh = topic not in self._zenoh_subscribers
        if needs_zenoh:
            zenoh_subscriber = self.session.declare_subscriber(
                key_expr(topic), lambda sample: self._on_sample(topic, sample)
            )
            with self._condition:
                self._zenoh_subscribers[topic] = zenoh_subscriber
        return subscription

    def unsubscribe(self, subscription: Subscription) -> None:
        """Stop ``subscription``; messages already queued are no longer delivered to it.

        Parameters
        ----------
        subscription : Subscription
            A handle from :meth:`subscribe` (unsubscribing twice is harmless).
        """
        zenoh_subscriber = None
        with self._condition:
            if self._subscribers.remove(subscription):
                zenoh_subscriber = self._zenoh_subscribers.pop(subscription.topic, None)
        if zenoh_subscriber is not None and not self._closed:
            zenoh_subscriber.undeclare()

    def pending(self) -> int:
        """Return the number of received messages and events waiting for delivery.

        Returns
        -------
        int
            Queue length.
        """
        with self._condition:
            return len(self._queue)

    def deliver(self) -> int:
        """Run the callbacks of every queued message and liveliness event, oldest first.

        Returns
        -------
        int
            How many messages and events were delivered.

        Raises
        ------
        BusError
            If callbacks keep publishing beyond ``MAX_DELIVERIES_PER_CALL`` messages. A
            callback's exception propagates; the messages behind it stay queued.
        """
        count = 0
        while True:
            with self._condition:
                if not self._queue:
                    return count
                topic, item = self._queue.popleft()
                subscribers = self._subscribers.by_topic.get(topic, ()) if topic else ()
            count += 1
            self.delivered_count += 1
            if count > MAX_DELIVERIES_PER_CALL:
                raise BusError(
                    f"delivery did not settle after {MAX_DELIVERIES_PER_CALL} messages "
                    f"(last on {topic}): callbacks publish in a loop"
                )
            if not topic:
                watch, event = item
                if watch.active:
                    if event.alive:
                        watch.alive.add(event.component)
                    else:
                        watch.alive.discard(event.component)
                    watch.callback(event)
                continue
            for subscription in subscribers:
                if subscription.active:
                    subscription.callback(item)

    def wait(self, timeout_s: float) -> None:
        """Block until something is queued, :meth:`wake` is called, or ``timeout_s`` passed.

        Parameters
        ----------
        timeout_s : float
            Longest wait in real seconds.
        """
        with self._condition:
            if not self._queue and not self._woken and timeout_s > 0:
                self._condition.wait(timeout_s)
            self._woken = False

    def wake(self) -> None:
        """Make a current or the next :meth:`wait` return at once."""
        with self._condition:
            self._woken = True
            self._condition.notify_all()

    def close(self) -> None:
        """Undeclare everything, drop the queue and (if owned) close the session."""
        with self._condition:
            if self._closed:
                return
            self._closed = True
            self._subscribers.clear()
            zenoh_subscribers = list(self._zenoh_subscribers.values())
            self._zenoh_subscribers.clear()
            self._queue.clear()
            self._condition.notify_all()
        for watch in self._watches:
            watch.close()
        for entity in (*zenoh_subscribers, *self._publishers.values(), *self._tokens):
            try:
                entity.undeclare()
            except zenoh.ZError:  # the session may already be gone
                pass
        self._publishers.clear()
        self._tokens.clear()
        if self._owns_session:
            self.session.close()  # type: ignore[no-untyped-call]

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` was called."""
        return self._closed

    # --- type checks ----------------------------------------------------------------------------

    def add_type_source(self, source: TypeSource) -> None:
        """Check received messages against the topic types ``source`` knows.

        A received message whose topic has a declared type (by any source) and which is of
        another type is dropped in the receiving thread with a warning naming topic, sender,
        expected and received type.

        Parameters
        ----------
        source : callable
            ``topic -> type or None``, typically :meth:`Bus.topic_type` of a bus on this
            transport.
        """
        self._type_sources.append(source)

    def wait_for_subscribers(self, topic: str, timeout_s: float) -> bool:
        """Block until some subscriber (here or remote) matches ``topic``, or ``timeout_s`` passed.

        Pub/sub drops what is published before a subscriber is known, so a process that must not
        lose its first message (a command-line client) waits here first.

        Parameters
        ----------
        topic : str
            A valid topic name.
        timeout_s : float
            Longest wait in real seconds.

        Returns
        -------
        bool
            Whether a matching subscriber is known.
        """
        self._check_open()
        publisher = self._publishers.get(topic) or self._declare_publisher(topic)
        matched = threading.Event()
        listener = publisher.declare_matching_listener(
            lambda status: matched.set() if status.matching else None
        )
        try:
            if publisher.matching_status:
                return True
            return matched.wait(timeout_s)
        finally:
            listener.undeclare()  # type: ignore[no-untyped-call]

    # --- liveliness -----------------------------------------------------------------------------

    def declare_alive(self, component: ComponentId) -> zenoh.LivelinessToken:
        """Declare ``component`` alive for as long as this transport is open.

        Parameters
        ----------
        component : ComponentId
            The robot and name of the component.

        Returns
        -------
        zenoh.LivelinessToken
            Its ``undeclare()`` withdraws the token early.
        """
        self._check_open()
        token = self.session.liveliness().declare_token(component.key)
        self._tokens.append(token)
        return token

    def watch_alive(self, callback: AliveCallback, *, robot: str | None = None) -> AliveWatch:
        """Report appearing and vanishing components to ``callback`` (in :meth:`deliver`).

        Components already alive are reported as appearing first.

        Parameters
        ----------
        callback : callable
            Called with each :class:`AliveEvent`.
        robot : str or None
            Watch only this robot's components (``None``: every component).

        Returns
        -------
        AliveWatch
            Its ``alive`` set follows the events; ``close()`` stops it.
        """
        self._check_open()
        watch = AliveWatch(callback)

        def on_sample(sample: zenoh.Sample) -> None:
            component = ComponentId.from_key(str(sample.key_expr))
            if component is None:
                return
            event = AliveEvent(component, sample.kind == zenoh.SampleKind.PUT)
            self._enqueue("", (watch, event))

        watch._subscriber = self.session.liveliness().declare_subscriber(
            watch_key(robot), on_sample, history=True
        )
        self._watches.append(watch)
        return watch

    def alive_now(self, *, robot: str | None = None, timeout_s: float = 0.5) -> set[ComponentId]:
        """Return the components alive now (a blocking query; for command-line tools).

        Parameters
        ----------
        robot : str or None
            Only this robot's components (``None``: every component).
        timeout_s : float
            Longest wait for the answers, in real seconds.

        Returns
        -------
        set of ComponentId
            The components with a token.
        """
        self._check_open()
        found: set[ComponentId] = set()
        replies = self.session.liveliness().get(watch_key(robot), timeout=timeout_s)
        for reply in replies:
            sample = reply.ok
            if sample is None:
                continue
            component = ComponentId.from_key(str(sample.key_expr))
            if component is not None:
                found.add(component)
        return found

    # --- internals ------------------------------------------------------------------------------

    def _declare_publisher(self, topic: str) -> zenoh.Publisher:
        validate_topic(topic)
        with self._publisher_lock:
            publisher = self._publishers.get(topic)
            if publisher is None:
                publisher = self.session.declare_publisher(key_expr(topic))
                self._publishers[topic] = publisher
        return publisher

    def _on_sample(self, topic: str, sample: zenoh.Sample) -> None:
        """Decode a sample in zenoh's thread and queue it (never raises)."""
        if self._closed:
            return
        attachment = sample.attachment
        sender = _UNKNOWN_SENDER
        try:
            if attachment is not None:
                sender = attachment.to_bytes().decode("utf-8", errors="replace")[:80]
            message = decode_frame(self.codec, sample.payload.to_bytes())
            expected = self._expected_type(topic)
            if expected is not None and not isinstance(message, expected):
                self._drop(
                    topic,
                    sender,
                    f"the topic carries {expected.__name__}, got {type(message).__name__}",
                )
                return
        except DecodeError as exc:
            self._drop(topic, sender, str(exc))
            return
        except Exception as exc:  # never let a bad sample reach zenoh's thread
            self._drop(topic, sender, f"{type(exc).__name__}: {exc}")
            return
        self._enqueue(topic, message)

    def _expected_type(self, topic: str) -> type[Message] | None:
        for source in self._type_sources:
            known = source(topic)
            if known is not None:
                return known
        return None

    def _drop(self, topic: str, sender: str, reason: str) -> None:
        """Count a dropped sample; warn at most :data:`DROP_LOG_BURST` times per period per topic.

        A period of :data:`DROP_LOG_PERIOD_S` starts with the first warning on a topic; drops
        beyond the burst are counted, and the first warning of the next period says how many.
        """
        now = self._monotonic()
        with self._drop_lock:
            self.dropped_count += 1
            self.dropped_by_topic[topic] = self.dropped_by_topic.get(topic, 0) + 1
            start, logged, suppressed = self._drop_log.get(topic, (-math.inf, 0, 0))
            if now - start >= DROP_LOG_PERIOD_S:
                self._drop_log[topic] = (now, 1, 0)
            elif logged < DROP_LOG_BURST:
                self._drop_log[topic] = (start, logged + 1, suppressed)
                suppressed = 0
            else:
                self._drop_log[topic] = (start, logged, suppressed + 1)
                return
        text = reason if len(reason) <= _REASON_CHARS else reason[: _REASON_CHARS - 3] + "..."
        more = (
            f" ({suppressed} more dropped on this topic in the last {now - start:.0f} s)"
            if suppressed
            else ""
        )
        _log.warning("dropped a message on %s from %s: %s%s", topic, sender, text, more)

    def _enqueue(self, topic: str, item: Any) -> None:
        with self._condition:
            if self._closed:
                return
            self._queue.append((topic, item))
            self._condition.notify_all()

    def _check_open(self) -> None:
        if self._closed:
            raise BusError("the zenoh transport is closed")
