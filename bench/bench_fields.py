"""Benchmark: both path fields of the AAL transit loop against a brute force of the original method.

Fast path (timed end to end, best of 5, on one core: the process is pinned to one CPU and
OpenCV limited to one thread; every time in this benchmark is the process's CPU time, so the
figures hold on a machine shared with other work): read transit.png, line mask, path analysis,
along-path field, toward-path field.

Reference (the original method, as fast as numpy does it): for every white pixel the distance
to every dyed pixel, keeping the nearest: blue and red contour for the along field, the centre
line for the toward field. The search is cache-blocked (blocks of 128 queries x 1024 features,
float32 temporaries in preallocated buffers, exact for pixel coordinates) with a running
minimum: the same O(queries x features) work as the original, none of it wasted on memory
traffic. It is far too slow to run on every pixel, so it is timed on a random sample of white
pixels (fixed seed) and extrapolated to all of them; the output says so and gives its distance
evaluations per second.

Three half-widths of corridor and band, each with the targets (>= 100x the brute force, both
fields < 1 s end to end): the thesis's +-0.25 m tolerance band, the CLI's default +-0.05 m and
the legs' 0.15 m loop band. Every target line says PASS or FAIL; a miss exits 1.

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
    oriented_shape,
    toward_path_field,
)
from auranav.fields.path_image import line_mask, read_path_image
from auranav.fields.path_shape import analyse_path
from auranav.terminal_progress import tracked
from targets import Targets


def blocked_nearest(features: np.ndarray, query_rc: np.ndarray) -> np.ndarray:
    """Nearest feature pixel of each query pixel by exhaustive search, cache-blocked, float32.

    Parameters
    ----------
    features : (H, W) bool array
        The dyed pixels.
    query_rc : (M, 2) int array
        Query pixels (row, col).

    Returns
    -------
    (M,) int array
        Index into ``np.argwhere(features)`` of each query's nearest feature.
    """
    f = np.argwhere(features).astype(np.float32)
    fr, fc = np.ascontiguousarray(f[:, 0]), np.ascontiguousarray(f[:, 1])
    q = query_rc.astype(np.float32)
    out = np.empty(q.shape[0], np.intp)
    d2 = np.empty((QUERY_BLOCK, FEATURE_BLOCK), np.float32)
    tmp = np.empty_like(d2)
    for k in range(0, q.shape[0], QUERY_BLOCK):
        qr = q[k : k + QUERY_BLOCK, 0:1]
        qc = q[k : k + QUERY_BLOCK, 1:2]
        m = qr.shape[0]
        best = np.full(m, np.inf, np.float32)
        best_index = np.zeros(m, np.intp)
        for j in range(0, f.shape[0], FEATURE_BLOCK):
            width = min(FEATURE_BLOCK, f.shape[0] - j)
            a, b = d2[:m, :width], tmp[:m, :width]
            np.subtract(qr, fr[j : j + width], out=a)
            np.multiply(a, a, out=a)
            np.subtract(qc, fc[j : j + width], out=b)
            np.multiply(b, b, out=b)
            np.add(a, b, out=a)
            local = np.argmin(a, axis=1)
            value = a[np.arange(m), local]
            better = value < best
            best[better] = value[better]
            best_index[better] = local[better] + j
        out[k : k + QUERY_BLOCK] = best_index
    return out


RESOLUTION_M = 0.0025
THESIS_WIDTH_M = 0.25
"""Half-width of the original's tolerance band (DESIGN.md section 4): corridor and band."""
DEFAULT_WIDTH_M = 0.05
"""The CLI's default corridor and band half-width."""
LOOP_WIDTH_M = 0.15
"""The band half-width of the legs on the transit loop."""
QUERY_BLOCK = 128
FEATURE_BLOCK = 1024
SAMPLE = 1500
REPEATS = 5
BRUTE_REPEATS = 3
TARGET_RATIO = 100.0
TARGET_S = 1.0


def find_transit() -> Path | None:
    repo = Path(__file__).resolve().parents[1]
    roots = (
        os.environ.get("AURANAV_AAL_DATA", ""),
        str(repo.parent / "shared/data/aal"),
        str(repo.parents[1] / "shared/data/aal"),
    )
    for root in roots:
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
        t0 = time.process_time()
        result = both_fields(image_path, width_m)
        times.append(time.process_time() - t0)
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
            t0 = time.process_time()
            for colour in colours:
                blocked_nearest(colour, pick)
            spent = min(spent, time.process_time() - t0)
        n_features = sum(int(c.sum()) for c in colours)
        evaluations += len(pick) * n_features
        spent_s += spent
        extrapolated = spent / len(pick) * len(q)
        total_s += extrapolated
        lines.append(
            f"    {name:6s}: {len(q)} white px x {n_features} dyed px = "
            f"{len(q) * n_features:.3g} distance evaluations; a sample of {len(pick)} px took "
            f"{spent:.3f} s (best of {BRUTE_REPEATS}) -> extrapolated {extrapolated:.2f} s"
        )
    return total_s, evaluations / spent_s, lines


def pin_to_one_core() -> str:
    """Pin this process to one CPU (Linux); return a phrase saying which."""
    if not hasattr(os, "sched_setaffinity"):
        return "one OpenCV thread (CPU pinning unavailable)"
    cpu = min(os.sched_getaffinity(0))
    os.sched_setaffinity(0, {cpu})
    return f"pinned to CPU {cpu}, one OpenCV thread"


def main() -> int:
    path = find_transit()
    if path is None:
        print(
            "bench_fields: transit.png not found (set AURANAV_AAL_DATA to shared/data/aal): "
            "no target checked, FAIL"
        )
        return 1
    cv2.setNumThreads(1)
    core = pin_to_one_core()
    rng = np.random.default_rng(20180901)
    print(f"bench_fields: both fields of {path.name} (2000x2000 px, {RESOLUTION_M} m/px); {core}")
    print(
        "  brute-force reference = the original method (nearest dyed pixel of every white "
        f"pixel), cache-blocked ({QUERY_BLOCK} x {FEATURE_BLOCK}), float32, timed on a random "
        "sample of white pixels and extrapolated"
    )
    configurations = (
        ("the thesis's tolerance band", THESIS_WIDTH_M),
        ("the CLI's default", DEFAULT_WIDTH_M),
        ("the legs' loop band", LOOP_WIDTH_M),
    )
    targets = Targets("bench_fields")
    rows = []
    for label, width_m in tracked(configurations, label="bench_fields bands"):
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
        print(f"    ratio: {brute_s:.2f} s / {fast_s:.3f} s = {ratio:.0f}x")
        targets.check(
            f"+-{width_m} m: speed-up over the brute force",
            ratio,
            ratio >= TARGET_RATIO,
            f">= {TARGET_RATIO:.0f}x",
        )
        targets.check(
            f"+-{width_m} m: both fields end to end, s",
            fast_s,
            fast_s < TARGET_S,
            f"< {TARGET_S:.0f} s on one core",
        )
        rows.append((width_m, fast_s, brute_s, ratio, peak_bytes / 1e6))
    print("  | half-width m | fast s | brute force s (extrapolated) | ratio | peak MB |")
    for width_m, fast_s, brute_s, ratio, peak in rows:
        print(f"  | {width_m:g} | {fast_s:.3f} | {brute_s:.2f} | {ratio:.0f}x | {peak:.0f} |")
    rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"  process max RSS {rss_mb:.0f} MB")
    return targets.report()


if __name__ == "__main__":
    sys.exit(main())
