"""The motor schema base: instantiate with a goal, tick to a motor action, deinstantiate.

The lifecycle follows py_trees: ``setup(bus)`` once (connect), ``initialise()`` whenever the
schema (re)starts with a goal, ``update()`` every tick (never blocks, returns a
:class:`~auranav.schemas.status.Status`), ``terminate(new_status)`` when it ends, is cancelled or
pre-empted. The base class owns :meth:`MotorSchema.tick`: it calls ``update()``, turns faults
(stale input, service errors, :class:`SchemaFault`) into FAILURE with the reason, scales the
output by the feedback gain and publishes it on ``/R/interconnection``. An action equal to the
one last sent is sent again only once that one is half of move-robot's window old (it still
counts until it is a whole window old, and move-robot sums the latest action of each sender, so
the sum is the same; a schema that ticks every 10 ms while its input changes every 20 ms, or
one held at gain 0, sends half the messages). The last action held back this way is sent, with
its own stamp, as soon as the schema stops acting (a tick without output, its end, a cancel),
so move-robot's window lets it expire exactly when it would have. A message that has not
arrived yet since the start (none at all, or only one older than the start) is tolerated for
its topic's maximum age after the start (the schema runs without output meanwhile); after that,
and for any message that went stale, it is a fault.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from typing import ClassVar

from auranav.bus import topics
from auranav.bus.bus import Bus, Publisher
from auranav.bus.clock import Clock
from auranav.bus.errors import BusError
from auranav.bus.messages import ActionKind, Empty, Message, MotorAction
from auranav.errors import InputError
from auranav.schemas.config import SchemaConfig
from auranav.schemas.errors import SchemaFault, StaleInput
from auranav.schemas.get_pose import GetPose
from auranav.schemas.ids import SchemaId
from auranav.schemas.perception import FeedbackGain
from auranav.schemas.status import Status


class MotorSchema(ABC):
    """Base of the five motor schemas.

    Subclasses set ``schema_id`` and ``goal_type``, write ``update()`` and only the hooks they
    need. After ``update()`` the base publishes ``self.output`` (world-frame (x, y) in m/s, or
    None for no action) with ``self.output_kind``; a COMMON output is multiplied by the gain
    that ``/R/feedback`` sets on this schema, an INTERRUPT is sent as it is.

    Parameters
    ----------
    robot : str
        Robot name (topic prefix).
    config : SchemaConfig
        All schema settings of the robot.
    """

    schema_id: ClassVar[SchemaId]
    goal_type: ClassVar[type[Message]] = Empty
    publishes_actions: ClassVar[bool] = True

    def __init__(self, robot: str, config: SchemaConfig) -> None:
        self.robot = topics.validate_segment(robot, what="robot name")
        self._name: str = self.schema_id.value
        self.config = config
        self.status = Status.INVALID
        self.goal: Message | None = None
        self.output: tuple[float, float] | None = None
        self.output_kind = ActionKind.COMMON
        self.feedback_message = ""
        """Progress for humans (sent to the action client as feedback)."""
        self.failure_reason = ""
        """Why the schema failed (the action's abort text)."""
        self.result: Message | None = None
        """What a successful run reports to its action client (None: nothing to say)."""
        self.ticks = 0
        self._started_s = 0.0
        self._bus: Bus | None = None
        self._clock: Clock | None = None
        self._actions: Publisher[MotorAction] | None = None
        self._sent: tuple[float, float, ActionKind] | None = None
        """The action last sent (after the gain) since the start, None before the first."""
        self._sent_s = -math.inf
        self._held: tuple[float, float, ActionKind, float] | None = None
        """An unchanged action not sent (x, y, kind, stamp), sent when the schema stops acting."""
        self._resend_s = 0.5 * config.move_robot.window_s
        """Age at which an unchanged action is sent again: half of move-robot's window."""
        self._gain = FeedbackGain(robot, self.name)
        self.shared_pose: GetPose | None = None
        """A "get pose" shared by the robot's schemas (set before :meth:`attach`), else None."""

    # --- identity and time ------------------------------------------------------------------

    @property
    def name(self) -> str:
        """Sender name on the bus (the value of ``schema_id``)."""
        return self._name

    @property
    @abstractmethod
    def period_s(self) -> float:
        """Tick period, in seconds (from the configuration)."""

    @property
    def bus(self) -> Bus:
        """The bus this schema is attached to."""
        if self._bus is None:
            raise RuntimeError(f"{self.name} is not attached to a bus (call attach(bus) first)")
        return self._bus

    def now_s(self) -> float:
        """Return the bus clock's time, in seconds.

        Returns
        -------
        float
        """
        clock = self._clock
        if clock is None:
            return self.bus.clock.now_s()  # raises: not attached
        return clock.now_s()

    @property
    def gain(self) -> float:
        """Product of the feedback factors addressed to this schema (1 if none)."""
        return self._gain.gain

    # --- what the controller calls ------------------------------------------------------------

    def attach(self, bus: Bus) -> None:
        """Connect to the bus: interconnection publisher, feedback, then ``setup(bus)``.

        Parameters
        ----------
        bus : Bus
            The robot's bus.
        """
        if self._bus is not None:
            raise RuntimeError(f"{self.name} is already attached to a bus")
        self._bus = bus
        self._clock = bus.clock
        if self.publishes_actions:
            self._actions = bus.publisher(topics.interconnection(self.robot), MotorAction)
        self._gain.setup(bus)
        self.setup(bus)

    def pose_source(self, bus: Bus) -> GetPose:
        """Return the "get pose" perceptual schema, set up on ``bus``: the shared one if set.

        Parameters
        ----------
        bus : Bus
            The robot's bus.

        Returns
        -------
        GetPose
        """
        pose = self.shared_pose
        if pose is None:
            pose = GetPose(self.robot, self.config.perception)
        elif pose.config != self.config.perception:
            raise ValueError(f"{self.name}: the shared get pose has another perception config")
        pose.setup(bus)
        return pose

    def start(self, goal: Message | None = None) -> None:
        """Instantiate with ``goal`` (pre-empting a running instance) and run ``initialise()``.

        Parameters
        ----------
        goal : Message or None
            The goal; must be a ``goal_type`` (None means an empty goal).
        """
        goal = Empty() if goal is None and self.goal_type is Empty else goal
        if not isinstance(goal, self.goal_type):
            raise InputError(
                f"{self.name} takes a {self.goal_type.__name__} goal, got {type(goal).__name__}"
            )
        self.check_goal(goal)
        self.stop()
        self.goal = goal
        self.output = None
        self.output_kind = ActionKind.COMMON
        self.feedback_message = ""
        self.failure_reason = ""
        self.result = None
        self.ticks = 0
        self._started_s = self.now_s()
        self._sent = None
        self._held = None
        self.status = Status.RUNNING
        self.initialise()

    def tick(self) -> Status:
        """Run one update and publish its motor action; return the status.

        Returns
        -------
        Status
            RUNNING, or the outcome (SUCCESS/FAILURE) on the tick that ends the run; INVALID
            if not instantiated.
        """
        if self.status is not Status.RUNNING:
            return self.status
        self.output = None
        self.output_kind = ActionKind.COMMON
        self.ticks += 1
        try:
            status = self.update()
        except StaleInput as exc:
            running_s = self.now_s() - self._started_s
            if exc.age_s > running_s and running_s <= exc.max_age_s:
                # just started: the first message since the start (none yet, or only one older
                # than this run, e.g. from before a lost link) may still be on its way
                self.output = None
                self.feedback_message = f"waiting for the first message on {exc.topic}"
                status = Status.RUNNING
            else:
                status = self.fail(str(exc))
        except (BusError, SchemaFault, InputError) as exc:
            status = self.fail(str(exc))
        self._publish()
        if status is not Status.RUNNING:
            self._send_held()
            self.status = status
            self.terminate(status)
        return status

    def stop(self) -> None:
        """Deinstantiate (cancel or pre-empt): ``terminate(INVALID)`` if running."""
        if self.status is Status.RUNNING:
            self._send_held()
            self.status = Status.INVALID
            self.terminate(Status.INVALID)

    def fail(self, reason: str) -> Status:
        """Record why the schema fails and return FAILURE: ``return self.fail(reason)``.

        Parameters
        ----------
        reason : str
            What went wrong.

        Returns
        -------
        Status
            ``Status.FAILURE``.
        """
        self.failure_reason = reason
        self.feedback_message = reason
        return Status.FAILURE

    def _publish(self) -> None:
        if self.output is None or self._actions is None:
            self._send_held()
            return
        x, y = self.output
        kind = self.output_kind
        if kind is ActionKind.COMMON:
            gain = self._gain.gain
            x, y = x * gain, y * gain
        now = self.now_s()
        sent = (x, y, kind)
        if sent == self._sent and now - self._sent_s < self._resend_s - 1e-9:
            self._held = (x, y, kind, now)  # move-robot still counts the last one: the same
            return
        self._sent = sent
        self._sent_s = now
        self._held = None
        self._actions.publish(MotorAction(self._name, x, y, kind, now))

    def _send_held(self) -> None:
        held = self._held
        if held is not None and self._actions is not None:
            self._held = None
            self._actions.publish(MotorAction(self._name, *held))

    # --- hooks ----------------------------------------------------------------------------------

    def check_goal(self, goal: Message) -> None:  # noqa: B027 - optional hook
        """Raise :class:`InputError` if ``goal`` cannot be pursued (before any state changes).

        Parameters
        ----------
        goal : Message
            The goal offered.
        """

    def setup(self, bus: Bus) -> None:  # noqa: B027 - optional hook
        """Connect perceptual schemas and publishers; runs once, before the first tick.

        Parameters
        ----------
        bus : Bus
            The robot's bus.
        """

    def initialise(self) -> None:  # noqa: B027 - optional hook
        """Reset per-run state; runs whenever the schema (re)starts."""

    @abstractmethod
    def update(self) -> Status:
        """Compute ``self.output``; runs every tick, never blocks.

        Returns
        -------
        Status
            RUNNING to continue, SUCCESS or FAILURE to end.
        """

    def terminate(self, new_status: Status) -> None:  # noqa: B027 - optional hook
        """Stop contributing; runs when done, cancelled or pre-empted.

        Parameters
        ----------
        new_status : Status
            SUCCESS, FAILURE, or INVALID (cancelled / pre-empted).
        """
