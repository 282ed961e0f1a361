"""Run every ``bench/bench_*.py`` in turn (``make bench``); exit 1 if any of them failed.

Usage::

    .venv/bin/python bench/run_all.py [--full] [--baseline PATH] [--only NAME ...]

A benchmark fails when it misses a target (each prints its targets beside its figures and exits
1 then) or crashes. ``--full`` adds the long rows (``AURANAV_BENCH_FULL=1`` for every script);
``--baseline PATH`` names a set-up checkout of the baseline commit for the benchmarks that
compare against it (``AURANAV_BENCH_BASELINE``; without it one is made under ``.bench/``).
The scripts share one folder of whole-scenario runs (``AURANAV_BENCH_RUNS``), so a run two
tables need is made once.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def main() -> int:
    """Run the benchmarks one after another, each in its own interpreter.

    Returns
    -------
    int
        0 when every benchmark exited 0, else 1.
    """
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--full", action="store_true", help="also the long rows")
    parser.add_argument("--baseline", metavar="PATH", help="set-up checkout of the baseline")
    parser.add_argument("--only", nargs="+", metavar="NAME", help="only these (bench_sim ...)")
    args = parser.parse_args()
    here = Path(__file__).resolve().parent
    scripts = sorted(here.glob("bench_*.py"))
    if args.only:
        wanted = {name.removesuffix(".py") for name in args.only}
        unknown = wanted - {s.stem for s in scripts}
        if unknown:
            print(f"run_all: no benchmark named {', '.join(sorted(unknown))}", file=sys.stderr)
            return 2
        scripts = [s for s in scripts if s.stem in wanted]
    env = dict(os.environ)
    if args.full:
        env["AURANAV_BENCH_FULL"] = "1"
    if args.baseline:
        env["AURANAV_BENCH_BASELINE"] = str(Path(args.baseline).resolve())
    failed = []
    with tempfile.TemporaryDirectory(prefix="auranav-bench-runs-") as runs:
        env.setdefault("AURANAV_BENCH_RUNS", runs)
        for script in scripts:
            print(f"== {script.name}", flush=True)
            start = time.perf_counter()
            code = subprocess.call([sys.executable, str(script)], env=env)
            print(f"== {script.name}: exit {code} after {time.perf_counter() - start:.0f} s")
            if code != 0:
                failed.append(f"{script.name} (exit {code})")
    if failed:
        print(f"failed: {', '.join(failed)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
