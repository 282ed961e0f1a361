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

The names below load on first use (PEP 562): importing one planning module (the traffic map
``world check`` needs) does not import the mission planner and the sequencers.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

if TYPE_CHECKING:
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

_MODULE_OF: dict[str, str] = {
    "AalPlan": "auranav.planning.aal_plan",
    "PlanningConfig": "auranav.planning.config",
    "TrafficConfig": "auranav.planning.config",
    "plan_diagram": "auranav.planning.diagram",
    "PLANNING_MESSAGE_TYPES": "auranav.planning.messages",
    "OrderReport": "auranav.planning.messages",
    "OrderStatus": "auranav.planning.messages",
    "PermitAnswer": "auranav.planning.messages",
    "PermitKind": "auranav.planning.messages",
    "PermitRequest": "auranav.planning.messages",
    "PlanState": "auranav.planning.messages",
    "plan_state_topic": "auranav.planning.messages",
    "MissionPlanner": "auranav.planning.mission_planner",
    "serve_mission_planner": "auranav.planning.mission_planner",
    "PathSequencer": "auranav.planning.path_sequencer",
    "Plan": "auranav.planning.path_sequencer",
    "PlannedLeg": "auranav.planning.path_sequencer",
    "PlanningError": "auranav.planning.path_sequencer",
    "PlanOutcome": "auranav.planning.plan_sequencer",
    "PlanSequencer": "auranav.planning.plan_sequencer",
    "TrafficManager": "auranav.planning.traffic_manager",
    "serve_traffic": "auranav.planning.traffic_manager",
    "ParkingChoice": "auranav.planning.traffic_map",
    "TrafficMap": "auranav.planning.traffic_map",
    "traffic_map_from_graph": "auranav.planning.traffic_map",
    "WorldTopology": "auranav.planning.world_topology",
}
"""The module each exported name lives in."""


def __getattr__(name: str) -> object:
    """Return an exported name, importing its module on first use."""
    module = _MODULE_OF.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(module), name)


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
