"""Faults raised by perceptual and motor schemas; they keep their data as attributes."""

from __future__ import annotations

from auranav.bus.errors import StaleError
from auranav.errors import AuranavError


class StaleInput(StaleError):
    """A perceptual schema's input is missing or older than its allowed age: a fault, not a zero.

    The bus's :class:`~auranav.bus.errors.StaleError` raised by a perceptual schema; the age is
    measured from the message's own ``stamp_s`` (when it was true) on the bus clock.

    Parameters
    ----------
    topic : str
        The topic whose latest value is too old (or never arrived).
    age_s : float
        Age of the latest value on the bus clock, in seconds; ``inf`` if nothing arrived yet.
    max_age_s : float
        The configured maximum age, in seconds.
    """


class SchemaFault(AuranavError):
    """A motor schema cannot do its job (bad goal, unknown leg, service error).

    Parameters
    ----------
    schema : str
        Sender name of the schema.
    reason : str
        What went wrong, for humans.
    """

    def __init__(self, schema: str, reason: str) -> None:
        self.schema = schema
        self.reason = reason
        super().__init__(f"{schema}: {reason}")
