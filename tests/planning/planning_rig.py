"""Scripted schema action servers on the in-process bus with a SimClock (no simulator).

The small world: stations A (tag 1) and B (tag 4); A's gateway 2, line tag 6 on the loop,
B's descent fork 3. Route A -> B: LEAVE 1->2, TRANSIT 2->6, TRANSIT 6->3, DESCEND 3->4; routes
from the loop tags exist for re-plans. The real beacon answers what a tag means, so the scripted
move-to-target reports exactly what the real one would.
"""

from __future__ import annotations

import numpy as np

from auranav.bus import topics
from auranav.bus.bus import Bus
from auranav.bus.clock import SimClock
from auranav.bus.executor import Executor
from auranav.bus.messages import Empty, Feedback, Pose2D, PoseFix
from auranav.planning.config import PlanningConfig
from auranav.planning.path_sequencer import PathSequencer
from auranav.planning.plan_sequencer import PlanSequencer
from auranav.schemas.ids import SchemaId
from auranav.schemas.messages import LegGoal, SchemaFeedback, SchemaResult
from auranav.services.beacon import Beacon
from auranav.services.topology import SimpleLeg, TableTopology, TagInfo, TagRole
from auranav.world.leg_kind import LegKind

ROBOT = "amiro1"

TAGS = [
    TagInfo(1, TagRole.STATION, "Station A"),
    TagInfo(2, TagRole.FORK, "Station A"),
    TagInfo(3, TagRole.FORK, "Station B"),
    TagInfo(4, TagRole.STATION, "Station B"),
    TagInfo(6, TagRole.LINE, ""),
]
LEAVE_A = SimpleLeg(LegKind.LEAVE, 1, 2, "leave-1-2")
T_2_6 = SimpleLeg(LegKind.TRANSIT, 2, 6, "transit-2-6")
T_6_3 = SimpleLeg(LegKind.TRANSIT, 6, 3, "transit-6-3")
DESC_B = SimpleLeg(LegKind.DESCEND, 3, 4, "descend-3-4")
ROUTES = {
    (1, 4): [LEAVE_A, T_2_6, T_6_3, DESC_B],
    (2, 4): [T_2_6, T_6_3, DESC_B],
    (6, 4): [T_6_3, DESC_B],
    (3, 4): [DESC_B],
    (4, 1): [
        SimpleLeg(LegKind.LEAVE, 4, 5, "leave-4-5"),
        SimpleLeg(LegKind.TRANSIT, 5, 2, "transit-5-2"),
        SimpleLeg(LegKind.DESCEND, 2, 1, "descend-2-1"),
    ],
}
TAGS.append(TagInfo(5, TagRole.FORK, "Station B"))


def make_topology() -> TableTopology:
    return TableTopology(TAGS, ROUTES)


class ScriptedSchemas:
    """Action servers of the five motor schemas that do what the test says."""

    def __init__(self, bus: Bus, robot: str, beacon: Beacon) -> None:
        self.bus = bus
        self.beacon = beacon
        self.log: list[tuple[str, SchemaId]] = []
        self.goals: dict[SchemaId, list] = {s: [] for s in SchemaId}
        self.servers = {}
        for schema_id in SchemaId:
            goal_type = (
                LegGoal if schema_id in (SchemaId.MOVE_TO_TARGET, SchemaId.STAY_ON_PATH) else Empty
            )
            self.servers[schema_id] = bus.action_server(
                topics.call(robot, schema_id),
                goal_type,
                SchemaFeedback,
                SchemaResult,
                on_goal=lambda goal, s=schema_id: self._goal(s, goal),
                on_cancel=lambda status, s=schema_id: self.log.append((status.value, s)),
            )

    def _goal(self, schema_id: SchemaId, goal) -> None:
        self.log.append(("goal", schema_id))
        self.goals[schema_id].append(goal)

    @property
    def active(self) -> frozenset[SchemaId]:
        return frozenset(s for s, server in self.servers.items() if server.active)

    def reach(self, tag: int) -> bool:
        """move-to-target reads ``tag``: succeed if the beacon says a waypoint is reached."""
        server = self.servers[SchemaId.MOVE_TO_TARGET]
        goal = server.goal
        assert goal is not None, "move-to-target is not instantiated"
        answer = self.beacon.waypoint(goal.initial_tag, goal.target_tag, goal.last_tag, tag)
        if answer.reached:
            server.succeed(
                SchemaResult("move_to_target", True, "", answer.event, tag, answer.next_leg_key)
            )
        self.bus.spin_once()
        return answer.reached

    def abort(self, schema_id: SchemaId, reason: str) -> None:
        self.servers[schema_id].abort(reason, SchemaResult(schema_id.value, False, reason))
        self.bus.spin_once()


class Rig:
    def __init__(self, config: PlanningConfig | None = None, *, traffic: bool = False) -> None:
        self.clock = SimClock()
        self.bus = Bus(clock=self.clock, node="robot")
        self.executor = Executor(self.bus)
        self.topology = make_topology()
        self.beacon = Beacon(self.topology)
        self.schemas = ScriptedSchemas(self.bus, ROBOT, self.beacon)
        self.paths = PathSequencer(self.topology)
        self.config = config or PlanningConfig()
        self.sequencer = PlanSequencer(
            ROBOT, self.paths, self.config, np.random.default_rng(7), traffic=traffic
        )
        self.sequencer.attach(self.bus)
        self.sequencer.add_to(self.executor)
        self.position = [0.0, 0.0]
        self._fix = self.bus.publisher(topics.pose(ROBOT), PoseFix)
        self._feedback = self.bus.publisher(topics.feedback(ROBOT), Feedback)
        self.executor.add(self._publish_pose, 15.0, name="pose")

    def _publish_pose(self) -> None:
        x, y = self.position
        self._fix.publish(PoseFix(Pose2D(x, y, 0.0), self.clock.now_s()))

    def drive(self, dx_m: float) -> None:
        self.position[0] += dx_m

    def queue_hold(self, held: bool) -> None:
        """wait-for-obstacle's factor, as the real schema sends it."""
        self._feedback.publish(
            Feedback("wait_for_obstacle", None, 0.0 if held else 1.0, self.clock.now_s())
        )
        self.bus.spin_once()

    def run(self, seconds: float) -> None:
        self.executor.run_for(seconds)
