"""Soak (issue 12): a fleet on open-ended orders for a simulated hour, invariants every second.

The default scenario on the Assembly Line with ``--robots`` robots (10) and no fixed rounds:
orders arrive as a seeded Poisson stream of ``--rate`` orders per simulated hour fleet-wide
(:class:`~auranav.scenario.order_stream.OrderStream`; each to the least loaded robot), a rate
below the line's saturation (``bench_fleet.py``'s throughput curve: 10 robots finish a round
of four orders each at well over 200 orders per hour). Every simulated second
:class:`~auranav.scenario.soak_monitor.SoakMonitor` checks: no collision, every order ends
within its time limit, no robot outside its band without a failed order. The tracking log is
streamed to a temporary folder (the run's memory must not grow with its length); resident
memory and the leg-field cache (legs resident, MiB, loads, evictions) are sampled every
simulated minute.

Before the clock starts the run's leg-field cache is warmed with the legs between every two
stations (the line's working set, as a deployment would warm it; ``--cold`` skips this): a
10-minute row's warm-up of two minutes is over before 10 robots on 120 orders an hour have
driven every pair, so a cold cache's filling would show up as growth. The cache stays bounded
either way (recent legs up to its ``max_bytes`` plus the legs in use): routes from a pose
(re-plans, parking moves) evict older legs, which are read back from disk when needed again.

Targets: 0 collisions, 0 orders past their limit, 0 band excursions without a failure, 0
failed orders, a backlog at the end no larger than the fleet (the stream stayed below
saturation), and resident memory at the end less than 10 % above the memory after the
warm-up (a fifth of the run, at least two simulated minutes).

``make bench`` runs a 10-minute soak; ``--full`` (or ``AURANAV_BENCH_FULL=1``) the hour.

Usage::

    nice -n 10 .venv/bin/python bench/bench_soak.py [--full] [--minutes M] [--robots N]
        [--rate R] [--seed S] [--cold]
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from auranav.planning.mission_planner import order_leg_keys  # noqa: E402
from auranav.scenario.order_stream import OrderStream  # noqa: E402
from auranav.scenario.runner import FleetRun  # noqa: E402
from auranav.scenario.soak_monitor import SoakMonitor  # noqa: E402
from auranav.scenario.spec import load_scenario, with_robot_count  # noqa: E402
from auranav.terminal_progress import progress_bar  # noqa: E402
from auranav.world.placement import station_at  # noqa: E402
from targets import Targets  # noqa: E402

QUICK_MINUTES = 10.0
FULL_MINUTES = 60.0
ROBOTS = 10
RATE_PER_HOUR = 120.0
MEMORY_GROWTH_TARGET = 0.10
WARM_UP_SHARE = 0.2
MIN_WARM_UP_S = 120.0
CHUNK_S = 10.0
"""Simulated seconds the run advances between two looks at the progress bar."""


def warm_station_legs(run: FleetRun) -> int:
    """Load the legs of the route between every two stations into the run's cache.

    Parameters
    ----------
    run : FleetRun
        The run, before its clock starts.

    Returns
    -------
    int
        Legs read from disk or computed (the cache keeps them within its bound).
    """
    tags = [tag.id for tag in run.scenario.world.stations]
    return run.fields.preload(
        key
        for start in tags
        for target in tags
        if target != start
        for key in order_leg_keys(run.path_sequencer, start, [target])
    )


def soak(
    robots: int, minutes: float, rate_per_hour: float, seed: int, spill: Path, *, warm: bool
) -> int:
    """Run the soak, print its table and targets; return the exit code."""
    base = load_scenario("default")
    scenario = dataclasses.replace(with_robot_count(base, robots), orders=(), name="soak")
    scenario = dataclasses.replace(scenario, sim=dataclasses.replace(scenario.sim, seed=seed))
    run = FleetRun(scenario, track_spill_dir=spill)
    warmed = warm_station_legs(run) if warm else 0
    world = scenario.world
    stations = [t.station for t in world.stations if t.station is not None]
    stream = OrderStream(
        run.rig.clock,
        {r.name: station_at(world, r.x_m, r.y_m) for r in scenario.robots},
        stations,
        run.add_order,
        run.open_orders,
        rate_per_hour,
        np.random.default_rng(seed),
    )
    monitor = SoakMonitor(run, order_limit_s=scenario.time_limit_s)
    executor = run.rig.executor
    run.submit_orders()
    stream.add_to(executor)
    monitor.add_to(executor)
    duration_s = minutes * 60.0
    print(
        f"bench_soak: {robots} robots, {minutes:g} simulated minutes, "
        f"{rate_per_hour:g} orders per hour (Poisson, seed {seed}); leg-field cache "
        + (f"warmed with {warmed} station-to-station legs" if warm else "cold"),
        flush=True,
    )
    start = time.perf_counter()
    bar = progress_bar(duration_s, label="soak", unit="s")
    try:
        while run.rig.clock.now_s() < duration_s:
            before = run.rig.clock.now_s()
            executor.run_for(min(CHUNK_S, duration_s - before))
            bar.update(run.rig.clock.now_s() - before)
    finally:
        bar.close()
    wall_s = time.perf_counter() - start
    return _report(run, stream, monitor, duration_s, wall_s, robots)


def _report(
    run: FleetRun,
    stream: OrderStream,
    monitor: SoakMonitor,
    duration_s: float,
    wall_s: float,
    robots: int,
) -> int:
    records = run.records
    succeeded = sum(r.status == "succeeded" for r in records)
    failed = [r for r in records if r.status == "failed"]
    backlog = stream.backlog()
    warm_s = max(MIN_WARM_UP_S, WARM_UP_SHARE * duration_s)
    after_warm = [mb for t, mb in monitor.memory_mb if t >= warm_s]
    warm_mb = after_warm[0] if after_warm else float("nan")
    end_mb = monitor.memory_mb[-1][1] if monitor.memory_mb else float("nan")
    growth = end_mb / warm_mb - 1.0
    print(f"\n  simulated {duration_s:.0f} s in {wall_s:.0f} s wall ({duration_s / wall_s:.2f}x)")
    print(f"  orders submitted {stream.submitted}, succeeded {succeeded}, failed {len(failed)}")
    print(f"  open at the end {backlog}; throughput {succeeded / duration_s * 3600:.0f} per hour")
    print(f"  invariant checks {monitor.checks}, band excursions {monitor.excursions}")
    print("  memory (simulated min: MiB):", end="")
    for t, mb in monitor.memory_mb:
        print(f" {t / 60:.0f}: {mb:.0f}", end="")
    print("\n  leg-field cache (simulated min: legs resident / MiB):", end="")
    for sample in monitor.leg_cache:
        print(f" {sample.time_s / 60:.0f}: {sample.legs}/{sample.mb:.0f}", end="")
    if monitor.leg_cache:
        last = monitor.leg_cache[-1]
        print(
            f"\n  legs read or computed {last.loads}, evicted {last.evictions} "
            f"(bound {run.fields.max_bytes / 2**20:.0f} MiB besides the legs in use)",
            end="",
        )
    print(
        f"\n  memory after warm-up ({warm_s:.0f} s) {warm_mb:.0f} MiB, at the end {end_mb:.0f} MiB"
    )
    for failure in failed[:10]:
        print(f"  failed: {failure.robot} to {failure.to}: {failure.reason}")
    for violation in monitor.violations[:20]:
        print(
            f"  violation at {violation.time_s:.0f} s: {violation.kind} {violation.robot}: "
            f"{violation.detail}"
        )
    kinds = [v.kind for v in monitor.violations]
    targets = Targets("bench_soak")
    targets.check("collisions", kinds.count("collision"), "collision" not in kinds, "0")
    targets.check("orders past their limit", kinds.count("order"), "order" not in kinds, "0")
    targets.check(
        "band excursions without a failure", kinds.count("band"), "band" not in kinds, "0"
    )
    targets.check("failed orders", len(failed), not failed, "0")
    targets.check("orders submitted", stream.submitted, stream.submitted > 0, "> 0")
    targets.check("backlog at the end", backlog, backlog <= robots, f"<= {robots} (the fleet)")
    targets.check(
        "memory growth after warm-up",
        growth,
        growth < MEMORY_GROWTH_TARGET,
        f"< {MEMORY_GROWTH_TARGET:.0%}",
    )
    return targets.report()


def main(argv: list[str] | None = None) -> int:
    """Parse the arguments and run the soak."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--full", action="store_true", help="the simulated hour")
    parser.add_argument("--minutes", type=float, help="simulated minutes (overrides --full)")
    parser.add_argument("--robots", type=int, default=ROBOTS)
    parser.add_argument("--rate", type=float, default=RATE_PER_HOUR, help="orders per hour")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument(
        "--cold", action="store_true", help="do not warm the leg-field cache before the clock"
    )
    args = parser.parse_args(argv)
    full = args.full or os.environ.get("AURANAV_BENCH_FULL") == "1"
    minutes = (
        args.minutes if args.minutes is not None else (FULL_MINUTES if full else QUICK_MINUTES)
    )
    if not minutes > 0 or args.robots < 1 or not args.rate > 0:
        parser.error("--minutes, --robots and --rate must be > 0")
    with tempfile.TemporaryDirectory(prefix="auranav-soak-") as spill:
        return soak(args.robots, minutes, args.rate, args.seed, Path(spill), warm=not args.cold)


if __name__ == "__main__":
    sys.exit(main())
