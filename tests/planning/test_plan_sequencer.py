"""The plan sequencer against scripted schema action servers on the in-process bus."""

from __future__ import annotations

from planning_rig import ROBOT, Rig

from auranav.bus import topics
from auranav.bus.messages import MotorAction
from auranav.planning.aal_plan import AalPlan
from auranav.planning.config import PlanningConfig
from auranav.planning.messages import PlanState, plan_state_topic
from auranav.schemas.ids import SchemaId
from auranav.schemas.messages import LegGoal

M, W, A, T, P = (
    SchemaId.MOVE_ROBOT,
    SchemaId.WAIT_FOR_OBSTACLE,
    SchemaId.AVOID_OBSTACLE,
    SchemaId.MOVE_TO_TARGET,
    SchemaId.STAY_ON_PATH,
)


def start(rig: Rig, start_tag: int = 1, target_tag: int = 4) -> list:
    outcomes: list = []
    rig.sequencer.start(rig.paths.plan(start_tag, target_tag), outcomes.append)
    rig.run(0.2)
    return outcomes


def test_state_sequence_and_schema_groups_of_an_order():
    rig = Rig()
    states: list[PlanState] = []
    rig.bus.subscribe(plan_state_topic(ROBOT), PlanState, states.append)
    outcomes = start(rig)
    seq = rig.sequencer
    assert seq.state == "navigate_to_gateway"
    assert rig.schemas.active == {T, P, W, M}
    assert rig.schemas.goals[T][-1] == LegGoal(1, 4, None)
    assert rig.schemas.reach(1) is False  # the start tag is no waypoint
    assert rig.schemas.reach(2)  # gateway: ascend
    rig.run(0.2)
    assert seq.state == "navigate_to_descent"
    assert rig.schemas.active == {T, P, A, M}
    assert rig.schemas.goals[T][-1] == LegGoal(1, 4, 2)
    assert rig.schemas.goals[P][-1] == LegGoal(1, 4, 2)
    # wait-for-obstacle cancelled, avoid-obstacle called, move-to-target (which ended at the
    # waypoint) called again and stay-on-path re-goaled; move-robot left running
    assert seq.schemas.calls[-4:] == [
        ("cancel", W),
        ("call", A),
        ("call", T),
        ("regoal", P),
    ]
    assert rig.schemas.reach(6)  # an exit on the loop: re-enter navigate_to_descent
    rig.run(0.2)
    assert seq.state == "navigate_to_descent"
    assert rig.schemas.goals[T][-1] == LegGoal(1, 4, 6)
    assert seq.schemas.calls[-2:] == [("call", T), ("regoal", P)]  # nothing else changes
    assert rig.schemas.reach(3)  # the descent fork
    rig.run(0.2)
    assert seq.state == "navigate_to_goal"
    assert rig.schemas.active == {T, P, W, M}
    assert rig.schemas.reach(4)  # station tag + crossbar
    rig.run(0.2)
    assert seq.state == "done"
    assert rig.schemas.active == frozenset()  # everything deinstantiated
    assert seq.history == [
        "navigate_to_gateway",
        "navigate_to_descent",
        "navigate_to_descent",
        "navigate_to_goal",
        "done",
    ]
    assert len(outcomes) == 1 and outcomes[0].success and outcomes[0].last_tag == 4
    # the state is observable on /amiro1/plan_state, with the leg driven
    seen = [s.state for s in states]
    assert seen[0] == "navigate_to_gateway" and seen[-1] == "done"
    goal_state = next(s for s in states if s.state == "navigate_to_goal")
    assert (goal_state.leg_kind, goal_state.start_tag, goal_state.end_tag) == ("DESCEND", 3, 4)
    assert goal_state.leg_index == 3 and goal_state.leg_count == 4


def test_schema_failure_goes_to_error_then_replans_from_the_last_waypoint():
    rig = Rig()
    outcomes = start(rig)
    rig.schemas.reach(2)
    rig.run(0.2)
    rig.schemas.reach(6)
    rig.run(0.2)
    rig.schemas.abort(P, "left the tolerance band at (1.000, 2.000)")
    assert rig.sequencer.state == "error"
    assert rig.schemas.active == frozenset()  # the error state stops everything
    rig.run(0.2)
    # re-planned from tag 6: a new route 6 -> 4, driven from its first (transit) leg
    assert rig.sequencer.state == "navigate_to_descent"
    assert rig.sequencer.plan.start_tag == 6
    assert rig.schemas.goals[T][-1] == LegGoal(6, 4, None)
    assert rig.schemas.active == {T, P, A, M}
    # a second failure exhausts the budget (1 re-plan): failed, with the reason
    rig.schemas.abort(T, "beacon: no answer in 0.5 s")
    rig.run(0.2)
    assert rig.sequencer.state == "failed"
    assert rig.sequencer.history == [
        "navigate_to_gateway",
        "navigate_to_descent",
        "navigate_to_descent",
        "error",
        "navigate_to_descent",
        "error",
        "failed",
    ]
    (outcome,) = outcomes
    assert not outcome.success
    assert outcome.reason == "move_to_target aborted: beacon: no answer in 0.5 s (after 1 re-plan)"
    assert rig.schemas.active == frozenset()


def test_stall_gets_an_escape_first_then_error_and_gives_up():
    rig = Rig(PlanningConfig(stall_window_s=2.0, escape_s=1.0, replan_budget=0))
    noise: list[MotorAction] = []
    rig.bus.subscribe(topics.interconnection(ROBOT), MotorAction, noise.append)
    outcomes = start(rig)
    rig.run(1.0)
    assert rig.sequencer.state == "navigate_to_gateway" and not noise
    rig.run(1.5)  # 2 s without moving: the schema level reacts first
    assert rig.sequencer.escape.count == 1
    assert noise and {m.sender for m in noise} == {"escape"}
    assert rig.sequencer.state == "navigate_to_gateway"
    rig.run(2.5)  # still stuck after the escape: error, no re-plan budget, failed
    assert rig.sequencer.state == "failed"
    (outcome,) = outcomes
    assert outcome.reason.startswith("stalled in navigate_to_gateway: moved less than 0.02 m")
    assert "escape did not help" in outcome.reason


def test_waiting_in_a_queue_is_not_a_stall():
    rig = Rig(PlanningConfig(stall_window_s=2.0))
    start(rig)
    rig.queue_hold(True)
    rig.run(10.0)
    assert rig.sequencer.state == "navigate_to_gateway"
    assert rig.sequencer.escape.count == 0
    assert rig.sequencer.plan_state().hold == "queue"
    rig.queue_hold(False)
    for _ in range(10):  # moving on: progress
        rig.drive(0.01)
        rig.run(0.5)
    assert rig.sequencer.escape.count == 0
    rig.run(2.5)  # stopped without a reason: that is a stall
    assert rig.sequencer.escape.count == 1


def test_plan_starting_on_the_loop_begins_in_navigate_to_descent():
    rig = Rig()
    start(rig, 6, 4)
    assert rig.sequencer.state == "navigate_to_descent"
    assert rig.schemas.active == {T, P, A, M}


def test_abort_stops_everything_and_reports():
    rig = Rig()
    outcomes = start(rig)
    rig.sequencer.abort("time limit of 5 s exceeded")
    assert rig.sequencer.state == "failed"
    rig.run(0.1)
    assert rig.schemas.active == frozenset()
    assert outcomes[0].reason == "time limit of 5 s exceeded"


def test_machine_declaration_is_checked():
    assert {s.id for s in AalPlan.states} == {
        "idle",
        "navigate_to_gateway",
        "navigate_to_descent",
        "navigate_to_goal",
        "error",
        "done",
        "failed",
    }
    # the error state is reachable from every non-final state except itself
    for state in AalPlan.states:
        targets = {t.target.id for t in state.transitions}
        if state.final or state.id == "error":
            continue
        assert "error" in targets, state.id


def test_traffic_holds_stop_the_robot_and_are_no_stall():
    from auranav.bus.messages import Feedback
    from auranav.planning.messages import (
        TRAFFIC_PERMIT,
        PermitAnswer,
        PermitKind,
        PermitRequest,
    )

    rig = Rig(PlanningConfig(stall_window_s=2.0), traffic=True)
    asked: list[PermitRequest] = []
    grant = {PermitKind.MERGE: False, PermitKind.ENTER_SPUR: False}

    def answer(request: PermitRequest) -> PermitAnswer:
        asked.append(request)
        if request.kind in grant and not grant[request.kind]:
            return PermitAnswer(False, f"{request.kind.value} held by the test")
        return PermitAnswer(True)

    rig.bus.serve(TRAFFIC_PERMIT, PermitRequest, PermitAnswer, answer)
    holds: list[Feedback] = []
    rig.bus.subscribe(
        topics.feedback(ROBOT),
        Feedback,
        lambda m: holds.append(m) if m.sender == "traffic" else None,
    )
    start(rig)
    rig.run(5.0)
    seq = rig.sequencer
    assert seq.state == "navigate_to_gateway" and seq.hold == "merge held by the test"
    assert [h.factor for h in holds] == [0.0]  # everyone on the robot inhibited
    assert seq.escape.count == 0  # held on purpose: no stall
    assert {(r.kind, r.tag_id) for r in asked} == {(PermitKind.MERGE, 2)}
    grant[PermitKind.MERGE] = True
    rig.run(0.2)
    assert seq.hold == "" and [h.factor for h in holds] == [0.0, 1.0]
    rig.schemas.reach(2)
    rig.run(0.2)
    assert (PermitKind.RELEASE, 2) in {(r.kind, r.tag_id) for r in asked}
    rig.schemas.reach(6)
    rig.schemas.reach(3)  # the descent fork: the side track needs a permit
    rig.run(3.0)
    assert seq.state == "navigate_to_descent" and seq.hold == "enter_spur held by the test"
    assert seq.escape.count == 0
    grant[PermitKind.ENTER_SPUR] = True
    rig.run(0.2)
    assert seq.state == "navigate_to_goal" and seq.hold == ""
    assert rig.schemas.goals[T][-1] == LegGoal(1, 4, 3)
    rig.schemas.reach(4)
    rig.run(0.1)
    assert seq.state == "done"


def test_no_traffic_manager_means_a_hold_with_the_reason_until_the_time_limit():
    rig = Rig(PlanningConfig(traffic_timeout_s=0.2), traffic=True)
    start(rig)
    rig.run(1.0)
    assert rig.sequencer.hold.startswith("no answer from the traffic manager")
    assert rig.sequencer.state == "navigate_to_gateway"
