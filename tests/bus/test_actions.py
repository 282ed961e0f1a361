from __future__ import annotations

import pytest
from bus_testing import DriveGoal, DriveProgress, DriveResult, TwoNodes

from auranav.bus import topics
from auranav.bus.actions import ActionClient, ActionServer
from auranav.bus.errors import ActionStateError, TopicTypeError
from auranav.bus.messages import Empty, GoalStatus

ACTION = topics.call("amiro1", "move_to_target")


class Schema:
    """A scripted action implementation: records its lifecycle."""

    def __init__(self) -> None:
        self.events: list[str] = []
        self.server: ActionServer[DriveGoal, DriveProgress, DriveResult] | None = None

    def on_goal(self, goal: DriveGoal) -> None:
        self.events.append(f"goal {goal.leg_key}")

    def on_cancel(self, status: GoalStatus) -> None:
        assert self.server is not None and self.server.goal is not None
        self.events.append(f"{status.name.lower()} {self.server.goal.leg_key}")


def _setup(
    nodes: TwoNodes,
) -> tuple[
    Schema,
    ActionServer[DriveGoal, DriveProgress, DriveResult],
    ActionClient[DriveGoal, DriveProgress, DriveResult],
]:
    schema = Schema()
    server = nodes.server.action_server(
        ACTION,
        DriveGoal,
        DriveProgress,
        DriveResult,
        on_goal=schema.on_goal,
        on_cancel=schema.on_cancel,
    )
    schema.server = server
    client = nodes.client.action_client(ACTION, DriveGoal, DriveProgress, DriveResult)
    return schema, server, client


def test_feedback_then_success(nodes: TwoNodes) -> None:
    schema, server, client = _setup(nodes)
    received: list[float] = []
    handle = client.send_goal(DriveGoal("leg_a"), on_feedback=lambda f: received.append(f.done_m))
    assert handle.status is GoalStatus.PENDING
    nodes.executor.run_until(0.01)
    assert handle.status is GoalStatus.ACTIVE
    assert server.active and server.goal == DriveGoal("leg_a")
    for step in range(3):
        server.publish_feedback(DriveProgress(0.5 * step))
        nodes.executor.run_until(0.02 + 0.01 * step)
        assert handle.feedback == DriveProgress(0.5 * step)
    server.succeed(DriveResult(1000), text="on tag")
    nodes.executor.run_until(0.1)
    assert handle.status is GoalStatus.SUCCEEDED and handle.done()
    assert handle.result == DriveResult(1000)
    assert handle.text == "on tag"
    assert received == [0.0, 0.5, 1.0]
    assert not server.active
    assert schema.events == ["goal leg_a"]
    with pytest.raises(ActionStateError, match="succeed\\(\\) without an active goal"):
        server.succeed(DriveResult(1))
    # feedback after the end is refused rather than sent to nobody
    with pytest.raises(ActionStateError, match="publish_feedback"):
        server.publish_feedback(DriveProgress(2.0))


def test_abort_with_reason(nodes: TwoNodes) -> None:
    _, server, client = _setup(nodes)
    handle = client.send_goal(DriveGoal("leg_a"))
    nodes.executor.run_until(0.01)
    server.abort("left the tolerance band by 0.31 m")
    nodes.executor.run_until(0.02)
    assert handle.status is GoalStatus.ABORTED
    assert handle.text == "left the tolerance band by 0.31 m"
    assert handle.result is None


def test_cancel(nodes: TwoNodes) -> None:
    schema, server, client = _setup(nodes)
    handle = client.send_goal(DriveGoal("leg_a"))
    ended: list[GoalStatus] = []
    handle.add_done_callback(lambda h: ended.append(h.status))
    nodes.executor.run_until(0.01)
    handle.cancel()
    assert handle.status is GoalStatus.ACTIVE  # until the server confirms
    nodes.executor.run_until(0.02)
    assert handle.status is GoalStatus.CANCELED
    assert ended == [GoalStatus.CANCELED]
    assert schema.events == ["goal leg_a", "canceled leg_a"]
    assert not server.active


def test_new_goal_preempts_the_old_one_even_from_another_client(nodes: TwoNodes) -> None:
    schema, server, client = _setup(nodes)
    other = nodes.server.action_client(ACTION, DriveGoal, DriveProgress, DriveResult)
    first = client.send_goal(DriveGoal("leg_a"))
    nodes.executor.run_until(0.01)
    second = other.send_goal(DriveGoal("leg_b"))
    nodes.executor.run_until(0.02)
    assert first.status is GoalStatus.PREEMPTED
    assert first.text == f"preempted by goal {second.goal_id}"
    assert second.status is GoalStatus.ACTIVE
    assert server.goal == DriveGoal("leg_b")
    assert schema.events == ["goal leg_a", "preempted leg_a", "goal leg_b"]
    # feedback now only reaches the new goal
    server.publish_feedback(DriveProgress(0.3))
    nodes.executor.run_until(0.03)
    assert second.feedback == DriveProgress(0.3)
    assert first.feedback is None
    server.succeed(DriveResult(2000))
    nodes.executor.run_until(0.04)
    assert second.status is GoalStatus.SUCCEEDED
    assert first.status is GoalStatus.PREEMPTED


def test_goal_sent_twice_in_one_instant(nodes: TwoNodes) -> None:
    schema, _, client = _setup(nodes)
    first = client.send_goal(DriveGoal("leg_a"))
    second = client.send_goal(DriveGoal("leg_b"))
    nodes.executor.run_until(0.0)
    assert (first.status, second.status) == (GoalStatus.PREEMPTED, GoalStatus.ACTIVE)
    assert schema.events == ["goal leg_a", "preempted leg_a", "goal leg_b"]


def test_no_server_goal_is_lost_not_hung(nodes: TwoNodes) -> None:
    client = nodes.client.action_client(ACTION, DriveGoal, DriveProgress, DriveResult)
    handle = client.send_goal(DriveGoal("leg_a"), accept_timeout_s=0.5)
    assert nodes.executor.run_until_done(handle.done, timeout_s=5.0)
    assert handle.status is GoalStatus.LOST
    assert nodes.clock.now_ns() == 500_000_000
    assert "no server of /amiro1/call_move_to_target accepted the goal in 0.5 s" in handle.text


def test_on_goal_exception_aborts_the_goal(nodes: TwoNodes) -> None:
    def broken(goal: DriveGoal) -> None:
        raise KeyError(f"unknown leg {goal.leg_key}")

    nodes.server.action_server(ACTION, DriveGoal, DriveProgress, DriveResult, on_goal=broken)
    client = nodes.client.action_client(ACTION, DriveGoal, DriveProgress, DriveResult)
    handle = client.send_goal(DriveGoal("leg_x"))
    nodes.executor.run_until(0.01)
    assert handle.status is GoalStatus.ABORTED
    assert handle.text == "on_goal failed: KeyError: 'unknown leg leg_x'"


def test_immediate_success_inside_on_goal(nodes: TwoNodes) -> None:
    server = None

    def instant(goal: DriveGoal) -> None:
        assert server is not None
        server.succeed(DriveResult(7))

    server = nodes.server.action_server(
        ACTION, DriveGoal, DriveProgress, DriveResult, on_goal=instant
    )
    client = nodes.client.action_client(ACTION, DriveGoal, DriveProgress, DriveResult)
    handle = client.send_goal(DriveGoal("leg_a"))
    nodes.executor.run_until(0.0)
    assert handle.status is GoalStatus.SUCCEEDED
    assert handle.result == DriveResult(7)


def test_type_checks(nodes: TwoNodes) -> None:
    _, server, client = _setup(nodes)
    with pytest.raises(TopicTypeError, match="carries DriveGoal, got Empty"):
        client.send_goal(Empty())  # type: ignore[arg-type]
    wrong = nodes.client.action_client(ACTION, Empty, DriveProgress, DriveResult)
    handle = wrong.send_goal(Empty())
    nodes.executor.run_until(0.01)
    assert handle.status is GoalStatus.ABORTED
    assert "takes DriveGoal, got Empty" in handle.text
    good = client.send_goal(DriveGoal("a"))
    nodes.executor.run_until(0.02)
    assert good.status is GoalStatus.ACTIVE
    with pytest.raises(TopicTypeError, match="carries DriveProgress, got Empty"):
        server.publish_feedback(Empty())  # type: ignore[arg-type]


def test_the_active_goal_sent_again_changes_nothing(nodes: TwoNodes) -> None:
    # a schema guard sends the held goals again when a link between machines returns: the
    # server may still pursue them (it never lost them), which must not preempt them
    from auranav.bus.messages import ActionGoal

    schema, server, client = _setup(nodes)
    handle = client.send_goal(DriveGoal("leg_a"))
    nodes.executor.run_until(0.01)
    resend = nodes.server.publisher(topics.action_goal(ACTION), ActionGoal)
    resend.publish(ActionGoal(handle.goal_id, DriveGoal("leg_a"), 0.01))
    nodes.executor.run_until(0.02)
    assert handle.status is GoalStatus.ACTIVE and server.goal_id == handle.goal_id
    assert schema.events == ["goal leg_a"]  # neither preempted nor started again
    server.succeed(DriveResult(2000))
    nodes.executor.run_until(0.03)
    assert handle.status is GoalStatus.SUCCEEDED
