"""The in-process transport: every component in one process, delivery in a deterministic order.

Order: one FIFO queue for all topics; each message goes to its topic's subscribers in the order
they subscribed. A message published by a callback is queued behind the others and delivered
after the current one (never recursively), within the same :meth:`InProcessTransport.deliver`
call. Two runs that publish the same messages in the same order see the same deliveries.

With ``codec=`` every message is encoded to JSON text on publish and decoded on delivery, and the
decoded copy must equal the original: a debug mode that proves every message would survive the
distributed transport (subscribers then receive the decoded copy, as they would remotely).
"""

from __future__ import annotations

import threading
from collections import deque

from auranav.bus.codec import Codec
from auranav.bus.errors import BusError
from auranav.bus.messages import Message
from auranav.bus.topics import validate_topic
from auranav.bus.transport import MessageCallback, SubscriberTable, Subscription

MAX_DELIVERIES_PER_CALL = 1_000_000
"""A ``deliver`` call that keeps finding new messages beyond this many is a callback loop."""


class InProcessTransport:
    """Deliver messages between the buses of one process, in a deterministic order.

    Parameters
    ----------
    codec : Codec or None
        If given, send every message through the codec (debug: proves it serialises).

    Notes
    -----
    ``publish`` may be called from any thread; ``deliver`` runs the callbacks in the calling
    thread. The order across threads is the order in which ``publish`` appended to the queue.
    """

    def __init__(self, codec: Codec | None = None) -> None:
        self.codec = codec
        self._queue: deque[tuple[str, Message | str, Message]] = deque()
        # Copy-on-write tuples: delivery iterates them without copying under the lock.
        self._subscribers = SubscriberTable()
        self._condition = threading.Condition()
        self._waiting = 0
        """Threads blocked in :meth:`wait` (publish notifies only when there are any)."""
        self._woken = False
        self._closed = False
        self.delivered_count = 0
        """Messages delivered so far (a message with no subscriber counts as delivered)."""

    def publish(self, topic: str, message: Message) -> None:
        """Queue ``message`` on ``topic``.

        Parameters
        ----------
        topic : str
            A valid topic name.
        message : Message
            The message (encoded right away when a codec is set, so an error names the
            publisher's call site).
        """
        if self._closed:
            raise BusError("the transport is closed")
        payload: Message | str = message if self.codec is None else self.codec.dumps(message)
        # deque.append is atomic; a waiter counts itself in before it looks at the queue, so
        # either it sees this message or this sees it waiting and wakes it (no lost wake-up).
        self._queue.append((topic, payload, message))
        if self._waiting:
            with self._condition:
                self._condition.notify_all()

    def subscribe(self, topic: str, callback: MessageCallback) -> Subscription:
        """Call ``callback`` with every message of ``topic`` delivered from now on.

        Parameters
        ----------
        topic : str
            A valid topic name.
        callback : callable
            Called with the message.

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
        return subscription

    def unsubscribe(self, subscription: Subscription) -> None:
        """Stop ``subscription``; queued messages are no longer delivered to it.

        Parameters
        ----------
        subscription : Subscription
            A handle from :meth:`subscribe` (unsubscribing twice is harmless).
        """
        with self._condition:
            self._subscribers.remove(subscription)

    def pending(self) -> int:
        """Return the number of queued messages.

        Returns
        -------
        int
            Messages waiting for :meth:`deliver`.
        """
        return len(self._queue)

    def deliver(self) -> int:
        """Deliver queued messages, oldest first, until the queue is empty.

        Returns
        -------
        int
            How many messages were delivered.

        Raises
        ------
        BusError
            If callbacks keep publishing beyond :data:`MAX_DELIVERIES_PER_CALL` messages, or a
            message does not survive the codec unchanged (debug mode). A callback's exception
            propagates; the messages behind it stay queued.
        """
        count = 0
        queue = self._queue
        popleft = queue.popleft
        all_subscribers = self._subscribers.by_topic
        decoding = self.codec is not None
        try:
            while queue:
                # popleft is atomic, and subscriber tuples are replaced whole: no lock needed
                try:
                    topic, payload, message = popleft()
                except IndexError:  # emptied by another thread's deliver
                    break
                count += 1
                if count > MAX_DELIVERIES_PER_CALL:
                    raise BusError(
                        f"delivery did not settle after {MAX_DELIVERIES_PER_CALL} messages "
                        f"(last on {topic}): callbacks publish in a loop"
                    )
                if decoding and isinstance(payload, str):
                    message = self._checked_copy(topic, payload, message)
                for subscription in all_subscribers.get(topic, ()):
                    if subscription.active:
                        subscription.callback(message)
        finally:
            self.delivered_count += count
        return count

    def wait(self, timeout_s: float) -> None:
        """Block until a message is queued, :meth:`wake` is called, or ``timeout_s`` passed.

        Parameters
        ----------
        timeout_s : float
            Longest wait in real seconds.
        """
        with self._condition:
            self._waiting += 1
            try:
                if not self._queue and not self._woken and timeout_s > 0:
                    self._condition.wait(timeout_s)
            finally:
                self._waiting -= 1
            self._woken = False

    def wake(self) -> None:
        """Make a current or the next :meth:`wait` return at once."""
        with self._condition:
            self._woken = True
            self._condition.notify_all()

    def close(self) -> None:
        """Drop every subscription and the queue."""
        with self._condition:
            self._subscribers.clear()
            self._queue.clear()
            self._closed = True
            self._condition.notify_all()

    def _checked_copy(self, topic: str, text: str, original: Message) -> Message:
        """Decode a message (debug mode); it must equal the original."""
        if self.codec is None:  # pragma: no cover - only reached with a codec
            raise BusError("no codec to decode with")
        message = self.codec.loads(text)
        if message != original:
            raise BusError(
                f"message on {topic} changed through the codec: {original!r} -> {message!r}"
            )
        return message

    def _check_open(self) -> None:
        if self._closed:
            raise BusError("the transport is closed")
