"""move-robot (thesis 6.4.1): sum the motor actions of a window into a drive command."""

from __future__ import annotations

import math

from auranav.bus import topics
from auranav.bus.bus import Bus, Publisher
from auranav.bus.messages import ActionKind, DriveCommand, MotorAction
from auranav.schemas.action_window import ActionWindow, BufferedAction, WindowSum
from auranav.schemas.drive_law import split_drive
from auranav.schemas.ids import SchemaId
from auranav.schemas.motor_schema import MotorSchema
from auranav.schemas.path_curvature import PathCurvature, path_curvature_topic
from auranav.schemas.status import Status


class MoveRobot(MotorSchema):
    """Turn the motor actions on ``/R/interconnection`` into ``/R/cmd_vel`` at its own rate.

    Each tick: the last action of each sender no older than ``window_s`` is summed (an
    interrupt stops the robot and latches until its sender sends a common action again or
    move-robot restarts; an empty window stops it too), scaled by move-robot's own feedback
    gain, and split into (v, omega) by the configured :class:`~auranav.schemas.config.DriveLaw`.
    The heading comes from "get pose", needed only when something drives the robot. On
    terminate it commands a stop.
    """

    schema_id = SchemaId.MOVE_ROBOT
    publishes_actions = False

    @property
    def period_s(self) -> float:
        """Command period from ``config.move_robot``."""
        return self.config.move_robot.period_s

    def setup(self, bus: Bus) -> None:
        """Subscribe to the motor actions, the pose and the curvature; publish ``/R/cmd_vel``.

        Parameters
        ----------
        bus : Bus
            The robot's bus.
        """
        self.window = ActionWindow(self.config.move_robot.window_s)
        bus.subscribe(topics.interconnection(self.robot), MotorAction, self._on_action)
        bus.subscribe(path_curvature_topic(self.robot), PathCurvature, self._on_curvature)
        self._pose = self.pose_source(bus)
        self._cmd: Publisher[DriveCommand] = bus.publisher(topics.cmd_vel(self.robot), DriveCommand)
        self._curvature: PathCurvature | None = None
        self.last_sum: WindowSum | None = None
        self.last_command: DriveCommand | None = None

    def _on_action(self, message: MotorAction) -> None:
        interrupt = message.kind is ActionKind.INTERRUPT
        action = BufferedAction(message.x_mps, message.y_mps, interrupt, message.stamp_s)
        self.window.add(message.sender, action)

    def _on_curvature(self, message: PathCurvature) -> None:
        self._curvature = message

    def _curvature_now(self, now_s: float) -> float:
        c = self._curvature
        if c is None or now_s - c.stamp_s > self.config.move_robot.window_s:
            return 0.0
        return c.curvature_per_m

    def initialise(self) -> None:
        """Forget earlier actions (latched interrupts included)."""
        self.window.clear()

    def _command(self, v_mps: float, omega_radps: float) -> None:
        command = DriveCommand(v_mps, omega_radps, self.now_s())
        self.last_command = command
        self._cmd.publish(command)

    def update(self) -> Status:
        """Publish one drive command from the window.

        Returns
        -------
        Status
            Always RUNNING (a stale pose becomes FAILURE in the base class).
        """
        now = self.now_s()
        total = self.window.compose(now)
        self.last_sum = total
        if total.interrupted_by:
            self.feedback_message = f"stopped by interrupt of {', '.join(total.interrupted_by)}"
            self._command(0.0, 0.0)
            return Status.RUNNING
        gain = self.gain
        sx, sy = total.x_mps * gain, total.y_mps * gain
        if math.hypot(sx, sy) == 0.0:
            self.feedback_message = "no motor action in the window" if total.empty else "zero sum"
            self._command(0.0, 0.0)
            return Status.RUNNING
        heading = self._pose.get().value.heading_rad
        v, omega = split_drive(
            sx, sy, heading, self.config.move_robot, curvature_per_m=self._curvature_now(now)
        )
        self.feedback_message = f"v {v:.3f} m/s, omega {omega:.3f} rad/s"
        self._command(v, omega)
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        """Command a stop.

        Parameters
        ----------
        new_status : Status
            How the run ended.
        """
        self._command(0.0, 0.0)
