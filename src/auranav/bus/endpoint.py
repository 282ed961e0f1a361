"""What services and actions need of a bus: the small protocol they type against.

:mod:`auranav.bus.services` and :mod:`auranav.bus.actions` are built on typed publish/subscribe,
one-shot timers, ids and a clock. They type their ``bus`` argument with :class:`Endpoint`
(which :class:`~auranav.bus.bus.Bus` satisfies) instead of importing the bus module, so the
bus imports them and nothing imports back.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol, TypeVar

from auranav.bus.clock import Clock
from auranav.bus.messages import Message
from auranav.bus.transport import Subscription

M = TypeVar("M", bound=Message)
M_contra = TypeVar("M_contra", bound=Message, contravariant=True)


class Sender(Protocol[M_contra]):
    """Publishes messages of one type on one topic (a :class:`~auranav.bus.bus.Publisher`)."""

    def publish(self, message: M_contra) -> None:
        """Send ``message`` to every subscriber of the topic."""
        ...


class Cancellable(Protocol):
    """A pending one-shot callback (a :class:`~auranav.bus.bus.Timer`)."""

    def cancel(self) -> None:
        """Withdraw the call (harmless after it ran)."""
        ...


class Endpoint(Protocol):
    """The part of :class:`~auranav.bus.bus.Bus` that services and actions use."""

    @property
    def node(self) -> str:
        """Name of the bus, unique among the buses sharing a transport."""
        ...

    @property
    def clock(self) -> Clock:
        """The time source."""
        ...

    def publisher(self, topic: str, msg_type: type[M]) -> Sender[M]:
        """Return a publisher of ``msg_type`` messages on ``topic``."""
        ...

    def subscribe(
        self, topic: str, msg_type: type[M], callback: Callable[[M], None]
    ) -> Subscription:
        """Call ``callback(message)`` for every message on ``topic``."""
        ...

    def unsubscribe(self, subscription: Subscription) -> None:
        """Stop a subscription."""
        ...

    def call_later(self, delay_s: float, callback: Callable[[], None]) -> Cancellable:
        """Call ``callback()`` ``delay_s`` seconds of the clock from now."""
        ...

    def new_serial(self) -> int:
        """Return the next number of the bus's deterministic counter."""
        ...

    def new_id(self) -> str:
        """Return an id unique on this bus (``"<node>/<serial>"``)."""
        ...
