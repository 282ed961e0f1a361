"""Simulator benchmark: real-time factor for 1, 5, 20 and 50 robots, all sensors on, no controllers.

Run::

    .venv/bin/python bench/bench_sim.py            # about a minute
    .venv/bin/python bench/bench_sim.py --quick    # fewer repeats, for a smoke test

Scene: a synthetic 5 m x 5 m floor at 2.5 mm/px (2000 x 2000, like the AAL) with a 2 cm black
rounded-rectangle loop of the AAL's size and 21 tags on it; robots spread along the loop, each
driving a small constant circle (v 0.1 m/s, radius 0.15 m), so neighbours see each other on the
ring and sometimes touch (collision policy ``continue``: every contact is reported, none stops a
robot). Default rates and noise. One core (CPU affinity set, OpenCV single-threaded).

Printed per robot count: real-time factor (simulated s per wall s, best of the repeats), cost per
step, the baseline (the same robots as N separate one-robot simulators stepped in a Python loop,
i.e. no vectorisation), the speed-up over it, and peak traced memory; then the scaling exponent
``b`` of cost ~ N^b and the process's peak RSS.
"""

from __future__ import annotations

import argparse
import os
import resource
import time
import tracemalloc

import cv2
import numpy as np

from auranav.fields.grid_frame import GridFrame
from auranav.sim.config import SimConfig
from auranav.sim.floor_map import FloorMap, TagPosition
from auranav.sim.robot_spec import RobotSpec
from auranav.sim.simulator import AmiroSim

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


def time_vectorised(floor: FloorMap, tags: list[TagPosition], count: int, steps: int) -> float:
    sim = make_sim(floor, tags, count)
    sim.reset(seed=1)
    cmd = commands(count)
    start = time.perf_counter()
    for _ in range(steps):
        sim.step(cmd)
    return time.perf_counter() - start


def time_naive(floor: FloorMap, tags: list[TagPosition], count: int, steps: int) -> float:
    """N one-robot simulators stepped one after the other (no vectorisation over robots)."""
    poses = _loop_points(count)
    config = SimConfig(on_collision="continue")
    first = AmiroSim(floor, [RobotSpec("amiro0", *poses[0])], tags=tags, config=config)
    sims = (
        [first]
        + [
            AmiroSim(
                floor,
                [RobotSpec(f"amiro{i}", x, y, th)],
                tags=tags,
                config=config,
                floor_sampler=first.floor_sampler,  # one blurred floor, as the vectorised run
            )
            for i, (x, y, th) in enumerate(poses[1:], start=1)
        ]
    )
    for i, sim in enumerate(sims):
        sim.reset(seed=i)
    cmd = commands(1)
    start = time.perf_counter()
    for _ in range(steps):
        for sim in sims:
            sim.step(cmd)
    return time.perf_counter() - start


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


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer steps and repeats")
    args = parser.parse_args()
    cpu = min(os.sched_getaffinity(0))
    os.sched_setaffinity(0, {cpu})
    cv2.setNumThreads(1)
    steps = 300 if args.quick else 1000
    repeats = 2 if args.quick else 5
    counts = (1, 5, 20, 50)
    floor, tags = build_floor()
    rates = SimConfig().rates
    print(f"AMiRo simulator benchmark (one core: cpu {cpu})")
    print(
        f"rates: step {rates.step_s * 1e3:g} ms (floor every step), ring {rates.ring_hz:g} Hz, "
        f"RFID {rates.rfid_hz:g} Hz, tracking fixes {rates.tracking_hz:g} Hz; noise on; "
        f"{SimConfig().ring_rays_per_sensor} rays per ring sensor; "
        f"floor {floor.image.shape[1]}x{floor.image.shape[0]} px at {RES_M * 1e3:g} mm/px"
    )
    print(f"{steps} steps ({steps * rates.step_s:g} s simulated) per run, best of {repeats}")
    header = (
        f"{'robots':>6} {'RTF':>8} {'us/step':>9} {'naive RTF':>10} {'speed-up':>9} {'peak MB':>8}"
    )
    print(header)
    costs = []
    for count in counts:
        wall = min(time_vectorised(floor, tags, count, steps) for _ in range(repeats))
        naive = min(time_naive(floor, tags, count, steps) for _ in range(max(1, repeats // 2)))
        peak = peak_traced_mb(floor, tags, count, 50)
        simulated = steps * rates.step_s
        costs.append(wall / steps)
        print(
            f"{count:>6} {simulated / wall:>7.1f}x {wall / steps * 1e6:>9.1f} "
            f"{simulated / naive:>9.1f}x {naive / wall:>8.1f}x {peak:>8.1f}"
        )
    slope_all = np.polyfit(np.log(counts), np.log(costs), 1)[0]
    slope_tail = np.polyfit(np.log(counts[1:]), np.log(costs[1:]), 1)[0]
    print(
        f"scaling exponent b (cost ~ N^b): {slope_all:.2f} over 1..50, {slope_tail:.2f} over 5..50"
    )
    rtf = {c: steps * rates.step_s / (cost * steps) for c, cost in zip(counts, costs, strict=True)}
    print(
        f"targets: 5 robots >= 100x: {'met' if rtf[5] >= 100 else 'MISSED'} ({rtf[5]:.0f}x); "
        f"50 robots >= 10x: {'met' if rtf[50] >= 10 else 'MISSED'} ({rtf[50]:.0f}x)"
    )
    print(f"process peak RSS: {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e3:.0f} MB")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
