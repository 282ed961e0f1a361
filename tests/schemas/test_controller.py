"""The schema controller of one robot on the in-process bus: actions and a whole synthetic run."""

import math

import numpy as np
import pytest
from schema_rig import TAG_POSITIONS_M

from auranav.amiro.ring_sensor import ring_ticks_at
from auranav.bus import topics
from auranav.bus.executor import Executor
from auranav.bus.messages import (
    DriveCommand,
    Empty,
    FloorValues,
    GoalStatus,
    Odometry,
    Pose2D,
    PoseFix,
    RfidReading,
    RingValues,
)
from auranav.schemas.config import SchemaConfig
from auranav.schemas.controller import SchemaController
from auranav.schemas.ids import SchemaId
from auranav.schemas.messages import LegGoal, SchemaFeedback, SchemaResult
from auranav.schemas.status import Status
from auranav.services.beacon_messages import Waypoint

ROBOT = "amiro1"
RING_YAW_DEG = (157.5, 112.5, 67.5, 22.5, -22.5, -67.5, -112.5, -157.5)


def client(rig, schema_id, goal_type=Empty):
    return rig.bus.action_client(
        topics.call(ROBOT, schema_id), goal_type, SchemaFeedback, SchemaResult
    )


@pytest.fixture
def controller(rig, world):
    c = SchemaController(ROBOT, SchemaConfig.preset("default"), world)
    c.attach(rig.bus)
    return c


def test_action_lifecycle_cancel_and_preempting_regoal(rig, controller):
    stay = client(rig, SchemaId.STAY_ON_PATH, LegGoal)
    feedback = []
    first = stay.send_goal(LegGoal(1, 4, None), on_feedback=feedback.append)
    rig.pose(0.1, 0.2, 0.0)
    schema = controller[SchemaId.STAY_ON_PATH]
    assert first.status is GoalStatus.ACTIVE and schema.status is Status.RUNNING
    assert controller.tick(SchemaId.STAY_ON_PATH) is Status.RUNNING
    rig.spin()
    assert feedback and feedback[-1].text == "on leg leave-1-2"
    # a new goal preempts the running one; the schema restarts on the new leg
    second = stay.send_goal(LegGoal(1, 4, 2))
    rig.spin()
    assert first.status is GoalStatus.PREEMPTED and second.status is GoalStatus.ACTIVE
    assert schema.goal == LegGoal(1, 4, 2) and schema.status is Status.RUNNING
    controller.tick(SchemaId.STAY_ON_PATH)
    rig.spin()
    assert schema.feedback_message == "on leg transit-2-3"
    second.cancel()
    rig.spin()
    assert second.status is GoalStatus.CANCELED and schema.status is Status.INVALID
    assert controller.tick(SchemaId.STAY_ON_PATH) is Status.INVALID  # idle: nothing happens
    # a failure comes back as ABORTED with the reason
    third = stay.send_goal(LegGoal(1, 4, None))
    rig.spin()
    rig.pose(0.1, 0.3, 0.0)
    controller.tick(SchemaId.STAY_ON_PATH)
    rig.spin()
    assert third.status is GoalStatus.ABORTED
    assert "left the tolerance band" in third.text
    assert third.result.success is False and "left the tolerance band" in third.result.reason


def test_wrong_goal_type_is_refused(rig, controller):
    bad = client(rig, SchemaId.MOVE_TO_TARGET, Empty).send_goal(Empty())
    rig.spin()
    assert bad.status is GoalStatus.ABORTED and "takes LegGoal" in bad.text


class SyntheticRobot:
    """A unicycle that obeys /R/cmd_vel and publishes odometry, fixes, ring, floor and RFID."""

    def __init__(self, rig, x, y, theta, obstacle=None, obstacle_until_s=0.0):
        self.rig = rig
        self.x, self.y, self.theta = x, y, theta
        self.cmd = DriveCommand(0.0, 0.0, 0.0)
        self.obstacle = obstacle
        self.obstacle_until_s = obstacle_until_s
        self.log = []
        bus = rig.bus
        bus.subscribe(topics.cmd_vel(ROBOT), DriveCommand, self._on_cmd)
        self.pub = {
            "odom": bus.publisher(topics.odom(ROBOT), Odometry),
            "pose": bus.publisher(topics.pose(ROBOT), PoseFix),
            "ring": bus.publisher(topics.proximity_ring(ROBOT), RingValues),
            "floor": bus.publisher(topics.proximity_floor(ROBOT), FloorValues),
            "rfid": bus.publisher(topics.rfid_tag_list(ROBOT), RfidReading),
        }
        self.steps = 0

    def _on_cmd(self, cmd):
        self.cmd = cmd

    def ring(self, now):
        ticks = [0] * 8
        if self.obstacle is None or now >= self.obstacle_until_s:
            return ticks
        dx, dy = self.obstacle[0] - self.x, self.obstacle[1] - self.y
        gap = math.hypot(dx, dy) - 0.099  # surface to surface of two AMiRos
        bearing = math.atan2(dy, dx) - self.theta
        for i, yaw in enumerate(RING_YAW_DEG):
            a = (bearing - math.radians(yaw) + math.pi) % (2 * math.pi) - math.pi
            if abs(1.2365 * a) < math.pi / 2 and gap > 0.001:
                ticks[i] = int(min(65535, ring_ticks_at(gap) * math.cos(1.2365 * a)))
        return ticks

    def step(self):
        dt = 0.01
        now = self.rig.clock.now_s()
        v, w = self.cmd.v_mps, self.cmd.omega_radps
        self.x += v * math.cos(self.theta) * dt
        self.y += v * math.sin(self.theta) * dt
        self.theta += w * dt
        self.log.append((now, self.x, self.y, v))
        self.pub["odom"].publish(Odometry(Pose2D(self.x, self.y, self.theta), v, w, now))
        if self.steps % 7 == 0:  # about 15 Hz
            self.pub["pose"].publish(PoseFix(Pose2D(self.x, self.y, self.theta), now))
        self.pub["ring"].publish(RingValues(tuple(self.ring(now)), now))
        wheels_x = self.x + 0.0285 * math.cos(self.theta)
        wheels_y = self.y + 0.0285 * math.sin(self.theta)
        on_bar = abs(wheels_x - 0.5) < 0.075 and abs(wheels_y - 0.04) < 0.01
        floor = (35000, 5000, 5000, 35000) if on_bar else (35000, 35000, 35000, 35000)
        self.pub["floor"].publish(FloorValues(floor, now))
        near = [
            t
            for t, (tx, ty) in TAG_POSITIONS_M.items()
            if math.hypot(tx - self.x, ty - self.y) <= 0.10
        ]
        self.pub["rfid"].publish(RfidReading(tuple(sorted(near)), now))
        self.steps += 1


def test_whole_controller_drives_a_route_with_a_queue_stop(rig, controller):
    robot = SyntheticRobot(rig, 0.05, 0.2, 0.0, obstacle=(0.33, 0.2), obstacle_until_s=4.0)
    executor = Executor(rig.bus)
    executor.add(robot.step, rate_hz=100, name="synthetic robot")
    controller.add_to(executor)
    move_robot = client(rig, SchemaId.MOVE_ROBOT).send_goal(Empty())
    waiting = client(rig, SchemaId.WAIT_FOR_OBSTACLE).send_goal(Empty())
    mtt = client(rig, SchemaId.MOVE_TO_TARGET, LegGoal)
    sop = client(rig, SchemaId.STAY_ON_PATH, LegGoal)
    events = []
    last = None
    handle = None
    while True:  # a tiny plan sequencer: re-goal both path schemas at every waypoint
        goal = LegGoal(1, 4, last)
        handle = mtt.send_goal(goal)
        band = sop.send_goal(goal)
        assert executor.run_until_done(handle.done, timeout_s=30.0), robot.log[-1]
        assert handle.status is GoalStatus.SUCCEEDED, handle.text
        assert band.status is GoalStatus.ACTIVE, band.text  # never left its band
        events.append((handle.result.event, handle.result.tag_id, rig.clock.now_s()))
        if handle.result.event is Waypoint.STOP:
            break
        last = handle.result.tag_id
    band.cancel()
    executor.run_for(0.2)
    assert [e[:2] for e in events] == [
        (Waypoint.ASCEND, 2),
        (Waypoint.DESCEND, 3),
        (Waypoint.STOP, 4),
    ]
    log = np.array(robot.log)
    # queued behind the obstacle: stood still at about 0.10 m surface gap until it went away
    held = log[(log[:, 0] > 3.0) & (log[:, 0] < 3.9)]
    assert np.all(np.abs(held[:, 3]) < 1e-9)
    gap = 0.33 - held[0, 1] - 0.099
    assert 0.08 < gap < 0.105
    assert events[0][2] > 4.0  # only moved on after the release
    # on the line while driving the straight part, and stopped on the station's crossbar
    straight = log[(log[:, 1] > 0.1) & (log[:, 1] < 0.42)]
    assert np.max(np.abs(straight[:, 2] - 0.2)) < 0.012
    assert abs(robot.x - 0.5) < 0.01
    assert abs(robot.y - 0.0285 - 0.04) < 0.012  # the wheel floor sensors over the bar
    # at the goal with no path schema left: move-robot keeps running and commands a stop
    assert move_robot.status is GoalStatus.ACTIVE
    assert (robot.cmd.v_mps, robot.cmd.omega_radps) == (0.0, 0.0)
    assert waiting.status is GoalStatus.ACTIVE
