"""The registry of message types by wire name: explicit lists, no import side effects.

A :class:`MessageRegistry` is an immutable mapping ``TYPE_NAME -> type``. The bus's own types are
:data:`auranav.bus.messages.BUS_MESSAGE_TYPES`; a layer that defines more messages lists them
itself and extends the registry::

    registry = bus_registry().extended(StayOnPathGoal, StayOnPathResult)

Registration checks that each type is a frozen dataclass deriving from
:class:`~auranav.bus.messages.Message` with a ``TYPE_NAME`` of its own, and that names are unique.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Iterator

from auranav.bus.messages import BUS_MESSAGE_TYPES, Message


class MessageRegistry:
    """An immutable set of message types, looked up by their ``TYPE_NAME``.

    Parameters
    ----------
    types : iterable of Message subclasses
        The types to register.

    Raises
    ------
    TypeError
        If a type is not a frozen dataclass deriving from ``Message`` with its own ``TYPE_NAME``.
    ValueError
        If two different types share a name.
    """

    __slots__ = ("_by_name",)

    def __init__(self, types: Iterable[type[Message]] = ()) -> None:
        by_name: dict[str, type[Message]] = {}
        for cls in types:
            _check_message_type(cls)
            known = by_name.get(cls.TYPE_NAME)
            if known is not None and known is not cls:
                first = f"{known.__module__}.{known.__qualname__}"
                second = f"{cls.__module__}.{cls.__qualname__}"
                raise ValueError(
                    f"message name {cls.TYPE_NAME!r} is used by both {first} and {second}"
                )
            by_name[cls.TYPE_NAME] = cls
        self._by_name = by_name

    def extended(self, *types: type[Message]) -> MessageRegistry:
        """Return a new registry with ``types`` added to these.

        Parameters
        ----------
        *types : Message subclasses
            The types to add (already registered ones are accepted again).

        Returns
        -------
        MessageRegistry
            The combined registry; this one is unchanged.
        """
        return MessageRegistry((*self._by_name.values(), *types))

    def get(self, name: str) -> type[Message] | None:
        """Return the type registered as ``name``, or ``None``.

        Parameters
        ----------
        name : str
            A ``TYPE_NAME``.

        Returns
        -------
        type or None
            The message class.
        """
        return self._by_name.get(name)

    @property
    def names(self) -> tuple[str, ...]:
        """The registered names, sorted."""
        return tuple(sorted(self._by_name))

    def __contains__(self, item: object) -> bool:
        if isinstance(item, str):
            return item in self._by_name
        return isinstance(item, type) and self._by_name.get(getattr(item, "TYPE_NAME", "")) is item

    def __iter__(self) -> Iterator[type[Message]]:
        return iter(self._by_name.values())

    def __len__(self) -> int:
        return len(self._by_name)


def bus_registry() -> MessageRegistry:
    """Return the registry of the bus's own message types.

    Returns
    -------
    MessageRegistry
        :data:`~auranav.bus.messages.BUS_MESSAGE_TYPES` by name.
    """
    return MessageRegistry(BUS_MESSAGE_TYPES)


def _check_message_type(cls: object) -> None:
    """Raise ``TypeError`` unless ``cls`` can be registered as a message type."""
    if not (isinstance(cls, type) and issubclass(cls, Message)):
        raise TypeError(f"a message type must be a subclass of Message, got {cls!r}")
    name = f"{cls.__module__}.{cls.__qualname__}"
    if not dataclasses.is_dataclass(cls):
        raise TypeError(f"message type {name} must be a dataclass")
    params = getattr(cls, "__dataclass_params__", None)
    if params is None or not params.frozen:
        raise TypeError(f"message type {name} must be a frozen dataclass")
    own_name = cls.__dict__.get("TYPE_NAME")
    if not isinstance(own_name, str) or not own_name:
        raise TypeError(f"message type {name} must set its own TYPE_NAME class variable")
    if not isinstance(cls.VERSION, int) or isinstance(cls.VERSION, bool) or cls.VERSION < 1:
        raise TypeError(f"message type {name} must have an integer VERSION >= 1")
