"""Faults raised by perceptual and motor schemas; they keep their data as attributes."""

from __future__ import annotations

from auranav.errors import AuranavError


class StaleInput(AuranavError):
    """A perceptual schema's input is missing or older than its allowed age: a fault, not a zero.

    Parameters
    ----------
    topic : str
        The topic whose latest value is too old (or never arrived).
    age_s : float or None
        Age of the latest value on the bus clock, in seconds; None if nothing arrived yet.
    max_age_s : float
        The configured maximum age, in seconds.
    """

    def __init__(self, topic: str, age_s: float | None, max_age_s: float) -> None:
        self.topic = topic
        self.age_s = age_s
        self.max_age_s = max_age_s
        if age_s is None:
            text = f"no message on {topic} yet (max age {max_age_s:.3f} s)"
        else:
            text = f"input {topic} is stale: age {age_s:.3f} s > max age {max_age_s:.3f} s"
        super().__init__(text)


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
