"""The mission planner: queues per robot, statuses, reasons, time limits, bus services."""

from __future__ import annotations

import pytest
from planning_rig import ROBOT, Rig

from auranav.bus.bus import Bus
from auranav.bus.errors import ServiceError
from auranav.errors import InputError
from auranav.planning.config import PlanningConfig
from auranav.planning.messages import (
    MISSION_STATUS,
    MISSION_SUBMIT,
    OrderQuery,
    OrderReport,
    OrderStatus,
    SubmitOrder,
)
from auranav.planning.mission_planner import (
    MissionPlanner,
    order_leg_keys,
    serve_mission_planner,
)
from auranav.schemas.ids import SchemaId


def planner_for(rig: Rig, location="Station A") -> MissionPlanner:
    planner = MissionPlanner(rig.paths, rig.clock, rig.config)
    planner.add_robot(rig.sequencer, location)
    planner.add_to(rig.executor)
    return planner


def drive_through(rig: Rig, *tags: int) -> None:
    for tag in tags:
        assert rig.schemas.reach(tag), tag
        rig.run(0.2)


def test_orders_queue_per_robot_and_report_statuses():
    rig = Rig()
    planner = planner_for(rig)
    first = planner.submit(ROBOT, "station_b")
    second = planner.submit(ROBOT, "STATION-A")
    assert (first.order_id, first.status, first.target_tag) == (1, OrderStatus.QUEUED, 4)
    assert second.status is OrderStatus.QUEUED
    rig.run(0.3)
    assert planner.status(1).status is OrderStatus.RUNNING
    assert planner.status(2).status is OrderStatus.QUEUED  # one order at a time per robot
    drive_through(rig, 2, 6, 3, 4)
    done = planner.status(1)
    assert done.status is OrderStatus.SUCCEEDED and done.reason == ""
    assert done.duration_s > 0
    assert planner.location(ROBOT) == 4
    rig.run(0.2)
    assert planner.status(2).status is OrderStatus.RUNNING  # the next one starts from B
    assert rig.sequencer.plan.start_tag == 4 and rig.sequencer.plan.target_tag == 1
    drive_through(rig, 5, 2, 1)
    assert planner.status(2).status is OrderStatus.SUCCEEDED
    assert planner.all_ended() and planner.idle(ROBOT)


def test_unknown_station_and_robot_fail_at_once_with_a_clear_reason():
    rig = Rig()
    planner = planner_for(rig)
    bad = planner.submit(ROBOT, "Assembly 9")
    assert bad.status is OrderStatus.FAILED
    assert bad.reason == ("unknown station 'Assembly 9'; stations: Station A (1), Station B (4)")
    nobody = planner.submit("amiro9", "Station B")
    assert nobody.status is OrderStatus.FAILED
    assert nobody.reason == "unknown robot 'amiro9'; robots: amiro1"
    assert planner.all_ended()
    with pytest.raises(InputError, match="unknown order 7"):
        planner.status(7)


def test_schema_failures_end_the_order_after_the_retry_budget():
    rig = Rig()
    planner = planner_for(rig)
    planner.submit(ROBOT, "Station B")
    rig.run(0.3)
    drive_through(rig, 2)
    rig.schemas.abort(SchemaId.STAY_ON_PATH, "left the tolerance band")
    rig.run(0.3)
    assert rig.sequencer.state == "navigate_to_descent"  # re-planned from tag 2
    assert planner.status(1).status is OrderStatus.RUNNING
    rig.schemas.abort(SchemaId.STAY_ON_PATH, "left the tolerance band")
    rig.run(0.3)
    report = planner.status(1)
    assert report.status is OrderStatus.FAILED
    assert report.reason == "stay_on_path aborted: left the tolerance band (after 1 re-plan)"
    assert planner.location(ROBOT) == 2  # where a next order starts from


def test_a_blocked_station_fails_within_the_time_limit_not_as_a_stall():
    # the side track is blocked: wait-for-obstacle holds the robot for good. Waiting is no
    # stall (no escape, no re-plan); the time limit ends the order with the reason.
    rig = Rig(PlanningConfig(stall_window_s=2.0))
    planner = planner_for(rig)
    planner.submit(ROBOT, "Station B", time_limit_s=30.0)
    rig.run(0.3)
    drive_through(rig, 2, 6, 3)
    rig.queue_hold(True)
    rig.run(40.0)
    report = planner.status(1)
    assert report.status is OrderStatus.FAILED
    assert report.reason == "time limit of 30 s exceeded in navigate_to_goal, holding: queue"
    assert 30.0 <= report.duration_s <= 30.2
    assert rig.sequencer.escape.count == 0
    assert rig.sequencer.state == "failed" and rig.schemas.active == frozenset()


def test_an_order_that_cannot_be_routed_fails_with_the_reason():
    rig = Rig()
    planner = planner_for(rig, location=6)  # on the loop: no route 6 -> Station A exists
    planner.submit(ROBOT, "Station A")
    rig.run(0.3)
    report = planner.status(1)
    assert report.status is OrderStatus.FAILED
    assert report.reason == "no route from tag 6 to Station A"


def test_services_from_another_node():
    rig = Rig()
    planner = planner_for(rig)
    serve_mission_planner(rig.bus, planner)
    client_bus = Bus(rig.bus.transport, rig.clock, node="client")
    rig.executor = type(rig.executor)(rig.bus, extra_buses=(client_bus,))
    rig.sequencer.add_to(rig.executor)
    planner.add_to(rig.executor)
    submit = client_bus.service_client(MISSION_SUBMIT, SubmitOrder, OrderReport)
    status = client_bus.service_client(MISSION_STATUS, OrderQuery, OrderReport)
    reply = submit.call(SubmitOrder(ROBOT, "Station B", 60.0), timeout_s=0.5)
    assert rig.executor.run_until_done(reply.done, timeout_s=1.0)
    assert reply.result().status is OrderStatus.QUEUED
    rig.run(0.3)
    query = status.call(OrderQuery(reply.result().order_id), timeout_s=0.5)
    assert rig.executor.run_until_done(query.done, timeout_s=1.0)
    assert query.result().status is OrderStatus.RUNNING
    missing = status.call(OrderQuery(42), timeout_s=0.5)
    rig.executor.run_until_done(missing.done, timeout_s=1.0)
    with pytest.raises(ServiceError, match="unknown order 42"):
        missing.result()


def test_order_leg_keys_chain_a_robots_orders_and_skip_the_unplannable():
    rig = Rig()
    paths = rig.paths
    a, b = paths.resolve("Station A"), paths.resolve("Station B")
    there = [leg.key for leg in paths.plan(a, b).legs]
    back = [leg.key for leg in paths.plan(b, a).legs]
    keys = order_leg_keys(paths, a, ["station_b", "no such station", "Station A"])
    assert keys == there + back and there and back
    assert order_leg_keys(paths, a, []) == []


def test_cancel_a_running_order_stops_the_robot_and_the_next_starts_from_its_last_tag():
    rig = Rig()
    planner = planner_for(rig)
    seen: list[tuple[int, OrderStatus, int | None]] = []
    planner.on_report.append(lambda r: seen.append((r.order_id, r.status, planner.location(ROBOT))))
    planner.submit(ROBOT, "Station B")
    queued = planner.submit(ROBOT, "Station B")
    dropped = planner.submit(ROBOT, "Station A")
    rig.run(0.3)
    drive_through(rig, 2, 6)
    report = planner.cancel(1, "operator")
    assert (report.status, report.reason) == (OrderStatus.CANCELLED, "operator")
    assert rig.sequencer.state == "failed"
    rig.run(0.02)  # the cancels arrive (before the planner's next tick starts the next order)
    assert rig.schemas.active == frozenset()  # the robot stopped
    # the store-side listener hears the cancel with the robot's new location already known
    assert seen[-1] == (1, OrderStatus.CANCELLED, 6)
    assert planner.cancel(dropped.order_id).status is OrderStatus.CANCELLED  # out of the queue
    assert planner.status(dropped.order_id).reason == ""
    assert planner.cancel(1, "again") == report  # an ended order stays as it ended
    rig.run(0.3)
    assert planner.status(queued.order_id).status is OrderStatus.RUNNING
    assert rig.sequencer.plan.start_tag == 6  # from where the cancelled order left it
    rig.run(0.5)
    assert planner.status(dropped.order_id).status is OrderStatus.CANCELLED  # never started
    with pytest.raises(InputError, match="unknown order 9"):
        planner.cancel(9)


def test_without_a_live_pose_an_order_waits_then_starts_from_the_last_waypoint_known():
    # a distributed planner locates a robot by its live pose before each order; on a loaded
    # machine the pose can be late, and the last waypoint known may lie far behind the robot
    from auranav.planning.mission_planner import LOCATE_WAIT_S

    rig = Rig()
    planner = planner_for(rig)
    live: list[int | None] = [None]
    planner.locate = lambda robot: live[0]
    first = planner.submit(ROBOT, "Station B")
    rig.run(1.0)
    assert planner.status(first.order_id).status is OrderStatus.QUEUED  # waits for a pose
    live[0] = 6  # the pose comes: it stands at tag 6
    rig.run(0.3)
    assert planner.status(first.order_id).status is OrderStatus.RUNNING
    assert rig.sequencer.plan.start_tag == 6
    drive_through(rig, 3, 4)
    assert planner.status(first.order_id).status is OrderStatus.SUCCEEDED
    live[0] = None  # no pose again: after the wait it starts from where the last order ended
    second = planner.submit(ROBOT, "Station A")
    rig.run(LOCATE_WAIT_S - 1.0)
    assert planner.status(second.order_id).status is OrderStatus.QUEUED
    rig.run(1.5)
    assert planner.status(second.order_id).status is OrderStatus.RUNNING
    assert rig.sequencer.plan.start_tag == 4
