"""Tracking benchmark: cross-track error of our schemas, the thesis's and the AMiRo PID follower.

In one run, on the same course (the AAL transit loop drawn alone, one lap, so the line follower
cannot take a branch) with the same simulator settings (noise on: 3 mm / 0.01 rad tracking
fixes at 15 Hz, ring and floor noise, wheel slip):

(a) the ``default`` schema preset at its nominal speed;
(b) the ``thesis`` preset, its move-robot ``speed_scale`` set so its straight-line speed
    (0.05 m/s x 1.5 x 1.5 = 0.1125 m/s at scale 1) equals (a)'s;
(c) the AMiRo ROS floor-sensor PID line follower at 0.07 m/s and at (a)'s speed.

Cross-track error: noise-free tracking log against the loop's exact centre line, time-weighted
over moving samples, after the first 0.3 m. Then the full stack (simulator, beacon, field cache,
schema controllers, plan sequencers, mission planner) on the AAL with 1, 5 and 20 robots for a
fixed simulated time: real-time factor and peak memory.

Run: ``.venv/bin/python bench/bench_tracking.py [--quick]``.
"""

from __future__ import annotations

import argparse
import resource
import sys
import time
from dataclasses import replace

from auranav.scenario.loop_lap import loop_course, run_laps
from auranav.scenario.runner import FleetRun
from auranav.scenario.spec import load_scenario, with_robot_count
from auranav.schemas.config import SchemaConfig
from auranav.schemas.line_follower import LineFollowerConfig

THESIS_STRAIGHT_MPS = 0.05 * 1.5 * 1.5
"""Straight-line speed of the thesis preset at speed_scale 1 (unit x clamp x (1.5 - 0))."""


def peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="half a lap, 10 s fleet runs")
    parser.add_argument("--fleet-s", type=float, default=30.0, help="simulated s per fleet run")
    args = parser.parse_args()
    laps = 0.5 if args.quick else 1.0
    fleet_s = 10.0 if args.quick else args.fleet_s
    course = loop_course()
    default = SchemaConfig.preset("default")
    speed = default.move_robot.nominal_speed_mps
    scale = speed / THESIS_STRAIGHT_MPS
    thesis = SchemaConfig.preset("thesis")
    thesis = replace(thesis, move_robot=replace(thesis.move_robot, speed_scale=scale))
    runs = [
        ("default preset", "schemas", default, None),
        (
            f"thesis preset, speed_scale {scale:.3f} (raised to {speed:g} m/s)",
            "schemas",
            thesis,
            None,
        ),
        ("AMiRo PID line follower, v_nom 0.07 m/s", "pid", None, LineFollowerConfig()),
        (
            f"AMiRo PID line follower, v_nom {speed:g} m/s",
            "pid",
            None,
            LineFollowerConfig().at_speed(speed),
        ),
    ]
    print(
        f"course: AAL transit loop alone, {course.length_m:.2f} m, {laps:g} lap(s); pose "
        "source of the schemas: their preset's perception (default: odometry + 15 Hz fixes "
        "with 3 mm noise; thesis: latest fix); the PID follower uses the floor sensors only"
    )
    print(
        f"{'controller':58s} {'speed m/s':>9s} {'xte mean mm':>11s} {'xte max mm':>10s} "
        f"{'wall s':>7s}"
    )
    results = {}
    for label, kind, schema_config, follower in runs:
        r = run_laps(
            kind,
            schema_config=schema_config,
            follower_config=follower,
            laps=laps,
            speed_mps=speed if kind == "schemas" else 0.06,
            course=course,
            label=label,
        )
        results[label] = r
        print(
            f"{label:58s} {r.mean_speed_mps:9.3f} {r.xte.mean_mm:11.2f} {r.xte.max_mm:10.2f} "
            f"{r.timing.wall_time_s:7.1f}",
            flush=True,
        )
    a, b = results[runs[0][0]], results[runs[1][0]]
    c = [results[runs[2][0]], results[runs[3][0]]]
    print(
        f"default / thesis mean xte: {a.xte.mean_mm / b.xte.mean_mm:.2f} (target <= 0.5); "
        f"default / best PID: {a.xte.mean_mm / min(x.xte.mean_mm for x in c):.2f} "
        "(target <= 1)"
    )
    print(
        f"\nfull stack on the AAL, {fleet_s:g} s simulated each (sim step 10 ms; move-robot, "
        "move-to-target, stay-on-path 100 Hz; wait-for-obstacle 25 Hz; plan sequencer and "
        "mission planner 10 Hz):"
    )
    print(f"{'robots':>6s} {'wall s':>7s} {'real-time x':>11s} {'peak MB':>8s}")
    base = load_scenario("default")
    for n in (1, 5, 20):
        scenario = replace(with_robot_count(base, n), time_limit_s=fleet_s)
        start = time.perf_counter()
        summary = FleetRun(scenario).run()
        wall = time.perf_counter() - start
        print(f"{n:6d} {wall:7.1f} {summary.real_time_factor:11.1f} {peak_mb():8.0f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
