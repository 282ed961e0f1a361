"""Mission planner, path and plan sequencers, traffic (the deliberative layers of AuRA).

Wiring one robot (its schema controller serves ``/R/call_<schema>`` on ``bus``)::

    topology = WorldTopology(build_route_graph(world))       # also what the beacon answers from
    paths = PathSequencer(topology)
    sequencer = PlanSequencer("amiro1", paths, PlanningConfig(), rng, traffic=True)
    sequencer.attach(bus); sequencer.add_to(executor)
    planner = MissionPlanner(paths, bus.clock, PlanningConfig())
    planner.add_robot(sequencer, "Stock 1"); planner.add_to(executor)
    manager = TrafficManager(traffic_map_from_graph(graph), TrafficConfig(), bus.clock)
    manager.attach(bus, ["amiro1"]); serve_traffic(bus, manager)
    planner.submit("amiro1", "Assembly 2")                    # -> OrderReport (QUEUED)
"""

from auranav.planning.aal_plan import AalPlan
from auranav.planning.config import PlanningConfig, TrafficConfig
from auranav.planning.diagram import plan_diagram
from auranav.planning.messages import (
    PLANNING_MESSAGE_TYPES,
    OrderReport,
    OrderStatus,
    PermitAnswer,
    PermitKind,
    PermitRequest,
    PlanState,
    plan_state_topic,
)
from auranav.planning.mission_planner import MissionPlanner, serve_mission_planner
from auranav.planning.path_sequencer import PathSequencer, Plan, PlannedLeg, PlanningError
from auranav.planning.plan_sequencer import PlanOutcome, PlanSequencer
from auranav.planning.traffic_manager import TrafficManager, serve_traffic
from auranav.planning.traffic_map import ParkingChoice, TrafficMap, traffic_map_from_graph
from auranav.planning.world_topology import WorldTopology

__all__ = [
    "PLANNING_MESSAGE_TYPES",
    "AalPlan",
    "MissionPlanner",
    "OrderReport",
    "OrderStatus",
    "ParkingChoice",
    "PathSequencer",
    "PermitAnswer",
    "PermitKind",
    "PermitRequest",
    "Plan",
    "PlanOutcome",
    "PlanSequencer",
    "PlanState",
    "PlannedLeg",
    "PlanningConfig",
    "PlanningError",
    "TrafficConfig",
    "TrafficManager",
    "TrafficMap",
    "WorldTopology",
    "plan_diagram",
    "plan_state_topic",
    "serve_mission_planner",
    "serve_traffic",
    "traffic_map_from_graph",
]
