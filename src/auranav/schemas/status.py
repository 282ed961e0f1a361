"""Lifecycle status of a motor schema (the py_trees convention)."""

from __future__ import annotations

from enum import Enum


class Status(Enum):
    """What a schema's ``update()`` reports after one tick.

    ``INVALID`` means not running (never started, cancelled or pre-empted).
    """

    INVALID = "invalid"
    RUNNING = "running"
    SUCCESS = "success"
    FAILURE = "failure"

    @property
    def done(self) -> bool:
        """True for the two terminal outcomes, SUCCESS and FAILURE."""
        return self in (Status.SUCCESS, Status.FAILURE)
