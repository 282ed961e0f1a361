"""Tracking benchmark: cross-track error of our schemas, the thesis's and the AMiRo PID follower.

In one run, on the same course (the AAL transit loop drawn alone, so the line follower cannot
take a branch) with the same simulator settings (noise on: 3 mm / 0.01 rad tracking fixes at
15 Hz, ring and floor noise, wheel slip), one lap per seed, seeds 1-5:

(a) the ``default`` schema preset at its nominal speed;
(b) the ``thesis`` preset, its move-robot ``speed_scale`` set so its straight-line speed
    (0.05 m/s x 1.5 x 1.5 = 0.1125 m/s at scale 1) equals (a)'s;
(c) the AMiRo ROS floor-sensor PID line follower with its simulation gains (kp 2.1, ki 0.2,
    kd 5) at 0.07 m/s and at (a)'s speed;
(d) the same follower tuned for this simulator at (a)'s speed: the grid kp in {1, 2.1, 4} x
    kd in {2, 5, 10} (ki 0.2), one lap each on seed 101 (not an evaluation seed), budget 9
    laps; the gains with the least mean cross-track error among those that finished the lap.

Cross-track error: the noise-free tracking log against the loop's centre line as drawn (the
layout's rounded rectangle the map is rendered from, not the route graph), time-weighted over
moving samples, after the first 0.3 m. Per controller: mean and spread (sd over seeds) of the
mean error, worst max, mean speed, laps finished.

Targets (exit 1 on a miss): every lap finished (every controller); default preset mean speed
>= 0.1 m/s; default mean error <= 2 mm on every seed; default / thesis <= 0.5 and default <=
the tuned PID's (means over the seeds).

Run: ``.venv/bin/python bench/bench_tracking.py [--quick]`` (quick: 2 seeds, half laps, no grid).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from dataclasses import dataclass, replace

from auranav.scenario.loop_lap import LapResult, LoopCourse, loop_course, run_laps
from auranav.schemas.config import SchemaConfig
from auranav.schemas.line_follower import LineFollowerConfig
from auranav.sim.config import SimConfig
from auranav.terminal_progress import tracked
from targets import Targets

THESIS_STRAIGHT_MPS = 0.05 * 1.5 * 1.5
"""Straight-line speed of the thesis preset at speed_scale 1 (unit x clamp x (1.5 - 0))."""
SEEDS = (1, 2, 3, 4, 5)
TUNING_SEED = 101
KP_GRID = (1.0, 2.1, 4.0)
KD_GRID = (2.0, 5.0, 10.0)
MIN_SPEED_MPS = 0.1
XTE_TARGET_MM = 2.0


@dataclass(frozen=True)
class Controller:
    """One row: how to run it."""

    label: str
    kind: str
    schema_config: SchemaConfig | None = None
    follower: LineFollowerConfig | None = None


def drive(
    controller: Controller, seed: int, laps: float, speed: float, course: LoopCourse
) -> LapResult:
    return run_laps(
        controller.kind,  # type: ignore[arg-type]
        schema_config=controller.schema_config,
        follower_config=controller.follower,
        laps=laps,
        speed_mps=speed if controller.kind == "schemas" else 0.06,
        seed=seed,
        course=course,
        label=controller.label,
    )


def finished(result: LapResult, laps: float) -> bool:
    return result.laps >= laps * 0.999


def tune_pid(speed: float, laps: float, course: LoopCourse) -> tuple[LineFollowerConfig, str]:
    """Grid search of kp x kd on the tuning seed; return the best config and a report line."""
    base = LineFollowerConfig().at_speed(speed)
    tried = []
    grid = [(kp, kd) for kp in KP_GRID for kd in KD_GRID]
    for kp, kd in tracked(grid, label="bench_tracking PID grid"):
        config = replace(base, kp=kp, kd=kd)
        r = drive(Controller("pid", "pid", follower=config), TUNING_SEED, laps, speed, course)
        tried.append((finished(r, laps), r.xte.mean_mm, kp, kd, config))
    done = [t for t in tried if t[0]]
    if not done:
        return base, "grid: no gains finished the lap; the legacy gains stand in"
    best = min(done, key=lambda t: t[1])
    cells = ", ".join(
        f"kp {kp:g} kd {kd:g}: {xte:.2f} mm{'' if ok else ' (lap not finished)'}"
        for ok, xte, kp, kd, _ in tried
    )
    return best[4], f"grid on seed {TUNING_SEED}, mean xte: {cells}"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="2 seeds, half laps, no PID grid")
    args = parser.parse_args()
    laps = 0.5 if args.quick else 1.0
    seeds = SEEDS[:2] if args.quick else SEEDS
    course = loop_course()
    default = SchemaConfig.preset("default")
    speed = default.move_robot.nominal_speed_mps
    scale = speed / THESIS_STRAIGHT_MPS
    thesis = SchemaConfig.preset("thesis")
    thesis = replace(thesis, move_robot=replace(thesis.move_robot, speed_scale=scale))
    start = time.process_time()
    if args.quick:
        tuned, tuning = LineFollowerConfig().at_speed(speed), "quick: no grid (legacy gains)"
    else:
        tuned, tuning = tune_pid(speed, laps, course)
    rows = [
        Controller("default preset", "schemas", default),
        Controller(f"thesis preset, speed_scale {scale:.3f} ({speed:g} m/s)", "schemas", thesis),
        Controller("AMiRo PID, legacy gains, v_nom 0.07 m/s", "pid", follower=LineFollowerConfig()),
        Controller(
            f"AMiRo PID, legacy gains, v_nom {speed:g} m/s",
            "pid",
            follower=LineFollowerConfig().at_speed(speed),
        ),
        Controller(
            f"AMiRo PID, tuned kp {tuned.kp:g} ki {tuned.ki:g} kd {tuned.kd:g}, v_nom {speed:g}",
            "pid",
            follower=tuned,
        ),
    ]
    print(
        f"course: AAL transit loop alone, {course.length_m:.2f} m, {laps:g} lap(s) per seed, "
        f"seeds {', '.join(map(str, seeds))}; error against the drawn centre line (layout); pose "
        "source of the schemas: their preset's perception (default: odometry + 15 Hz fixes "
        "with 3 mm noise; thesis: latest fix); the PID follower uses the floor sensors only; "
        f"sim step {1000 * SimConfig().rates.step_s:g} ms"
    )
    print(f"PID tuning: {tuning}")
    print(
        "| controller | mean xte mm (mean over seeds) | sd | worst seed mean | worst max mm | "
        "mean speed m/s | laps finished |"
    )
    results: dict[str, list[LapResult]] = {}
    for controller in tracked(rows, label="bench_tracking controllers"):
        runs = [drive(controller, seed, laps, speed, course) for seed in seeds]
        results[controller.label] = runs
        means = [r.xte.mean_mm for r in runs]
        print(
            f"| {controller.label} | {statistics.mean(means):.2f} | "
            f"{statistics.pstdev(means):.2f} | {max(means):.2f} | "
            f"{max(r.xte.max_mm for r in runs):.2f} | "
            f"{statistics.mean(r.mean_speed_mps for r in runs):.3f} | "
            f"{sum(finished(r, laps) for r in runs)}/{len(runs)} |",
            flush=True,
        )
    print(f"CPU time {time.process_time() - start:.0f} s")
    targets = Targets("bench_tracking")
    a, b = results[rows[0].label], results[rows[1].label]
    tuned_runs = results[rows[4].label]
    for controller in rows:
        runs = results[controller.label]
        done = sum(finished(r, laps) for r in runs)
        targets.check(
            f"{controller.label}: laps finished", f"{done}/{len(runs)}", done == len(runs), "all"
        )
    slowest = min(r.mean_speed_mps for r in a)
    targets.check(
        "default preset: slowest seed's mean speed, m/s",
        slowest,
        slowest >= MIN_SPEED_MPS,
        f">= {MIN_SPEED_MPS:g}",
    )
    worst = max(r.xte.mean_mm for r in a)
    targets.check(
        "default preset: worst seed's mean xte, mm", worst, worst <= XTE_TARGET_MM, "<= 2"
    )
    mean_a = statistics.mean(r.xte.mean_mm for r in a)
    ratio = mean_a / statistics.mean(r.xte.mean_mm for r in b)
    targets.check("default / thesis mean xte", ratio, ratio <= 0.5, "<= 0.5")
    ratio_pid = mean_a / statistics.mean(r.xte.mean_mm for r in tuned_runs)
    targets.check("default / tuned PID mean xte", ratio_pid, ratio_pid <= 1.0, "<= 1")
    return targets.report()


if __name__ == "__main__":
    sys.exit(main())
