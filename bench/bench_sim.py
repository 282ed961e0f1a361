"""Simulator benchmark: cost per step for 1, 5, 20 and 50 robots against a baseline commit.

Run::

    .venv/bin/python bench/bench_sim.py [--baseline PATH]   # a few minutes
    .venv/bin/python bench/bench_sim.py --quick             # fewer steps, for a smoke test

``--baseline PATH`` names a set-up checkout of the baseline commit (default: see
``scenario_runs.baseline_checkout``). This checkout and the baseline run the same measurement,
each in its own child process pinned to the same CPU, alternately (``--rounds`` times); each
figure is the least CPU time per step seen, so the ratio is taken side by side under the same
load.

Scene: a synthetic 5 m x 5 m floor at 2.5 mm/px (2000 x 2000, like the AAL) with a 2 cm black
rounded-rectangle loop of the AAL's size and 21 tags on it; robots spread along the loop, each
driving a small constant circle (v 0.1 m/s, radius 0.15 m), so neighbours see each other on the
ring and sometimes touch (collision policy ``continue``: every contact is reported, none stops a
robot). Default rates and noise. One core (CPU affinity set, OpenCV single-threaded).

Printed per robot count: CPU time per step here and at the baseline, their ratio, the
real-time factor here (simulated s per CPU s) and peak traced memory; then the cost per step of
1 robot against the cost per robot-step at 50, and the scaling exponent ``b`` of cost ~ N^b.

Targets (exit 1 on a miss): 1 robot at most 0.3x the baseline's cost per step; 50 robots no
slower than the baseline (at most 1.05x: the 5 % is the spread of repeated measurements on a
shared machine).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
import tracemalloc
from pathlib import Path

import cv2
import numpy as np

from auranav.fields.grid_frame import GridFrame
from auranav.sim.config import SimConfig
from auranav.sim.floor_map import FloorMap, TagPosition
from auranav.sim.robot_spec import RobotSpec
from auranav.sim.simulator import AmiroSim
from scenario_runs import RESULT_PREFIX, BenchSetupError, Checkout, baseline_checkout, run_script
from targets import Targets

SIZE_M = 5.0
RES_M = 0.0025
LOOP = (0.547, 1.965, 4.448, 3.045)  # x0, y0, x1, y1 of the AAL transit loop centre line
CORNER_M = 0.261


def _loop_points(count: int) -> np.ndarray:
    """Return ``count`` (x, y, heading) poses evenly spaced along the rounded rectangle."""
    x0, y0, x1, y1 = LOOP
    r = CORNER_M
    segments: list[np.ndarray] = []
    straight = [
        ((x0 + r, y0), (x1 - r, y0)),
        ((x1, y0 + r), (x1, y1 - r)),
        ((x1 - r, y1), (x0 + r, y1)),
        ((x0, y1 - r), (x0, y0 + r)),
    ]
    centres = [
        (x1 - r, y0 + r, -np.pi / 2),
        (x1 - r, y1 - r, 0.0),
        (x0 + r, y1 - r, np.pi / 2),
        (x0 + r, y0 + r, np.pi),
    ]
    for (a, b), (cx, cy, start) in zip(straight, centres, strict=True):
        t = np.linspace(0.0, 1.0, 400, endpoint=False)[:, None]
        segments.append(np.asarray(a) + t * (np.asarray(b) - np.asarray(a)))
        phi = start + np.linspace(0.0, np.pi / 2, 100, endpoint=False)
        segments.append(np.stack([cx + r * np.cos(phi), cy + r * np.sin(phi)], axis=1))
    path = np.concatenate(segments)
    step = np.diff(path, axis=0, append=path[:1])
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(step[:, 0], step[:, 1]))[:-1]])
    picks = np.searchsorted(arc, np.linspace(0.0, arc[-1], count, endpoint=False))
    heading = np.arctan2(step[picks, 1], step[picks, 0])
    return np.column_stack([path[picks], heading])


def build_floor() -> tuple[FloorMap, list[TagPosition]]:
    cells = int(round(SIZE_M / RES_M))
    frame = GridFrame(cells, cells, RES_M)
    image = np.full((cells, cells), 255, np.uint8)
    points = _loop_points(2000)[:, :2]
    rc = frame.to_grid(points)
    polyline = np.round(rc[:, ::-1]).astype(np.int32)  # (col, row) for OpenCV
    cv2.polylines(image, [polyline], True, 0, thickness=int(round(0.02 / RES_M)))
    tags = [TagPosition(i, float(x), float(y)) for i, (x, y, _) in enumerate(_loop_points(21))]
    return FloorMap(image, frame), tags


def make_sim(floor: FloorMap, tags: list[TagPosition], count: int, offset: int = 0) -> AmiroSim:
    poses = _loop_points(max(count, 1) + offset)[offset:]
    robots = [RobotSpec(f"amiro{i + offset}", x, y, th) for i, (x, y, th) in enumerate(poses)]
    return AmiroSim(floor, robots, tags=tags, config=SimConfig(on_collision="continue"))


def commands(count: int) -> np.ndarray:
    return np.tile([0.1, 0.1 / 0.15], (count, 1))


def cpu_per_step(floor: FloorMap, tags: list[TagPosition], count: int, steps: int) -> float:
    """CPU seconds per step of one simulator with ``count`` robots (after 20 warm-up steps)."""
    sim = make_sim(floor, tags, count)
    sim.reset(seed=1)
    cmd = commands(count)
    for _ in range(20):
        sim.step(cmd)
    start = time.process_time()
    for _ in range(steps):
        sim.step(cmd)
    return (time.process_time() - start) / steps


def peak_traced_mb(floor: FloorMap, tags: list[TagPosition], count: int, steps: int) -> float:
    tracemalloc.start()
    sim = make_sim(floor, tags, count)
    sim.reset(seed=1)
    cmd = commands(count)
    for _ in range(steps):
        sim.step(cmd)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return peak / 1e6


def worker(counts: list[int], steps: int, repeats: int, cpu: int) -> dict[str, object]:
    """Measure with the auranav on this interpreter's path (the child of one checkout)."""
    os.sched_setaffinity(0, {cpu})
    cv2.setNumThreads(1)
    floor, tags = build_floor()
    costs = {
        str(n): min(cpu_per_step(floor, tags, n, steps) for _ in range(repeats)) for n in counts
    }
    peaks = {str(n): peak_traced_mb(floor, tags, n, 50) for n in counts}
    return {"cost_s": costs, "peak_mb": peaks}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer steps and repeats")
    parser.add_argument("--baseline", metavar="PATH", help="set-up checkout of the baseline")
    parser.add_argument("--rounds", type=int, default=2, help="alternating rounds per checkout")
    parser.add_argument("--worker", metavar="JSON", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        job = json.loads(args.worker)
        print(RESULT_PREFIX + json.dumps(worker(**job)), flush=True)
        return 0
    steps = 300 if args.quick else 1000
    repeats = 2 if args.quick else 3
    counts = [1, 5, 20, 50]
    cpu = min(os.sched_getaffinity(0))
    try:
        head, base = Checkout.current(), baseline_checkout(args.baseline)
    except BenchSetupError as error:
        print(f"bench_sim: {error}", file=sys.stderr)
        return 1
    job = json.dumps({"counts": counts, "steps": steps, "repeats": repeats, "cpu": cpu})
    best: dict[str, dict[int, float]] = {head.label: {}, base.label: {}}
    peaks: dict[int, float] = {}
    from auranav.terminal_progress import tracked  # here: a baseline's worker may lack it

    runs = [checkout for _ in range(max(1, args.rounds)) for checkout in (head, base)]
    for checkout in tracked(runs, label="bench_sim workers"):
        out = run_script(checkout, Path(__file__), ["--worker", job])
        for n in counts:
            cost = float(out["cost_s"][str(n)])
            best[checkout.label][n] = min(best[checkout.label].get(n, cost), cost)
            if checkout is head:
                peaks[n] = float(out["peak_mb"][str(n)])
    rates = SimConfig().rates
    print(
        f"AMiRo simulator benchmark: this checkout {head.label} against {base.label} ({base.root})"
    )
    print(
        f"rates: step {rates.step_s * 1e3:g} ms (floor every step), ring {rates.ring_hz:g} Hz, "
        f"RFID {rates.rfid_hz:g} Hz, tracking fixes {rates.tracking_hz:g} Hz; noise on; "
        f"{SimConfig().ring_rays_per_sensor} rays per ring sensor; floor 2000x2000 px at "
        f"{RES_M * 1e3:g} mm/px; one CPU ({cpu}); {steps} steps per measurement, best of "
        f"{repeats} x {max(1, args.rounds)} rounds, CPU time"
    )
    here, there = best[head.label], best[base.label]
    print(
        f"{'robots':>6} {'us/step':>9} {'baseline us/step':>16} {'ratio':>6} {'RTF (cpu)':>10} "
        f"{'peak MB':>8}"
    )
    for n in counts:
        print(
            f"{n:>6} {here[n] * 1e6:>9.1f} {there[n] * 1e6:>16.1f} {here[n] / there[n]:>6.2f} "
            f"{rates.step_s / here[n]:>9.0f}x {peaks[n]:>8.1f}"
        )
    per_robot_50 = here[50] / 50
    print(
        f"1 robot per step / 50 robots per robot-step: {here[1] * 1e6:.1f} / "
        f"{per_robot_50 * 1e6:.1f} us = {here[1] / per_robot_50:.1f}x "
        f"(baseline {there[1] / (there[50] / 50):.1f}x)"
    )
    slope = np.polyfit(np.log(counts), np.log([here[n] for n in counts]), 1)[0]
    print(f"scaling exponent b (cost ~ N^b) over 1..50: {slope:.2f}")
    targets = Targets("bench_sim")
    one = here[1] / there[1]
    fifty = here[50] / there[50]
    targets.check("1 robot: cost per step / baseline's", one, one <= 0.3, "<= 0.3")
    targets.check("50 robots: cost per step / baseline's", fifty, fifty <= 1.05, "<= 1.05")
    return targets.report()


if __name__ == "__main__":
    raise SystemExit(main())
