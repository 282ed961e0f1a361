"""PersistentMissionPlanner: steps in the store, a restart resumes what was running (in-process).

The planning rig's small world (stations A = 1 and B = 4; A -> B is 1 -LEAVE-> 2 -> 6 -> 3
-DESCEND-> 4) with scripted schemas on a simulated clock. A "crash" is a new rig and a new
planner on the same store, the robot added where it stands (as the planner node re-localises
it from its live pose).
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parents[1] / "planning"))

from planning_rig import ROBOT, Rig  # noqa: E402

from auranav.planning.messages import OrderStatus  # noqa: E402
from auranav.planning.mission_planner import MissionPlanner  # noqa: E402
from auranav.runtime.order_store import OrderStore  # noqa: E402
from auranav.runtime.persistent_planner import PersistentMissionPlanner  # noqa: E402

pytestmark = pytest.mark.timeout(60)


def _planner(rig: Rig, store: OrderStore, location: int) -> PersistentMissionPlanner:
    planner = MissionPlanner(rig.paths, rig.clock, rig.config)
    planner.add_robot(rig.sequencer, location)
    planner.add_to(rig.executor)
    mission = PersistentMissionPlanner(planner, store)
    rig.executor.add(mission.record_steps, rate_hz=10.0, name="steps")
    return mission


def test_a_restart_resumes_the_running_order_from_where_the_robot_stands(tmp_path: Path) -> None:
    store = OrderStore.in_directory(tmp_path)
    rig = Rig()
    mission = _planner(rig, store, 1)
    first = mission.submit(ROBOT, "Station B")
    second = mission.submit(ROBOT, "Station A")
    rig.run(0.3)
    assert rig.schemas.reach(2)
    rig.run(0.3)
    step = store.step(first.order_id)
    assert step is not None and (step.state, step.last_tag) == ("navigate_to_descent", 2)
    assert (step.leg_index, step.leg_count) == (1, 4)
    started_s = store.get(first.order_id).started_s
    # the planner dies; the new one finds the robot on the loop at tag 6 (its live pose)
    again = Rig()
    mission = _planner(again, store, 6)
    handed = mission.restore()
    assert [o.order_id for o in handed] == [first.order_id, second.order_id]  # in order
    again.run(0.3)
    order = store.get(first.order_id)
    assert order.status == "running" and order.started_s == started_s  # the same run
    assert again.sequencer.plan is not None and again.sequencer.plan.start_tag == 6
    assert store.get(second.order_id).status == "queued"
    for tag in (3, 4):
        assert again.schemas.reach(tag)
        again.run(0.3)
    done = store.get(first.order_id)
    assert (done.status, done.reason, done.started_s) == ("succeeded", "", started_s)
    assert store.get(second.order_id).status == "running"  # next, from B
    assert mission.status(first.order_id).status is OrderStatus.SUCCEEDED


def test_an_order_whose_robot_arrived_while_the_planner_was_down_is_not_driven_again(
    tmp_path: Path,
) -> None:
    store = OrderStore.in_directory(tmp_path)
    rig = Rig()
    mission = _planner(rig, store, 1)
    first = mission.submit(ROBOT, "Station B")
    rig.run(0.3)
    for tag in (2, 6, 3):
        assert rig.schemas.reach(tag)
        rig.run(0.3)
    # the robot reaches B (its schemas finish the leg), but the planner is gone: it stands on B
    again = Rig()
    mission = _planner(again, store, 4)
    assert mission.restore() == []
    again.run(0.5)
    order = store.get(first.order_id)
    assert (order.status, order.reason) == ("succeeded", "")
    assert again.sequencer.plan is None  # nothing driven: no lap from B back to B
