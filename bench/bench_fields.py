"""Benchmark: both path fields of the AAL transit loop against a brute force of the original method.

Fast path (timed end to end, best of 5, on one core: the process is pinned to one CPU and
OpenCV limited to one thread): read transit.png, line mask, path analysis, along-path field,
toward-path field.

Reference (the original method, vectorised with numpy in chunks): for every white pixel the
distance to every dyed pixel, keeping the nearest: blue and red contour for the along field,
the centre line for the toward field. It is far too slow to run on every pixel, so it is timed
on a random sample of white pixels (fixed seed) and extrapolated to all of them; the output says
so and gives its distance evaluations per second.

Two configurations: the thesis's (the original's tolerance band of +-0.25 m, used here for the
corridor and the band: this is the comparison with the original method, and the targets apply
to it) and our default (+-0.05 m, shown for information with the same checks). Every target
line says PASS or FAIL; the exit code is 0 either way.

Data: $AURANAV_AAL_DATA or ../shared/data/aal relative to the repository (GPL-3.0 reference
data, read only). Run: .venv/bin/python bench/bench_fields.py
"""

from __future__ import annotations

import os
import resource
import sys
import time
import tracemalloc
from pathlib import Path

import cv2
import numpy as np

from auranav.fields.path_fields import (
    along_path_field,
    dye_contours,
    nearest_feature,
    oriented_shape,
    toward_path_field,
)
from auranav.fields.path_image import line_mask, read_path_image
from auranav.fields.path_shape import analyse_path

RESOLUTION_M = 0.0025
THESIS_WIDTH_M = 0.25
"""Half-width of the original's tolerance band (DESIGN.md section 4): corridor and band."""
DEFAULT_WIDTH_M = 0.05
"""Our default corridor and band half-width."""
SAMPLE = 1500
REPEATS = 5
BRUTE_REPEATS = 3
TARGET_RATIO = 100.0
TARGET_S = 1.0


def find_transit() -> Path | None:
    repo = Path(__file__).resolve().parents[1]
    for root in (os.environ.get("AURANAV_AAL_DATA", ""), str(repo.parent / "shared/data/aal")):
        if root and (Path(root) / "aal" / "transit.png").is_file():
            return Path(root) / "aal" / "transit.png"
    return None


def both_fields(image_path: Path, width_m: float):
    mask = line_mask(read_path_image(image_path))
    shape = analyse_path(mask, resolution_m=RESOLUTION_M)
    along = along_path_field(
        mask, resolution_m=RESOLUTION_M, direction="ccw", corridor_m=width_m, shape=shape
    )
    toward = toward_path_field(mask, resolution_m=RESOLUTION_M, band_m=width_m, shape=shape)
    return mask, shape, along, toward


def best_time(image_path: Path, width_m: float) -> tuple[float, list[float], tuple]:
    times = []
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        result = both_fields(image_path, width_m)
        times.append(time.perf_counter() - t0)
    return min(times), times, result


def brute_force_seconds(
    shape, toward_mask: np.ndarray, width_m: float, rng: np.random.Generator
) -> tuple[float, float, list[str]]:
    """Extrapolated time of the original method, its evaluations per second, report lines."""
    oriented = oriented_shape(shape, direction="ccw")
    h, w = shape.frame.shape
    corridor, blue, red = dye_contours(
        oriented, corridor_px=width_m / RESOLUTION_M, window=(0, 0, h, w)
    )
    centre = np.zeros((h, w), bool)
    rc = np.rint(shape.centre_px).astype(int)
    centre[rc[:, 0], rc[:, 1]] = True
    total_s = 0.0
    evaluations = 0
    spent_s = 0.0
    lines = []
    for name, white, colours in (
        ("along", corridor, (blue, red)),
        ("toward", toward_mask, (centre,)),
    ):
        q = np.argwhere(white)
        pick = q[rng.choice(len(q), size=min(SAMPLE, len(q)), replace=False)]
        spent = float("inf")
        for _ in range(BRUTE_REPEATS):  # the least disturbed of a few runs, like the fast path
            t0 = time.perf_counter()
            for colour in colours:
                nearest_feature(colour, pick, method="brute")
            spent = min(spent, time.perf_counter() - t0)
        n_features = sum(int(c.sum()) for c in colours)
        evaluations += len(pick) * n_features
        spent_s += spent
        extrapolated = spent / len(pick) * len(q)
        total_s += extrapolated
        lines.append(
            f"    {name:6s}: {len(q)} white px x {n_features} dyed px = "
            f"{len(q) * n_features:.3g} distance evaluations; a sample of {len(pick)} px took "
            f"{spent:.3f} s (best of {BRUTE_REPEATS}) -> extrapolated {extrapolated:.1f} s"
        )
    return total_s, evaluations / spent_s, lines


def pin_to_one_core() -> str:
    """Pin this process to one CPU (Linux); return a phrase saying which."""
    if not hasattr(os, "sched_setaffinity"):
        return "one OpenCV thread (CPU pinning unavailable)"
    cpu = min(os.sched_getaffinity(0))
    os.sched_setaffinity(0, {cpu})
    return f"pinned to CPU {cpu}, one OpenCV thread"


def verdict(ok: bool) -> str:
    return "PASS" if ok else "FAIL"


def main() -> int:
    path = find_transit()
    if path is None:
        print(
            "bench_fields: skipped, transit.png not found (set AURANAV_AAL_DATA to shared/data/aal)"
        )
        return 0
    cv2.setNumThreads(1)
    core = pin_to_one_core()
    rng = np.random.default_rng(20180901)
    print(f"bench_fields: both fields of {path.name} (2000x2000 px, {RESOLUTION_M} m/px); {core}")
    print(
        "  brute-force reference = the original method (nearest dyed pixel of every white "
        "pixel, numpy in chunks), timed on a random sample of white pixels and extrapolated"
    )
    configurations = (
        (
            "thesis: the original's tolerance band; THE comparison with the original method, "
            "targets apply",
            THESIS_WIDTH_M,
            True,
        ),
        ("our default: for information, same checks", DEFAULT_WIDTH_M, False),
    )
    summary = []
    for label, width_m, binding in configurations:
        fast_s, times, (mask, shape, along, toward) = best_time(path, width_m)
        tracemalloc.start()
        both_fields(path, width_m)
        _, peak_bytes = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        brute_s, rate, lines = brute_force_seconds(shape, toward.mask, width_m, rng)
        ratio = brute_s / fast_s
        print(f"  corridor and band half-width {width_m} m ({label}):")
        print(
            f"    fast, end to end (read, mask, shape, along, toward): {fast_s:.3f} s "
            f"(best of {REPEATS}: {', '.join(f'{t:.3f}' for t in times)}); "
            f"peak {peak_bytes / 1e6:.0f} MB traced (numpy/OpenCV arrays)"
        )
        for line in lines:
            print(line)
        print(f"    brute force: {rate:.3g} distance evaluations per second")
        print(f"    ratio: {brute_s:.1f} s / {fast_s:.3f} s = {ratio:.0f}x")
        tag = "" if binding else " (information)"
        print(
            f"    target ratio >= {TARGET_RATIO:.0f}x{tag}: {ratio:.0f}x "
            f"{verdict(ratio >= TARGET_RATIO)}"
        )
        print(
            f"    target both fields < {TARGET_S:.0f} s end to end on one core{tag}: "
            f"{fast_s:.3f} s {verdict(fast_s < TARGET_S)}"
        )
        if binding:
            summary.append((ratio >= TARGET_RATIO) and (fast_s < TARGET_S))
    rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"  process max RSS {rss_mb:.0f} MB")
    print(
        f"  targets at the thesis widths (the comparison with the original method): "
        f"{verdict(all(summary))}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
