"""Check that this checkout computes what a reference checkout computes: same tracking log.

A speed change must leave what the stack computes alone. This script runs the default scenario
(whole runs, every order to its end) in this checkout and in a reference checkout (the commit
the change started from), seed by seed, and compares the SHA-256 of the two tracking logs
(``scenario_runs`` mode ``"stack"``). Exit 0 when every log is byte for byte the reference's,
1 otherwise.

Run::

    .venv/bin/python bench/same_log.py --reference PATH [--seeds 1 2 3] [--robots 10]

``PATH`` is a checkout of the reference commit with a ``.venv`` (for example
``git worktree add --detach PATH <commit>`` and a ``.venv`` made there, or a symbolic link to
this checkout's: the child runs put the checkout's ``src`` first on the path). With
``$AURANAV_BENCH_RUNS`` set, the reference's runs are computed once and answered from that
folder afterwards (this checkout's are re-run whenever its ``src`` changes).
"""

from __future__ import annotations

import argparse
import sys

from scenario_runs import BenchSetupError, Checkout, RunSpec, run_scenario


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reference", metavar="PATH", required=True, help="reference checkout")
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3], help="seeds to run")
    parser.add_argument("--robots", type=int, default=None, help="robot count (default: 3)")
    args = parser.parse_args()
    try:
        head, reference = Checkout.current(), Checkout.at(args.reference)
    except BenchSetupError as error:
        print(f"same_log: {error}", file=sys.stderr)
        return 1
    differ = 0
    for seed in args.seeds:
        spec = RunSpec("default", robots=args.robots, seed=seed)
        try:
            here, there = run_scenario(spec, head), run_scenario(spec, reference)
        except BenchSetupError as error:
            print(f"same_log: {error}", file=sys.stderr)
            return 1
        same = here.tracking_sha256 == there.tracking_sha256
        differ += not same
        print(
            f"{spec.describe()}: {here.tracking_rows} rows, sha256 {here.tracking_sha256[:16]} "
            f"here ({head.label}), {there.tracking_sha256[:16]} at {reference.label}: "
            f"{'same' if same else 'DIFFERENT'}; CPU {here.cpu_s:.1f} s here, "
            f"{there.cpu_s:.1f} s there",
            flush=True,
        )
    print(f"same_log: {len(args.seeds) - differ} of {len(args.seeds)} logs byte for byte the same")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
