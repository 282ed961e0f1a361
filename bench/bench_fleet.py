"""Dense fleets (issue 10): every order done, no collision, no deadlock, at every fleet size.

Full runs (until every order has ended, not a fixed window) of the default scenario on the
Assembly Line with ``--robots`` N and the generator's orders (a round of four per robot), seeds
1-3 each, and 5 robots on the built-in oval (``bench/scenarios/oval_fleet.yaml``, a round of two
each). Per run: orders succeeded, collisions, wait-for cycles (detected / resolved /
unresolved), worst per-order mean cross-track error, passes (count, largest offset), fleet
throughput in orders per hour of simulated time. Targets per run: every order succeeds, 0
collisions, 0 unresolved wait-for cycles, worst per-order mean cross-track error <= 2.5 mm.
The throughput curve (orders per hour against robot count, mean and spread over the seeds) is
printed and drawn to a PNG.

``make bench`` runs the short rows (1, 3, 5 robots and the oval); ``--full`` adds 10, 15 and
20 robots (long: a 20-robot run is an hour of CPU or more on a loaded machine). Runs go through
``bench/scenario_runs.py`` (each in its own interpreter, shared with the other benchmarks via
``$AURANAV_BENCH_RUNS``), ``--jobs`` of them at a time.

Usage::

    nice -n 10 .venv/bin/python bench/bench_fleet.py [--full] [--robots 10,15] [--seeds 1,2,3]
        [--jobs 2] [--png bench/out/fleet_throughput.png]
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from auranav.terminal_progress import tracked  # noqa: E402
from scenario_runs import BenchSetupError, Checkout, RunResult, RunSpec, run_scenario  # noqa: E402
from targets import Targets  # noqa: E402

SHORT_ROBOTS = (1, 3, 5)
FULL_ROBOTS = (10, 15, 20)
SEEDS = (1, 2, 3)
XTE_TARGET_MM = 2.5
OVAL = str(Path(__file__).resolve().parent / "scenarios" / "oval_fleet.yaml")
OVAL_ROBOTS = 5


@dataclass(frozen=True)
class Row:
    """One benchmark run and what it measured (``result`` None when the run failed)."""

    world: str
    robots: int
    seed: int
    result: RunResult | None
    error: str = ""

    def figures(self) -> dict[str, float | int | str]:
        """Return the table's cells."""
        r = self.result
        if r is None:
            return {"error": self.error}
        fleet = r.fleet
        deadlocks = fleet.get("deadlocks", {})
        passes = fleet.get("passes", {})
        means = [o.mean_xte_mm for o in r.orders if o.mean_xte_mm is not None]
        return {
            "ok": r.succeeded,
            "orders": len(r.orders),
            "collisions": r.collisions,
            "detected": int(deadlocks.get("detected", 0)),
            "resolved": int(deadlocks.get("resolved", 0)),
            "unresolved": int(deadlocks.get("unresolved", 0)) + int(deadlocks.get("open", 0)),
            "xte": max(means) if means else math.nan,
            "passes": int(passes.get("count", 0)),
            "offset": float(passes.get("largest_offset_m") or 0.0),
            "throughput": float(fleet.get("throughput_orders_per_h") or math.nan),
            "sim_s": r.sim_time_s,
            "wall_s": r.wall_s,
            "cpu_s": r.cpu_s,
            "rss": r.peak_rss_mb,
        }


def _specs(robots: list[int], seeds: list[int], oval: bool) -> list[tuple[str, RunSpec]]:
    specs = [("aal", RunSpec("default", robots=n, seed=s)) for n in robots for s in seeds]
    if oval:
        specs += [("oval", RunSpec(OVAL, robots=OVAL_ROBOTS, seed=s)) for s in seeds]
    return specs


def _run(world: str, spec: RunSpec, checkout: Checkout, timeout_s: float) -> Row:
    assert spec.robots is not None and spec.seed is not None
    try:
        result = run_scenario(spec, checkout, timeout_s=timeout_s)
    except BenchSetupError as error:
        return Row(world, spec.robots, spec.seed, None, str(error))
    row = Row(world, spec.robots, spec.seed, result)
    _print_row(row)
    for order in result.orders:
        if order.status != "succeeded":
            why = order.reason or "no reason given"
            print(f"    {order.robot} -> {order.to}: {order.status}: {why}", flush=True)
    for order in result.orders:
        if order.mean_xte_mm is not None and order.mean_xte_mm > XTE_TARGET_MM:
            print(
                f"    {order.robot} -> {order.to}: mean xte {order.mean_xte_mm:.2f} mm "
                f"(max {order.max_xte_mm or 0.0:.0f} mm), above {XTE_TARGET_MM} mm",
                flush=True,
            )
    return row


HEADER = (
    f"{'world':5} {'robots':>6} {'seed':>4} {'orders ok':>10} {'coll':>4} "
    f"{'cycles det/res/unres':>20} {'worst xte mm':>12} {'passes':>6} {'max off mm':>10} "
    f"{'orders/h':>8} {'sim s':>7} {'wall s':>7} {'MB':>5}"
)


def _print_row(row: Row) -> None:
    f = row.figures()
    if "error" in f:
        print(f"{row.world:5} {row.robots:>6} {row.seed:>4}  run failed: {f['error']}", flush=True)
        return
    cycles = f"{f['detected']}/{f['resolved']}/{f['unresolved']}"
    print(
        f"{row.world:5} {row.robots:>6} {row.seed:>4} {f['ok']:>4}/{f['orders']:<5} "
        f"{f['collisions']:>4} {cycles:>20} {f['xte']:>12.2f} {f['passes']:>6} "
        f"{1000 * float(f['offset']):>10.0f} {f['throughput']:>8.1f} {f['sim_s']:>7.0f} "
        f"{f['wall_s']:>7.0f} {f['rss']:>5.0f}",
        flush=True,
    )


def _curve(rows: list[Row]) -> dict[tuple[str, int], tuple[float, float, float]]:
    """Return (world, robots) -> (mean, min, max) throughput over the seeds that ran."""
    out: dict[tuple[str, int], tuple[float, float, float]] = {}
    keys = sorted({(r.world, r.robots) for r in rows})
    for key in keys:
        values = [
            float(r.figures()["throughput"])
            for r in rows
            if (r.world, r.robots) == key and r.result is not None
        ]
        values = [v for v in values if math.isfinite(v)]
        if values:
            out[key] = (statistics.fmean(values), min(values), max(values))
    return out


def _draw(curve: dict[tuple[str, int], tuple[float, float, float]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from auranav.files import atomic_write

    fig, ax = plt.subplots(figsize=(6, 4))
    for world, marker in (("aal", "o-"), ("oval", "s")):
        points = sorted((n, v) for (w, n), v in curve.items() if w == world)
        if not points:
            continue
        xs = [n for n, _ in points]
        mean = [v[0] for _, v in points]
        low = [v[0] - v[1] for _, v in points]
        high = [v[2] - v[0] for _, v in points]
        ax.errorbar(xs, mean, yerr=[low, high], fmt=marker, capsize=4, label=world)
    ax.set_xlabel("robots")
    ax.set_ylabel("orders succeeded per hour (simulated)")
    ax.set_title("fleet throughput (mean, min-max over seeds)")
    ax.grid(True, alpha=0.3)
    ax.legend()
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(path, lambda temp: fig.savefig(temp, format="png", dpi=100))
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    """Run the rows, print the table and the curve, draw the PNG; 1 on a missed target."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--full", action="store_true", help="also 10, 15 and 20 robots")
    parser.add_argument("--robots", help="comma-separated robot counts (instead of the rows)")
    parser.add_argument("--seeds", default=",".join(map(str, SEEDS)), help="comma-separated")
    parser.add_argument("--no-oval", action="store_true", help="leave out the oval rows")
    parser.add_argument("--jobs", type=int, default=1, help="runs at a time")
    parser.add_argument("--timeout", type=float, default=4 * 3600.0, help="per run, wall s")
    parser.add_argument(
        "--png", default=str(Path(__file__).resolve().parent / "out" / "fleet_throughput.png")
    )
    args = parser.parse_args(argv)
    try:
        robots = (
            [int(n) for n in args.robots.split(",")]
            if args.robots
            else [*SHORT_ROBOTS, *(FULL_ROBOTS if args.full else ())]
        )
        seeds = [int(s) for s in args.seeds.split(",")]
    except ValueError:
        parser.error(f"--robots and --seeds take integers, got {args.robots!r}, {args.seeds!r}")
    if args.jobs < 1 or any(n < 1 for n in robots):
        parser.error("--jobs and robot counts must be >= 1")
    checkout = Checkout.current()
    specs = _specs(robots, seeds, not args.no_oval)
    print(f"bench_fleet: {len(specs)} full runs of {checkout.commit}, {args.jobs} at a time")
    print(HEADER, flush=True)
    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        runs = pool.map(lambda ws: _run(ws[0], ws[1], checkout, args.timeout), specs)
        rows = list(tracked(runs, label="bench_fleet runs", total=len(specs)))
    print("\nall rows:")
    print(HEADER)
    for row in rows:
        _print_row(row)
    targets = Targets("bench_fleet")
    for row in rows:
        f = row.figures()
        label = f"{row.world} {row.robots} robots seed {row.seed}"
        if "error" in f:
            targets.check(f"{label}: run", "failed", False, "completes")
            continue
        targets.check(f"{label}: orders", f"{f['ok']}/{f['orders']}", f["ok"] == f["orders"], "all")
        targets.check(f"{label}: collisions", int(f["collisions"]), f["collisions"] == 0, "0")
        targets.check(
            f"{label}: unresolved wait-for cycles",
            int(f["unresolved"]),
            f["unresolved"] == 0,
            f"0 ({f['detected']} detected, {f['resolved']} resolved)",
        )
        xte = float(f["xte"])
        targets.check(
            f"{label}: worst mean xte mm", xte, xte <= XTE_TARGET_MM, f"<= {XTE_TARGET_MM}"
        )
    curve = _curve(rows)
    print("\nthroughput (orders succeeded per simulated hour), mean [min, max] over seeds:")
    for (world, n), (mean, low, high) in sorted(curve.items()):
        print(f"  {world:5} {n:>3} robots: {mean:7.1f} [{low:.1f}, {high:.1f}]")
    if curve:
        png = Path(args.png)
        _draw(curve, png)
        print(f"wrote {png}")
    return targets.report()


if __name__ == "__main__":
    sys.exit(main())
