"""Generated worlds: how many pass ``world check`` and route, how fast the check is, fleets.

Rows (targets of issue 11):

1. Over ``--count`` (200) layouts of :mod:`auranav.world.generate` (the family's own random
   resolutions and line widths): the share that passes ``world check`` (route graph, switch
   tags) and routes every ordered pair of stations. Target 100 %. The draws the generator
   rejected (outside its family) are printed beside it.
2. ``auranav world check`` time of a fresh process on ``--timed`` (10) layouts rendered to PNG
   maps of at least 1000x1000 px, as a ratio to a fresh process that reads the same PNG and
   computes one exact Euclidean distance transform of it (scipy); median and worst. Target
   <= 3. Each of the two is timed ``--repeat`` (3) times, alternating, and the fastest run
   counts (the machine is shared: the slowest runs measure the other jobs, not the check).
3. (``--full``) the fleet on ``--fleet`` (20) layouts: 3 robots, a round of orders each (every
   other station), the whole stack: every order succeeds, no collision, worst mean cross-track
   error <= 3 mm (noise-free tracking log; controllers on fused odometry + 3 mm fixes).

Usage: ``python bench/bench_worlds.py [--count N] [--timed N] [--repeat N] [--full [--fleet N]]``.
"""

from __future__ import annotations

import argparse
import math
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml
from PIL import Image

from auranav.terminal_progress import tracked
from auranav.world.generate import GeneratedLayout, generate_layouts
from auranav.world.route_graph import build_route_graph
from auranav.world.routes import route
from targets import Targets

EDT_SCRIPT = (
    "import sys, numpy as np; from PIL import Image; from scipy import ndimage; "
    "a = np.asarray(Image.open(sys.argv[1]).convert('L')) < 128; "
    "d = ndimage.distance_transform_edt(~a); print(float(d.max()))"
)


def _passes(layout: GeneratedLayout) -> str | None:
    """None when the layout checks and routes every pair, else the reason."""
    try:
        world = layout.world()
        graph = build_route_graph(world)
        for a in world.stations:
            for b in world.stations:
                route(graph, a, b)
    except Exception as error:  # noqa: BLE001 - every failure is a row of the report
        return f"{type(error).__name__}: {error}"
    return None


def _write_png_world(layout: GeneratedLayout, folder: Path, min_px: int) -> Path:
    """Render the layout to a PNG map of at least ``min_px`` per side; write its world file."""
    from auranav.world.render import layout_frame, render_layout

    w_m, h_m = layout.layout.size_m
    res = min(layout.resolution_m, w_m / min_px, h_m / min_px)
    frame = layout_frame(layout.layout, res)
    image = render_layout(layout.layout, frame)
    png = folder / f"{layout.name}.png"
    Image.fromarray(image).save(png)
    spec = layout.spec()
    spec.pop("layout")
    spec["map"] = {"image": png.name, "resolution": res, "origin": [0.0, 0.0]}
    path = folder / f"{layout.name}.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return path


def _wall(cmd: list[str]) -> float:
    start = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True)
    took = time.perf_counter() - start
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed: {done.stderr.strip().splitlines()[-1:]}")
    return took


def _fleet_row(layouts: list[GeneratedLayout], folder: Path, targets: Targets) -> None:
    from auranav.scenario.generated import generated_scenario
    from auranav.scenario.runner import FleetRun

    worst_xte = 0.0
    all_done = True
    collisions = 0
    for layout in tracked(layouts, label="bench_worlds fleet row"):
        scenario = generated_scenario(layout, folder, robots=3)
        summary = FleetRun(scenario).run()
        ok = sum(1 for o in summary.orders if o.status == "succeeded")
        xte = max((o.mean_xte_mm for o in summary.orders), default=float("nan"))
        worst_xte = max(worst_xte, xte)
        all_done &= ok == len(summary.orders) and len(summary.orders) > 0
        collisions += summary.collisions
        print(
            f"  {layout.name} ({layout.shape}, {layout.side_loops} side loops, {layout.spurs} "
            f"spurs): {ok}/{len(summary.orders)} orders, {summary.collisions} collisions, "
            f"worst mean xte {xte:.2f} mm",
            flush=True,
        )
    targets.check(f"fleet on {len(layouts)} layouts: every order", str(all_done), all_done, "True")
    targets.check("fleet: collisions", float(collisions), collisions == 0, "0")
    targets.check("fleet: worst mean xte (mm)", worst_xte, worst_xte <= 3.0, "<= 3")


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark; return 1 when a target is missed."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=200, help="layouts checked and routed")
    parser.add_argument("--timed", type=int, default=10, help="layouts timed against an EDT")
    parser.add_argument("--repeat", type=int, default=3, help="timings per process (fastest)")
    parser.add_argument("--full", action="store_true", help="also run the fleet row")
    parser.add_argument("--fleet", type=int, default=20, help="layouts of the fleet row")
    parser.add_argument("--seed", type=int, default=0, help="first generator seed")
    args = parser.parse_args(argv)
    targets = Targets("bench_worlds")
    layouts, rejected = generate_layouts(args.count, seed=args.seed)
    checked = tracked(layouts, label="bench_worlds check + routes")
    failures = [(lay, why) for lay in checked if (why := _passes(lay)) is not None]
    for lay, why in failures:
        print(f"  {lay.name} ({lay.shape}): {why}")
    share = 100.0 * (len(layouts) - len(failures)) / max(len(layouts), 1)
    print(
        f"generated {len(layouts)} layouts (seeds from {args.seed}; {rejected} draws rejected "
        "outside the family)"
    )
    targets.check(
        f"world check + every pair routes, {len(layouts)} layouts (%)", share, share == 100.0, "100"
    )
    with tempfile.TemporaryDirectory(prefix="bench_worlds_") as tmp:
        folder = Path(tmp)
        ratios = []
        for layout in tracked(layouts[: args.timed], label="bench_worlds timed"):
            world_file = _write_png_world(layout, folder, 1000)
            png = folder / f"{layout.name}.png"
            shape = np.asarray(Image.open(png)).shape
            check_cmd = [sys.executable, "-m", "auranav.cli", "world", "check", str(world_file)]
            edt_cmd = [sys.executable, "-c", EDT_SCRIPT, str(png)]
            check, edt = math.inf, math.inf
            for _ in range(max(args.repeat, 1)):
                check = min(check, _wall(check_cmd))
                edt = min(edt, _wall(edt_cmd))
            ratios.append(check / edt)
            print(
                f"  {layout.name}: {shape[1]}x{shape[0]} px, world check {check:.2f} s, "
                f"EDT {edt:.2f} s, ratio {check / edt:.2f}",
                flush=True,
            )
        if ratios:
            targets.check(
                "world check / EDT, median",
                statistics.median(ratios),
                statistics.median(ratios) <= 3,
                "<= 3",
            )
            targets.check("world check / EDT, worst", max(ratios), max(ratios) <= 3, "<= 3")
        if args.full:
            _fleet_row(layouts[: args.fleet], folder, targets)
    return targets.report()


if __name__ == "__main__":
    sys.exit(main())
