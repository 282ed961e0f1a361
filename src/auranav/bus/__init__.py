"""Messages, topics, services, actions, clocks and transports (the message layer).

The public API, importable from here::

    from auranav.bus import Bus, Executor, SimClock, topics
    from auranav.bus import DriveCommand, MotorAction, ActionKind, ...

Modules: :mod:`~auranav.bus.messages` (message types), :mod:`~auranav.bus.registry` and
:mod:`~auranav.bus.codec` (wire names and JSON form), :mod:`~auranav.bus.topics` (names),
:mod:`~auranav.bus.clock` (time), :mod:`~auranav.bus.transport` (interface) and
:mod:`~auranav.bus.inprocess` (default transport), :mod:`~auranav.bus.bus` (the facade),
:mod:`~auranav.bus.services`, :mod:`~auranav.bus.actions`, :mod:`~auranav.bus.executor`.
"""

from auranav.bus import topics
from auranav.bus.actions import ActionClient, ActionServer, GoalHandle
from auranav.bus.bus import Bus, Latest, Publisher, Timer
from auranav.bus.clock import Clock, RealTimeClock, SimClock, WallClock, seconds_to_ns
from auranav.bus.codec import Codec
from auranav.bus.errors import (
    ActionStateError,
    BusError,
    DecodeError,
    EncodeError,
    NotDoneError,
    ServiceError,
    ServiceTimeout,
    StaleError,
    TopicNameError,
    TopicTypeError,
)
from auranav.bus.executor import Executor, Job, Tickable
from auranav.bus.future import Future
from auranav.bus.inprocess import InProcessTransport
from auranav.bus.messages import (
    BUS_MESSAGE_TYPES,
    ActionKind,
    DriveCommand,
    Empty,
    Feedback,
    FloorValues,
    GoalStatus,
    Message,
    MotorAction,
    Odometry,
    Pose2D,
    PoseFix,
    RfidReading,
    RingValues,
)
from auranav.bus.registry import MessageRegistry, bus_registry
from auranav.bus.services import ServiceClient, ServiceServer
from auranav.bus.transport import Subscription, Transport

__all__ = [
    "BUS_MESSAGE_TYPES",
    "ActionClient",
    "ActionKind",
    "ActionServer",
    "ActionStateError",
    "Bus",
    "BusError",
    "Clock",
    "Codec",
    "DecodeError",
    "DriveCommand",
    "Empty",
    "EncodeError",
    "Executor",
    "Feedback",
    "FloorValues",
    "Future",
    "GoalHandle",
    "GoalStatus",
    "InProcessTransport",
    "Job",
    "Latest",
    "Message",
    "MessageRegistry",
    "MotorAction",
    "NotDoneError",
    "Odometry",
    "Pose2D",
    "PoseFix",
    "Publisher",
    "RealTimeClock",
    "RfidReading",
    "RingValues",
    "ServiceClient",
    "ServiceError",
    "ServiceServer",
    "ServiceTimeout",
    "SimClock",
    "StaleError",
    "Subscription",
    "Tickable",
    "Timer",
    "TopicNameError",
    "TopicTypeError",
    "Transport",
    "WallClock",
    "bus_registry",
    "seconds_to_ns",
    "topics",
]
