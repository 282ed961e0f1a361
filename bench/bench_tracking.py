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
schema controllers, plan sequencers, mission planner, traffic manager) on the AAL with 1, 5, 10
and 20 robots of the default scenario for a fixed simulated time: real-time factor (simulated
seconds per wall second of the run; "cpu x" divides by the process's CPU time instead, the
figure to read on a machine shared with other work), the control rates as scheduled on the
executor, how many robots started an order (a fleet run is cut at a fixed time, so open orders
fail then: that is expected, and their log lines are silenced here), the worst mean cross-track
error of a started order and the process's peak memory so far.

Run: ``.venv/bin/python bench/bench_tracking.py [--quick]``.
"""

from __future__ import annotations

import argparse
import logging
import math
import resource
import sys
import time
from dataclasses import replace

from auranav.scenario.loop_lap import loop_course, run_laps
from auranav.scenario.runner import FleetRun
from auranav.scenario.spec import load_scenario, with_robot_count
from auranav.schemas.config import SchemaConfig
from auranav.schemas.controller import FEEDBACK_PERIOD_S
from auranav.schemas.line_follower import LineFollowerConfig
from auranav.sim.config import SimConfig

THESIS_STRAIGHT_MPS = 0.05 * 1.5 * 1.5
"""Straight-line speed of the thesis preset at speed_scale 1 (unit x clamp x (1.5 - 0))."""


def peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def verdict(ok: bool) -> str:
    return "PASS" if ok else "FAIL"


def scheduled_rates(run: FleetRun) -> str:
    """Return the tick rates of the first robot's jobs and the shared jobs, as scheduled."""
    robot = run.scenario.robots[0].name
    rates: dict[str, float] = {}
    for job in run.rig.executor.jobs:
        name = job.name.removeprefix(f"{robot}/")
        if "/" in name or name in rates:
            continue  # another robot's job
        rates[name] = float(job.rate_hz)
    return ", ".join(f"{name} {hz:g} Hz" for name, hz in rates.items())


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
    for name, cfg in (("default", default), ("thesis", thesis)):
        print(
            f"{name} preset rates: move-robot {1 / cfg.move_robot.period_s:g} Hz, move-to-target "
            f"{1 / cfg.move_to_target.period_s:g} Hz, stay-on-path "
            f"{1 / cfg.stay_on_path.period_s:g} Hz; sim step {1000 * SimConfig().rates.step_s:g} ms"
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
    thesis_ratio = a.xte.mean_mm / b.xte.mean_mm
    pid_ratio = a.xte.mean_mm / min(x.xte.mean_mm for x in c)
    print(
        f"default mean xte {a.xte.mean_mm:.2f} mm (target <= 2: {verdict(a.xte.mean_mm <= 2.0)}); "
        f"default / thesis: {thesis_ratio:.2f} (target <= 0.5: {verdict(thesis_ratio <= 0.5)}); "
        f"default / best PID: {pid_ratio:.2f} (target <= 1: {verdict(pid_ratio <= 1.0)})"
    )
    base = load_scenario("default")
    logging.getLogger("auranav").setLevel(logging.ERROR)  # time-limit failures are expected
    header = False
    for n in (1, 5, 10, 20):
        scenario = replace(with_robot_count(base, n), time_limit_s=fleet_s)
        run = FleetRun(scenario)
        if not header:
            print(
                f"\nfull stack on the AAL (default scenario), {fleet_s:g} s simulated each; "
                f"rates as scheduled: {scheduled_rates(run)} (per robot: schemas, plan "
                "sequencer, escape; shared: sim = one simulator step + sensor publishing; schema "
                f"action feedback at most {1 / FEEDBACK_PERIOD_S:g} Hz)"
            )
            print(
                f"{'robots':>6s} {'wall s':>7s} {'real-time x':>11s} {'cpu x':>6s} {'target':>13s} "
                f"{'robots with an order':>20s} {'orders done':>11s} "
                f"{'worst order xte mm':>18s} {'peak MB':>8s}"
            )
            header = True
        start, start_cpu = time.perf_counter(), time.process_time()
        summary = run.run()
        wall = time.perf_counter() - start
        cpu_rtf = summary.sim_time_s / (time.process_time() - start_cpu)
        started = {o.robot for o in summary.orders if math.isfinite(o.start_s)}
        done = sum(o.status == "succeeded" for o in summary.orders)
        goal = {5: 20.0, 10: 10.0}.get(n)
        rtf = summary.real_time_factor
        target = f">= {goal:g} {verdict(rtf >= goal)}" if goal else ""
        # mean cross-track error of each started order (also those cut by the time limit)
        xte = [o.mean_xte_mm for o in summary.orders if math.isfinite(o.mean_xte_mm)]
        worst = f"{max(xte):.2f} {verdict(max(xte) <= 2.0)}" if xte else "-"
        print(
            f"{n:6d} {wall:7.1f} {rtf:11.1f} {cpu_rtf:6.1f} {target:>13s} "
            f"{len(started):>14d} of {n:<3d} {done:11d} {worst:>18s} {peak_mb():8.0f}",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
