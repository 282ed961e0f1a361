"""The transport interface: how messages move between the buses of components.

The :class:`~auranav.bus.bus.Bus` facade (typed topics, services, actions) sits on a
:class:`Transport`, which only moves messages by topic name. Everything above the bus is built on
these few methods, so a distributed transport (zenoh, issue 7) replaces the in-process one
without touching schemas, simulator or planners. A transport:

- ``publish(topic, message)`` queues a message (never calls subscribers from inside ``publish``);
- ``subscribe(topic, callback)`` / ``unsubscribe(subscription)`` (exact topic names, no wildcards);
- ``deliver()`` runs the callbacks of pending messages in the calling thread (the executor's),
  until nothing is pending, and returns how many messages it delivered;
- ``wait(timeout_s)`` blocks in real time until a message may be pending, ``wake()`` is called,
  or the timeout passes (a distributed transport's receiving threads use this to wake the
  executor; no busy loops);
- ``close()`` drops every subscription.

A transport carrying messages between processes encodes them with :class:`~auranav.bus.codec.Codec`
and must drop (and log, naming topic and sender) what fails to decode, never crash.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol, runtime_checkable

from auranav.bus.messages import Message

MessageCallback = Callable[[Message], None]
"""A subscriber: called with each message of its topic."""


class Subscription:
    """A handle of one subscription; ``active`` turns False once unsubscribed.

    Parameters
    ----------
    topic : str
        The topic name.
    callback : callable
        Called with each message of the topic.
    """

    __slots__ = ("topic", "callback", "active")

    def __init__(self, topic: str, callback: MessageCallback) -> None:
        self.topic = topic
        self.callback = callback
        self.active = True

    def __repr__(self) -> str:
        state = "active" if self.active else "closed"
        return f"Subscription({self.topic!r}, {state})"


@runtime_checkable
class Transport(Protocol):
    """Moves messages by topic name; see the module docstring for the contract."""

    def publish(self, topic: str, message: Message) -> None:
        """Queue ``message`` for the subscribers of ``topic`` (here and elsewhere)."""
        ...

    def subscribe(self, topic: str, callback: MessageCallback) -> Subscription:
        """Call ``callback`` with every message of ``topic`` from now on."""
        ...

    def unsubscribe(self, subscription: Subscription) -> None:
        """Stop a subscription (no further calls, even for messages already queued)."""
        ...

    def pending(self) -> int:
        """Return how many messages wait for delivery."""
        ...

    def deliver(self) -> int:
        """Run the callbacks of every pending message, also of those published meanwhile."""
        ...

    def wait(self, timeout_s: float) -> None:
        """Block until a message may be pending, :meth:`wake` is called or ``timeout_s`` passed."""
        ...

    def wake(self) -> None:
        """Make a current or the next :meth:`wait` return at once."""
        ...

    def close(self) -> None:
        """Drop every subscription; further use is an error."""
        ...


class SubscriberTable:
    """The subscriptions of a transport, by topic name.

    Each topic's subscriptions are an immutable tuple, replaced whole on every change, so a
    delivering thread may iterate ``by_topic.get(topic, ())`` without a lock. Changes are made
    under the owning transport's lock.
    """

    __slots__ = ("by_topic",)

    def __init__(self) -> None:
        self.by_topic: dict[str, tuple[Subscription, ...]] = {}

    def add(self, subscription: Subscription) -> bool:
        """Add a subscription; return True if it is the first of its topic.

        Parameters
        ----------
        subscription : Subscription
            The new handle.

        Returns
        -------
        bool
            Whether the topic had no subscription before.
        """
        before = self.by_topic.get(subscription.topic, ())
        self.by_topic[subscription.topic] = (*before, subscription)
        return not before

    def remove(self, subscription: Subscription) -> bool:
        """Deactivate and remove a subscription; return True if its topic has none left.

        Parameters
        ----------
        subscription : Subscription
            A handle from this table (removing it twice is harmless and returns False).

        Returns
        -------
        bool
            Whether this removed the topic's last subscription.
        """
        subscription.active = False
        subscribers = self.by_topic.get(subscription.topic)
        if subscribers is None or subscription not in subscribers:
            return False
        rest = tuple(s for s in subscribers if s is not subscription)
        if rest:
            self.by_topic[subscription.topic] = rest
            return False
        del self.by_topic[subscription.topic]
        return True

    def clear(self) -> None:
        """Deactivate and drop every subscription."""
        for subscribers in self.by_topic.values():
            for subscription in subscribers:
                subscription.active = False
        self.by_topic.clear()
