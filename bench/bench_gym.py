"""Gymnasium environments against the in-process stack over the same simulated seconds.

For ``auranav/FollowLine-v0`` (one robot, the thesis's lap from Assembly 2) and
``auranav/Fleet-v0`` (5 robots of the default AAL scenario), in one process:

- *stack*: the scenario's :class:`~auranav.scenario.runner.FleetRun` (what ``auranav run``
  builds), its executor run straight through ``T`` simulated seconds;
- *env*: the environment, stepped ``T / 0.1 s`` times with gains of 1 (the preset unchanged,
  so the stack does the same work), each step reading the observation, the reward terms and
  the order outcomes.

Both are timed over the same interval of simulated time, after construction and the first
0.1 s (which the environment's reset runs), on the same seed, alternating, best of
``--repeats``; CPU time of the process (``time.process_time``), the figure that holds on a
machine shared with other work; wall time printed beside it. Target: the environment's
overhead at most 20 % (env CPU / stack CPU - 1 <= 0.2) for both. Exit 1 on a miss.

Run: ``.venv/bin/python bench/bench_gym.py [--quick]``.
"""

from __future__ import annotations

import argparse
import logging
import resource
import sys
import time
from dataclasses import replace

import numpy as np

from auranav.gym.fleet import FleetEnv
from auranav.gym.follow_line import FollowLineEnv
from auranav.gym.stack_env import StackEnv
from auranav.scenario.runner import FleetRun
from auranav.scenario.spec import Scenario, load_scenario, with_robot_count
from auranav.terminal_progress import tracked
from auranav.world.route_graph import RouteGraph, build_route_graph
from targets import Targets

MAX_OVERHEAD = 0.2
"""Largest allowed env CPU / stack CPU - 1."""
PERIOD_S = 0.1
"""The environments' control period, simulated seconds."""


def time_stack(scenario: Scenario, graph: RouteGraph, sim_s: float) -> tuple[float, float]:
    run = FleetRun(scenario, graph=graph)
    run.submit_orders()
    executor = run.rig.executor
    executor.run_until(PERIOD_S)
    cpu, wall = time.process_time(), time.perf_counter()
    executor.run_until(PERIOD_S + sim_s)
    return time.process_time() - cpu, time.perf_counter() - wall


def time_env(env: StackEnv, seed: int, sim_s: float) -> tuple[float, float, int]:
    env.reset(seed=seed)
    action = env.action_space.sample()
    ones = (
        {r: np.ones(3, np.float32) for r in action}
        if isinstance(action, dict)
        else np.ones(3, np.float32)
    )
    steps = round(sim_s / PERIOD_S)
    cpu, wall = time.process_time(), time.perf_counter()
    for _ in range(steps):
        env.step(ones)
    return time.process_time() - cpu, time.perf_counter() - wall, steps


def compare(
    label: str, env: StackEnv, graph: RouteGraph, sim_s: float, repeats: int, targets: Targets
) -> None:
    scenario = replace(env.scenario, sim=replace(env.scenario.sim, seed=1))
    stack_cpu = stack_wall = env_cpu = env_wall = float("inf")
    steps = 0
    for _ in tracked(range(repeats), label=f"bench_gym {label}"):
        c, w = time_stack(scenario, graph, sim_s)
        stack_cpu, stack_wall = min(stack_cpu, c), min(stack_wall, w)
        c, w, steps = time_env(env, 1, sim_s)
        env_cpu, env_wall = min(env_cpu, c), min(env_wall, w)
    overhead = env_cpu / stack_cpu - 1.0
    print(
        f"{label:34s} {sim_s:6.0f} {stack_cpu:9.2f} {env_cpu:9.2f} {stack_wall:9.2f} "
        f"{env_wall:9.2f} {steps / env_cpu:9.1f} {sim_s / stack_cpu:8.2f} {100 * overhead:+8.1f}"
    )
    targets.check(f"{label} env overhead", overhead, overhead <= MAX_OVERHEAD, "<= 0.2")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="shorter runs (5 s and 3 s)")
    parser.add_argument("--repeats", type=int, default=2, help="best of this many runs each")
    args = parser.parse_args()
    logging.getLogger("auranav").setLevel(logging.ERROR)  # runs cut short fail their orders
    follow_s, fleet_s = (5.0, 3.0) if args.quick else (30.0, 10.0)
    targets = Targets("bench_gym")
    lap = load_scenario("route_lap")
    lap_graph = build_route_graph(lap.world)
    fleet = with_robot_count(load_scenario("default"), 5)
    fleet_graph = build_route_graph(fleet.world)
    print(
        f"{'environment':34s} {'sim s':>6s} {'stack cpu':>9s} {'env cpu':>9s} {'stack wall':>9s} "
        f"{'env wall':>9s} {'steps/s':>9s} {'stack x':>8s} {'overhead %':>8s}"
    )
    compare(
        "FollowLine-v0 (route_lap, gains)",
        FollowLineEnv(lap, graph=lap_graph),
        lap_graph,
        follow_s,
        args.repeats,
        targets,
    )
    compare(
        "Fleet-v0 (default, 5 robots)",
        FleetEnv(fleet, robots=None, graph=fleet_graph),
        fleet_graph,
        fleet_s,
        args.repeats,
        targets,
    )
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    print(
        f"steps/s: env steps (0.1 s each) per CPU second; stack x: simulated seconds per CPU "
        f"second of the stack alone; peak RSS {peak:.0f} MB"
    )
    return targets.report()


if __name__ == "__main__":
    sys.exit(main())
