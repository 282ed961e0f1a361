"""The errors of the message layer.

Every one derives from :class:`auranav.errors.AuranavError` and keeps its data as attributes
(``topic``, ``type_name``, ``field``, ``service`` ...), so a caller can react without parsing the
message text.
"""

from __future__ import annotations

from auranav.errors import AuranavError


class BusError(AuranavError):
    """Base of every error of :mod:`auranav.bus`."""


class TopicNameError(BusError, ValueError):
    """A topic, robot or node name does not follow the naming rules of :mod:`auranav.bus.topics`.

    Parameters
    ----------
    name : str
        The offending name.
    reason : str
        What is wrong with it.
    """

    def __init__(self, name: str, reason: str) -> None:
        super().__init__(f"bad name {name!r}: {reason}")
        self.name = name
        self.reason = reason


class TopicTypeError(BusError, TypeError):
    """A message of the wrong type for a topic, or a topic declared with two types.

    Parameters
    ----------
    topic : str
        The topic name.
    expected : str
        Name of the message type the topic carries.
    got : str
        Name of the type that arrived.
    """

    def __init__(self, topic: str, expected: str, got: str) -> None:
        super().__init__(f"topic {topic} carries {expected}, got {got}")
        self.topic = topic
        self.expected = expected
        self.got = got


class EncodeError(BusError, TypeError):
    """A message cannot be encoded (a field value of an unsupported type or a non-finite float).

    Parameters
    ----------
    type_name : str
        The message type.
    field : str
        Dotted path of the field inside the message ("" for the message itself).
    reason : str
        What is wrong.
    """

    def __init__(self, type_name: str, field: str, reason: str) -> None:
        where = f"{type_name}.{field}" if field else type_name
        super().__init__(f"cannot encode {where}: {reason}")
        self.type_name = type_name
        self.field = field
        self.reason = reason


class DecodeError(BusError, ValueError):
    """Encoded data does not match its message type (unknown type, version, field or value).

    Parameters
    ----------
    type_name : str
        The message type named by the data ("" when even that is unreadable).
    field : str
        Dotted path of the offending field ("" for the message itself).
    reason : str
        What is wrong.
    """

    def __init__(self, type_name: str, field: str, reason: str) -> None:
        where = f"{type_name}.{field}" if field else (type_name or "message")
        super().__init__(f"cannot decode {where}: {reason}")
        self.type_name = type_name
        self.field = field
        self.reason = reason


class ServiceError(BusError):
    """A service call failed: the handler raised, or returned something that is not a reply.

    Parameters
    ----------
    service : str
        The service name.
    reason : str
        The server's error message (the handler's exception type and text).
    """

    def __init__(self, service: str, reason: str) -> None:
        super().__init__(f"service {service} failed: {reason}")
        self.service = service
        self.reason = reason


class ServiceTimeout(ServiceError):
    """No reply arrived within the timeout, measured on the bus's clock.

    Parameters
    ----------
    service : str
        The service name.
    timeout_s : float
        The timeout that expired, in seconds of the bus's clock.
    """

    def __init__(self, service: str, timeout_s: float) -> None:
        BusError.__init__(
            self, f"service {service} gave no reply within {timeout_s:g} s (no server running?)"
        )
        self.service = service
        self.reason = "timeout"
        self.timeout_s = timeout_s


class NotDoneError(BusError):
    """The result of a future or goal was asked for before it arrived (results never block)."""


class ActionStateError(BusError):
    """An action server method was called with no active goal (e.g. ``succeed`` twice)."""


class StaleError(BusError):
    """The latest value of a topic is missing or older than allowed.

    Parameters
    ----------
    topic : str
        The topic name.
    age_s : float
        Age of the latest value in seconds (``inf`` when nothing arrived yet).
    max_age_s : float
        The allowed age in seconds.
    """

    def __init__(self, topic: str, age_s: float, max_age_s: float) -> None:
        what = "no message yet" if age_s == float("inf") else f"latest is {age_s:.3f} s old"
        super().__init__(f"topic {topic} is stale: {what} (allowed {max_age_s:g} s)")
        self.topic = topic
        self.age_s = age_s
        self.max_age_s = max_age_s
