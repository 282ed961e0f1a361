"""Message types of the bus tests (a layer of their own, as the schema layer would define)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from auranav.bus.bus import Bus
from auranav.bus.clock import SimClock
from auranav.bus.executor import Executor
from auranav.bus.messages import Message


@dataclass(frozen=True, slots=True)
class AddRequest(Message):
    TYPE_NAME: ClassVar[str] = "test.AddRequest"
    a: int
    b: int


@dataclass(frozen=True, slots=True)
class AddReply(Message):
    TYPE_NAME: ClassVar[str] = "test.AddReply"
    total: int


@dataclass(frozen=True, slots=True)
class DriveGoal(Message):
    TYPE_NAME: ClassVar[str] = "test.DriveGoal"
    leg_key: str


@dataclass(frozen=True, slots=True)
class DriveProgress(Message):
    TYPE_NAME: ClassVar[str] = "test.DriveProgress"
    done_m: float


@dataclass(frozen=True, slots=True)
class DriveResult(Message):
    TYPE_NAME: ClassVar[str] = "test.DriveResult"
    tag_id: int


TEST_TYPES = (AddRequest, AddReply, DriveGoal, DriveProgress, DriveResult)


@dataclass
class TwoNodes:
    """A server bus and a client bus on one transport and clock, run by one executor."""

    clock: SimClock
    server: Bus
    client: Bus
    executor: Executor
