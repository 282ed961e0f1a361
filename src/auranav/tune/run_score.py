"""Score one run of a scenario under a preset: the tuning objective and its hard constraint.

The objective is the worst per-order mean cross-track error (mm, from the noise-free tracking
log, :mod:`auranav.scenario.metrics`) and the run's simulated time until every order ended;
the constraint is "every order succeeds and nothing collides" (``violations`` = failed orders
+ collisions, feasible at 0).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, replace

from auranav.scenario.runner import FleetRun
from auranav.scenario.spec import Scenario
from auranav.schemas.config import SchemaConfig
from auranav.world.leg_fields import LegFieldCache
from auranav.world.route_graph import RouteGraph, build_route_graph
from auranav.world.world import World

INFEASIBLE_XTE_MM = 1000.0
"""Cross-track error reported for a run in which no order has a figure (nothing moved)."""


@dataclass(frozen=True)
class RunScore:
    """How one run went.

    Parameters
    ----------
    worst_xte_mm : float
        Largest per-order mean cross-track error, mm (over orders with a figure).
    time_s : float
        Simulated time of the run, s (to the end of the last order, or the time limit).
    failed_orders : int
        Orders that did not succeed.
    collisions : int
        Collision events.
    """

    worst_xte_mm: float
    time_s: float
    failed_orders: int
    collisions: int

    @property
    def violations(self) -> int:
        """Failed orders plus collisions (0: the run is feasible)."""
        return self.failed_orders + self.collisions

    @property
    def feasible(self) -> bool:
        """Every order succeeded and nothing collided."""
        return self.violations == 0


class ScenarioScorer:
    """Run a scenario under given presets, seeds and worlds, sharing each world's route graph.

    Parameters
    ----------
    scenario : Scenario
        The task (robots, orders, time limit, the world used unless a run names another).
    """

    def __init__(self, scenario: Scenario) -> None:
        self.scenario = scenario
        self._worlds: dict[int, tuple[RouteGraph, LegFieldCache]] = {}

    def _stack(self, world: World) -> tuple[RouteGraph, LegFieldCache]:
        found = self._worlds.get(id(world))
        if found is None or found[0].world is not world:
            graph = build_route_graph(world)
            found = (graph, LegFieldCache(graph))
            self._worlds[id(world)] = found
        return found

    def run(self, config: SchemaConfig, seed: int, scenario: Scenario | None = None) -> RunScore:
        """Run the scenario (or another one of the same task) with ``config`` and ``seed``.

        Parameters
        ----------
        config : SchemaConfig
            The preset under test (robots with their own ``speed_mps`` keep it).
        seed : int
            The simulator's seed (noise; a generator's orders too).
        scenario : Scenario or None
            Run this scenario instead of the scorer's (a held-out world).

        Returns
        -------
        RunScore
        """
        base = scenario if scenario is not None else self.scenario
        run_scenario = replace(
            base, sim=replace(base.sim, seed=seed), schema_config=config, preset="tuned"
        )
        graph, fields = self._stack(run_scenario.world)
        # a failed order is the constraint's business here, not a warning for the terminal
        planner_log = logging.getLogger("auranav.planning")
        level = planner_log.level
        planner_log.setLevel(logging.ERROR)
        try:
            summary = FleetRun(run_scenario, graph=graph, fields=fields).run()
        finally:
            planner_log.setLevel(level)
        xtes = [o.mean_xte_mm for o in summary.orders if math.isfinite(o.mean_xte_mm)]
        return RunScore(
            worst_xte_mm=max(xtes) if xtes else INFEASIBLE_XTE_MM,
            time_s=summary.sim_time_s,
            failed_orders=sum(o.status != "succeeded" for o in summary.orders),
            collisions=summary.collisions,
        )
