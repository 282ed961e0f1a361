"""Run every ``bench/bench_*.py`` in turn (``make bench``); exit 1 if any of them failed."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path


def main() -> int:
    """Run the benchmarks one after another, each in its own interpreter.

    Returns
    -------
    int
        0 when every benchmark exited 0, else 1.
    """
    here = Path(__file__).resolve().parent
    failed = []
    for script in sorted(here.glob("bench_*.py")):
        print(f"== {script.name}", flush=True)
        code = subprocess.call([sys.executable, str(script)])
        if code != 0:
            failed.append(f"{script.name} (exit {code})")
    if failed:
        print(f"failed: {', '.join(failed)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
