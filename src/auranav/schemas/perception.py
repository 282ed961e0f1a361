"""Perceptual schemas: the latest value of a topic, transformed for a motor schema, with its age.

A stale input (missing, or older than its maximum age on the bus clock) raises
:class:`~auranav.schemas.errors.StaleInput` naming topic and age: a fault, never a zero. Ages are
measured from the message's ``stamp_s`` (when the value was true), so transport latency counts.
Perceptual schemas subscribe in ``setup(bus)``, never in ``__init__``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Generic, NamedTuple, TypeVar

from auranav.bus import topics
from auranav.bus.bus import Bus
from auranav.bus.messages import Feedback, FloorValues, Message, RfidReading, RingValues
from auranav.bus.transport import Subscription
from auranav.schemas.errors import StaleInput

M = TypeVar("M", bound=Message)
V = TypeVar("V")


class Reading(NamedTuple, Generic[V]):
    """A perceived value with its time (an immutable named tuple: made on every read).

    Parameters
    ----------
    value : V
        The transformed value.
    stamp_s : float
        Bus time at which the value was true, in seconds.
    age_s : float
        ``now - stamp_s`` when it was read, in seconds.
    """

    value: V
    stamp_s: float
    age_s: float


class Perceived(Generic[M, V]):
    """The latest message of one topic, transformed into the value a motor schema needs.

    Parameters
    ----------
    topic : str
        Topic name.
    msg_type : type
        Message type of the topic.
    transform : callable
        ``transform(message) -> value``.
    max_age_s : float
        Largest allowed age, in seconds of bus time.
    """

    def __init__(
        self,
        topic: str,
        msg_type: type[M],
        transform: Callable[[M], V],
        max_age_s: float,
    ) -> None:
        if not max_age_s > 0:
            raise ValueError(f"max_age_s must be positive, got {max_age_s}")
        self.topic = topic
        self.msg_type = msg_type
        self.transform = transform
        self.max_age_s = max_age_s
        self._bus: Bus | None = None
        self._subscription: Subscription | None = None
        self._message: M | None = None
        self._stamp_s = -math.inf

    def setup(self, bus: Bus) -> None:
        """Subscribe to the topic.

        Parameters
        ----------
        bus : Bus
            The robot's bus.
        """
        self._bus = bus
        self._subscription = bus.subscribe(self.topic, self.msg_type, self._on_message)

    def _on_message(self, message: M) -> None:
        stamp = getattr(message, "stamp_s", None)
        now = self._now()
        self._message = message
        self._stamp_s = float(stamp) if isinstance(stamp, (int, float)) else now

    def _now(self) -> float:
        if self._bus is None:
            raise RuntimeError(f"perceptual schema of {self.topic} used before setup(bus)")
        return self._bus.clock.now_s()

    @property
    def message(self) -> M | None:
        """The latest raw message (None before the first), regardless of age."""
        return self._message

    def get(self) -> Reading[V]:
        """Return the transformed latest value with its age.

        Returns
        -------
        Reading

        Raises
        ------
        StaleInput
            If no message arrived yet or the latest is older than ``max_age_s``.
        """
        now = self._now()
        if self._message is None:
            raise StaleInput(self.topic, math.inf, self.max_age_s)
        age = now - self._stamp_s
        if age > self.max_age_s:
            raise StaleInput(self.topic, age, self.max_age_s)
        return Reading(self.transform(self._message), self._stamp_s, age)

    def close(self) -> None:
        """Stop listening."""
        if self._bus is not None and self._subscription is not None:
            self._bus.unsubscribe(self._subscription)
            self._subscription = None


def _ticks(message: RingValues | FloorValues) -> tuple[float, ...]:
    return tuple(float(t) for t in message.ticks)


def get_ring_values(robot: str, max_age_s: float) -> Perceived[RingValues, tuple[float, ...]]:
    """Return the perceptual schema "get ring values": the 8 raw ring readings.

    Parameters
    ----------
    robot : str
        Robot name.
    max_age_s : float
        Largest allowed age, in seconds.

    Returns
    -------
    Perceived
        Value: tuple of 8 floats, ticks, by sensor index.
    """
    return Perceived(topics.proximity_ring(robot), RingValues, _ticks, max_age_s)


def get_floor_values(robot: str, max_age_s: float) -> Perceived[FloorValues, tuple[float, ...]]:
    """Return the perceptual schema "get floor values": the 4 raw floor readings.

    Parameters
    ----------
    robot : str
        Robot name.
    max_age_s : float
        Largest allowed age, in seconds.

    Returns
    -------
    Perceived
        Value: tuple of 4 floats, ticks (0 FRONT_RIGHT, 1 WHEEL_RIGHT, 2 WHEEL_LEFT, 3 FRONT_LEFT).
    """
    return Perceived(topics.proximity_floor(robot), FloorValues, _ticks, max_age_s)


def get_rfid(robot: str, max_age_s: float) -> Perceived[RfidReading, tuple[int, ...]]:
    """Return the perceptual schema "get RFID": the tags in range, nearest first.

    Parameters
    ----------
    robot : str
        Robot name.
    max_age_s : float
        Largest allowed age, in seconds.

    Returns
    -------
    Perceived
        Value: tuple of tag ids (possibly empty).
    """
    return Perceived(topics.rfid_tag_list(robot), RfidReading, lambda m: m.tag_ids, max_age_s)


class FeedbackGain:
    """The perceptual schema "get feedback": the gain other schemas set on this one.

    The gain is the product of the latest factor of every sender that addressed this schema
    (or all schemas, recipient None), so one sender's release does not undo another's factor.

    Parameters
    ----------
    robot : str
        Robot name.
    schema : str
        Sender name of the schema that listens.
    """

    def __init__(self, robot: str, schema: str) -> None:
        self.topic = topics.feedback(robot)
        self.schema = schema
        self._factors: dict[str, float] = {}
        self._gain: float = 1.0

    def setup(self, bus: Bus) -> None:
        """Subscribe to ``/R/feedback``.

        Parameters
        ----------
        bus : Bus
            The robot's bus.
        """
        bus.subscribe(self.topic, Feedback, self._on_feedback)

    def _on_feedback(self, message: Feedback) -> None:
        if message.addresses(self.schema) and message.sender != self.schema:
            self._factors[message.sender] = message.factor
            self._gain = math.prod(self._factors.values())

    @property
    def gain(self) -> float:
        """The product of the current factors (1 when nobody set one)."""
        return self._gain

    @property
    def factors(self) -> dict[str, float]:
        """The latest factor by sender (a copy)."""
        return dict(self._factors)
