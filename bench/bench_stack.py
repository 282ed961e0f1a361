"""Full-stack benchmark: whole default-scenario runs against the baseline commit, side by side.

Every row runs the whole stack (simulator, beacon, field cache, schema controllers, plan
sequencers, mission planner, traffic manager; :class:`~auranav.scenario.runner.FleetRun`) until
every order has ended, in a child process of this checkout and of the baseline checkout (the
commit the speed target is set against, ``--baseline PATH``), alternately, seed by seed. Then
the simulator alone with the same world, robots and sensors for the same simulated time
(``scenario_runs`` mode ``"sim"``), in this checkout.

Figures are CPU times of the run loop (building the stack and loading fields excluded): on a
machine shared with other work, CPU time is what the code costs; the wall-clock real-time
factor is printed beside it. Per row: simulated seconds, real-time factor (wall and CPU) here
and at the baseline, the speed-up (baseline CPU s / CPU s, summed over the seeds), orders done,
whether the tracking log is byte for byte the baseline's (the check that a speed change left
what is computed alone), the stack's share of the simulator-alone real-time factor, the worst
order's mean cross-track error against its leg's line (the route graph's) and against the
track as drawn (the world's layout strokes, independent of the route graph), and peak memory
of the child.

Rows: the default scenario (3 robots) over seeds 1-3; ``--robots 10`` over seed 2 (seeds 1-3
with ``--full``); 20 robots for peak memory (this checkout only, 120 s simulated, the fields
of every order preloaded before the clock starts, so the peak is reached early).

Targets (exit 1 on a miss): speed-up >= 2 for 3 and for 10 robots; 20 robots peak RSS < 600 MB.

Run: ``.venv/bin/python bench/bench_stack.py [--baseline PATH] [--full]``
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys

from auranav.terminal_progress import tracked
from scenario_runs import (
    BenchSetupError,
    Checkout,
    RunResult,
    RunSpec,
    baseline_checkout,
    run_scenario,
)
from targets import Targets

SPEED_UP_TARGET = 2.0
MEMORY_TARGET_MB = 600.0


def row(
    label: str,
    specs: list[RunSpec],
    head: Checkout,
    base: Checkout,
) -> tuple[list[RunResult], list[RunResult], RunResult]:
    """Run each spec in both checkouts (alternately) and the simulator alone once."""
    here, there = [], []
    for spec in tracked(specs, label=f"bench_stack {label}"):
        here.append(run_scenario(spec, head))
        there.append(run_scenario(spec, base))
        print(
            f"  {label}, {spec.describe()}: {here[-1].sim_time_s:.1f} s simulated, "
            f"CPU {here[-1].cpu_s:.1f} s here / {there[-1].cpu_s:.1f} s baseline, wall "
            f"{here[-1].wall_s:.0f} / {there[-1].wall_s:.0f} s, orders "
            f"{here[-1].succeeded}/{len(here[-1].orders)}, same log: "
            f"{'yes' if here[-1].tracking_sha256 == there[-1].tracking_sha256 else 'no'}",
            flush=True,
        )
    sim_s = statistics.mean(r.sim_time_s for r in here)
    first = specs[0]
    alone = run_scenario(
        RunSpec(first.scenario, first.robots, first.seed, mode="sim", sim_time_s=round(sim_s, 1)),
        head,
    )
    return here, there, alone


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", metavar="PATH", help="set-up checkout of the baseline")
    parser.add_argument("--full", action="store_true", help="10 robots over seeds 1-3 too")
    parser.add_argument("--quick", action="store_true", help="one seed per row (a smoke test)")
    args = parser.parse_args()
    full = args.full or os.environ.get("AURANAV_BENCH_FULL") == "1"
    try:
        head, base = Checkout.current(), baseline_checkout(args.baseline)
    except BenchSetupError as error:
        print(f"bench_stack: {error}", file=sys.stderr)
        return 1
    seeds3 = [2] if args.quick else [1, 2, 3]
    seeds10 = [1, 2, 3] if full else [2]
    print(
        f"full stack, whole default-scenario runs: {head.label} against {base.label} "
        f"({base.root}); CPU time of the run loop"
    )
    targets = Targets("bench_stack")
    table = []
    try:
        for robots, seeds in ((None, seeds3), (10, seeds10)):
            label = "3 robots (default)" if robots is None else f"{robots} robots"
            specs = [RunSpec("default", robots=robots, seed=s) for s in seeds]
            table.append((label, seeds, *row(label, specs, head, base)))
        memory = run_scenario(RunSpec("default", robots=20, seed=2, sim_time_s=120.0), head)
    except BenchSetupError as error:
        print(f"bench_stack: {error}", file=sys.stderr)
        return 1
    print(
        "| robots | seeds | sim s (mean) | RTF wall | RTF cpu | baseline RTF cpu | speed-up | "
        "orders done | same log | sim alone RTF cpu | stack share | worst order xte mm: leg line "
        "/ drawn track | peak MB |"
    )
    for label, seeds, here, there, alone in table:
        cpu_here = sum(r.cpu_s for r in here)
        cpu_there = sum(r.cpu_s for r in there)
        sim_here = sum(r.sim_time_s for r in here)
        sim_there = sum(r.sim_time_s for r in there)
        wall_here = sum(r.wall_s for r in here)
        speed_up = (sim_here / cpu_here) / (sim_there / cpu_there)
        rtf_cpu = sim_here / cpu_here
        share = rtf_cpu / alone.cpu_real_time_factor
        done = sum(r.succeeded for r in here)
        total = sum(len(r.orders) for r in here)
        same = sum(a.tracking_sha256 == b.tracking_sha256 for a, b in zip(here, there, strict=True))
        spread = statistics.pstdev([r.cpu_real_time_factor for r in here])
        leg = [o.mean_xte_mm for r in here for o in r.orders if o.mean_xte_mm is not None]
        drawn = [o.drawn_xte_mm for r in here for o in r.orders if o.drawn_xte_mm is not None]
        xte = f"{max(leg):.2f} / {max(drawn):.2f}" if leg and drawn else "-"
        print(
            f"| {label} | {','.join(map(str, seeds))} | {sim_here / len(here):.0f} | "
            f"{sim_here / wall_here:.1f}x | {rtf_cpu:.1f}x (sd {spread:.1f}) | "
            f"{sim_there / cpu_there:.1f}x | {speed_up:.2f} | {done}/{total} | "
            f"{same}/{len(here)} | {alone.cpu_real_time_factor:.1f}x | {share:.0%} | {xte} | "
            f"{max(r.peak_rss_mb for r in here):.0f} |"
        )
        targets.check(
            f"{label}: speed-up over {base.label}",
            speed_up,
            speed_up >= SPEED_UP_TARGET,
            f">= {SPEED_UP_TARGET:g}x",
        )
    print(
        f"20 robots, 120 s simulated: RTF cpu {memory.cpu_real_time_factor:.1f}x, orders started "
        f"{sum(o.duration_s is not None for o in memory.orders)}, peak RSS "
        f"{memory.peak_rss_mb:.0f} MB"
    )
    targets.check(
        "20 robots: peak RSS, MB",
        memory.peak_rss_mb,
        memory.peak_rss_mb < MEMORY_TARGET_MB,
        f"< {MEMORY_TARGET_MB:.0f} MB",
    )
    return targets.report()


if __name__ == "__main__":
    sys.exit(main())
