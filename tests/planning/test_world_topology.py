"""Plans over the built-in Assembly Line's route graph, and the plan machine's diagram."""

from __future__ import annotations

import pytest

from auranav.planning.aal_plan import AalPlan
from auranav.planning.diagram import plan_diagram, transitions
from auranav.planning.path_sequencer import PathSequencer, PlanningError
from auranav.services.beacon import Beacon
from auranav.services.beacon_messages import Waypoint
from auranav.services.topology import TagRole
from auranav.world.leg_kind import LegKind


@pytest.fixture(scope="module")
def aal_topology():
    from auranav.planning.world_topology import WorldTopology
    from auranav.world.route_graph import build_route_graph
    from auranav.world.world import load_world

    return WorldTopology(build_route_graph(load_world("aal")))


def test_stock_1_to_assembly_2_and_a_replan_from_the_gateway(aal_topology):
    paths = PathSequencer(aal_topology)
    plan = paths.plan(paths.resolve("stock-1"), paths.resolve("ASSEMBLY_2"))
    assert plan.describe() == (
        "1000 -LEAVE-> 1002 -TRANSIT-> 2001 -TRANSIT-> 101 -TRANSIT-> 11 -TRANSIT-> 21"
        " -DESCEND-> 20"
    )
    again = paths.plan(1002, 20)  # from the last waypoint passed: no LEAVE leg
    assert [leg.kind for leg in again.legs] == [LegKind.TRANSIT] * 4 + [LegKind.DESCEND]
    assert again.legs[0].start_tag == 1002
    # the keys are the world's leg keys, the same the beacon hands to the schemas
    beacon = Beacon(aal_topology)
    answer = beacon.waypoint(1000, 20, None, 1002)
    assert answer.event is Waypoint.ASCEND and answer.next_leg_key == plan.legs[1].key
    assert aal_topology.tags[1001].role is TagRole.FORK
    assert aal_topology.tags[1001].station == "Stock 1"
    assert aal_topology.tags[102].role is TagRole.LINE


def test_lap_and_unknown_station(aal_topology):
    paths = PathSequencer(aal_topology)
    lap = paths.plan(20, 20)  # the thesis's Assembly 2 run: one full lap
    assert lap.legs[0].kind is LegKind.LEAVE and lap.legs[-1].kind is LegKind.DESCEND
    with pytest.raises(PlanningError, match=r"unknown station 'Assembly 3'; stations: Stock 1"):
        paths.resolve("Assembly 3")


def test_diagram_export_holds_every_state_and_transition():
    mermaid = plan_diagram(AalPlan, "mermaid")
    dot = plan_diagram(AalPlan, "dot")
    assert mermaid.startswith("stateDiagram-v2") and dot.startswith("digraph AalPlan {")
    declared = transitions(AalPlan)
    assert len(declared) == 21  # begin 3, fault 4, abort 5, replan 3, descend 2, 4 more
    for state in AalPlan.states:
        assert f" as {state.id}" in mermaid
        assert f"    {state.id} [shape=" in dot
    for source, target, event in declared:
        assert f'    {source} -> {target} [label="{event}"];' in dot
        assert f"    {source} --> {target} : " in mermaid
    assert 'navigate_to_descent -> navigate_to_descent [label="transit"]' in dot
    with pytest.raises(ValueError, match="got 'png'"):
        plan_diagram(AalPlan, "png")  # type: ignore[arg-type]


def test_a_start_pose_between_tags_routes_from_where_the_robot_stands():
    # --robots N puts robots on the loop between tags: a start mark routes from the pose
    from auranav.planning.world_topology import WorldTopology
    from auranav.world.route_graph import build_route_graph
    from auranav.world.world import load_world

    topology = WorldTopology(build_route_graph(load_world("aal")))
    paths = PathSequencer(topology)
    mark = topology.add_start_pose(2.0, 1.966, 0.0)  # bottom edge, between 2002 and 101
    assert mark < 0 and topology.tags[mark].role is TagRole.LINE
    plan = paths.plan(mark, paths.resolve("Stock 1"))
    assert plan.describe().startswith(f"{mark} -TRANSIT-> 101 -TRANSIT-> 11")
    assert plan.legs[-1].kind is LegKind.DESCEND and plan.legs[-1].end_tag == 1000
    beacon = Beacon(topology)  # the beacon answers the same route from the mark
    answer = beacon.waypoint(mark, 1000, None, 101)
    assert answer.reached and answer.next_leg_key == plan.legs[1].key
    other = topology.add_start_pose(4.0, 3.045, 3.14159)
    assert other < 0 and other != mark and topology.tags[other].role is TagRole.LINE
    assert mark not in list(topology.tags)  # the table lists the RFID tags only
