"""Whole scenario runs for the benchmarks, each in its own interpreter, in any checkout.

One run is a :class:`RunSpec` (scenario, robot count, seed, preset, mode) executed by a
:class:`Checkout` (this repository, or another checkout with its own ``.venv``, such as the
baseline commit a speed target is measured against). The run happens in a child process of that
checkout's Python with its ``src`` first on the path, so two versions of auranav are measured
side by side in one benchmark run, the same way. The child prints one JSON line; the parent
turns it into a :class:`RunResult`.

Modes:

- ``"stack"``: the whole stack (:class:`~auranav.scenario.runner.FleetRun`) until every order
  has ended or the scenario's time limit; the tracking log is written to a temporary file and
  its SHA-256 reported, so a speed change can be checked to compute the same thing.
- ``"sim"``: the simulator alone with the same world, robots, obstacles and sensor settings
  (no bus, no controllers), each robot driving a constant circle (0.1 m/s, radius 0.15 m;
  collisions are counted, none stops a robot) for ``sim_time_s``.

Runs are shared between benchmarks: when ``AURANAV_BENCH_RUNS`` names a folder
(``bench/run_all.py`` sets one per ``make bench``), each result is stored there under a key
of (checkout folder, the state of its ``src`` tree, the spec) and a second request for it is
answered from the file, so the full-stack table and the fleet table can use the same runs.

Usage::

    from scenario_runs import Checkout, RunSpec, run_scenario

    head = Checkout.current()
    base = Checkout.at("/work/wt/base-f41bcef")
    for checkout in (head, base):
        result = run_scenario(RunSpec("default", seed=2), checkout)
        print(result.cpu_real_time_factor, result.succeeded, result.orders)
"""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

RESULT_PREFIX = "RESULT "
RUNS_ENV = "AURANAV_BENCH_RUNS"
HERE = Path(__file__).resolve()


class BenchSetupError(Exception):
    """A checkout or run that cannot be used (one line, names the path or value)."""


@dataclass(frozen=True)
class Checkout:
    """A checkout of auranav with its own virtual environment.

    Parameters
    ----------
    label : str
        Short name printed in tables (``"HEAD"``, ``"f41bcef"``).
    root : Path
        The checkout's folder (holds ``src/auranav`` and ``.venv``).
    """

    label: str
    root: Path

    @property
    def python(self) -> Path:
        """The checkout's interpreter (``.venv/bin/python``)."""
        return self.root / ".venv" / "bin" / "python"

    @classmethod
    def current(cls) -> Checkout:
        """Return the checkout this file belongs to, labelled by its commit."""
        root = HERE.parents[1]
        return cls(_commit(root), root)

    @classmethod
    def at(cls, path: str | os.PathLike[str]) -> Checkout:
        """Return another checkout, checked: it must hold ``src/auranav`` and ``.venv``.

        Parameters
        ----------
        path : str or PathLike
            Its folder (for example a ``git worktree add --detach`` of the baseline commit,
            set up with ``make setup``).

        Raises
        ------
        BenchSetupError
            The folder is not a set-up checkout.
        """
        root = Path(path).resolve()
        if not (root / "src" / "auranav" / "__init__.py").is_file():
            raise BenchSetupError(f"baseline {root}: no src/auranav there (not a checkout)")
        checkout = cls(_commit(root), root)
        if not checkout.python.is_file():
            raise BenchSetupError(
                f"baseline {root}: no .venv/bin/python (run 'make setup' in that checkout)"
            )
        return checkout

    @property
    def commit(self) -> str:
        """The checkout's commit (short hash, ``-dirty`` when the work tree differs)."""
        return _commit(self.root)


BASELINE_COMMIT = "f41bcef"
"""The commit the speed targets of issue 13 are measured against."""
BASELINE_ENV = "AURANAV_BENCH_BASELINE"


def baseline_checkout(path: str | os.PathLike[str] | None) -> Checkout:
    """Return the baseline checkout: ``path``, ``$AURANAV_BENCH_BASELINE``, or one made here.

    Without a path, a detached worktree of :data:`BASELINE_COMMIT` is made under
    ``.bench/`` of this repository and set up with ``make setup`` (once; about a minute).

    Parameters
    ----------
    path : str, PathLike or None
        A set-up checkout of the baseline (``--baseline PATH``).

    Returns
    -------
    Checkout

    Raises
    ------
    BenchSetupError
        The checkout is missing or cannot be made (for example a shallow clone without the
        baseline commit).
    """
    chosen = path or os.environ.get(BASELINE_ENV)
    if chosen:
        return Checkout.at(chosen)
    repo = HERE.parents[1]
    root = repo / ".bench" / BASELINE_COMMIT
    if not (root / "src" / "auranav").is_dir():
        root.parent.mkdir(parents=True, exist_ok=True)
        made = subprocess.run(
            ["git", "-C", str(repo), "worktree", "add", "--detach", str(root), BASELINE_COMMIT],
            capture_output=True,
            text=True,
        )
        if made.returncode != 0:
            tail = (made.stderr.strip().splitlines() or ["git failed"])[-1]
            raise BenchSetupError(
                f"cannot make a baseline checkout of {BASELINE_COMMIT} at {root}: {tail} "
                "(give --baseline PATH)"
            )
    if not (root / ".venv" / "bin" / "python").is_file():
        print(f"setting up the baseline checkout {root} (make setup)", flush=True)
        setup = subprocess.run(["make", "-C", str(root), "setup"], capture_output=True, text=True)
        if setup.returncode != 0:
            tail = (setup.stderr.strip().splitlines() or ["make setup failed"])[-1]
            raise BenchSetupError(f"baseline {root}: make setup failed: {tail}")
    return Checkout.at(root)


def _commit(root: Path) -> str:
    try:
        head = subprocess.run(
            ["git", "-C", str(root), "rev-parse", "--short", "HEAD"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return root.name
    return f"{head}-dirty" if dirty else head


@dataclass(frozen=True)
class RunSpec:
    """What to run.

    Parameters
    ----------
    scenario : str
        Built-in scenario name or a YAML file.
    robots : int or None
        ``--robots N``: amiro1..N with generated orders; None keeps the file's robots.
    seed : int or None
        Override the scenario's seed.
    preset : str or None
        Schema preset name (``default``, ``thesis``); None keeps the scenario's.
    mode : {"stack", "sim"}
        The whole stack, or the simulator alone (see the module docstring).
    sim_time_s : float or None
        Simulated time of a ``"sim"`` run (required there); for ``"stack"`` it overrides the
        scenario's time limit.
    """

    scenario: str = "default"
    robots: int | None = None
    seed: int | None = None
    preset: str | None = None
    mode: str = "stack"
    sim_time_s: float | None = None

    def __post_init__(self) -> None:
        if self.mode not in ("stack", "sim"):
            raise BenchSetupError(f"RunSpec.mode must be 'stack' or 'sim', got {self.mode!r}")
        if self.mode == "sim" and (self.sim_time_s is None or self.sim_time_s <= 0):
            raise BenchSetupError("RunSpec: a 'sim' run needs sim_time_s > 0")

    def describe(self) -> str:
        """Return a short label (``default, 10 robots, seed 2``)."""
        parts = [self.scenario]
        if self.robots is not None:
            parts.append(f"{self.robots} robots")
        if self.seed is not None:
            parts.append(f"seed {self.seed}")
        if self.preset is not None:
            parts.append(f"preset {self.preset}")
        if self.mode == "sim":
            parts.append(f"simulator alone {self.sim_time_s:g} s")
        elif self.sim_time_s is not None:
            parts.append(f"limit {self.sim_time_s:g} s")
        return ", ".join(parts)


@dataclass(frozen=True)
class OrderOutcome:
    """One order of a run: robot, target, status, cross-track errors (mm), duration (s).

    ``mean_xte_mm`` and ``max_xte_mm`` are the run's own figures, against the centre line of
    each leg (the route graph's smoothed polyline, from which the leg fields are made);
    ``drawn_xte_mm`` is the mean against the track as drawn (every stroke of the world's vector
    layout, the geometry the map is rendered from, independent of the route graph), over the
    moving samples of the order's time span, time-weighted; None without a layout.
    """

    robot: str
    to: str
    status: str
    mean_xte_mm: float | None
    max_xte_mm: float | None
    duration_s: float | None
    drawn_xte_mm: float | None = None
    reason: str = ""
    """Why the order failed ("" when it succeeded, or from a checkout that does not say)."""


@dataclass(frozen=True)
class RunResult:
    """What one run measured (times of the run loop only, not of building the stack).

    Parameters
    ----------
    spec : RunSpec
    checkout : str
        Label of the checkout that ran it.
    commit : str
        Its commit.
    sim_time_s, wall_s, cpu_s : float
        Simulated time, wall time and the child's CPU time of the run loop, seconds.
    peak_rss_mb : float
        The child's peak resident memory, MB.
    robots : int
        Robots in the run.
    orders : tuple of OrderOutcome
        Every order (empty for a ``"sim"`` run).
    collisions : int
        Collision events.
    tracking_sha256 : str
        SHA-256 of the CSV tracking log (``""`` for a ``"sim"`` run).
    tracking_rows : int
        Rows in it.
    fleet : dict
        Fleet figures of a ``"stack"`` run, where the checkout reports them: ``passes``
        (count, largest offset), ``deadlocks`` (wait-for cycles), ``throughput_orders_per_h``,
        ``activity_s`` (per robot), ``time_limit_s``.
    """

    spec: RunSpec
    checkout: str
    commit: str
    sim_time_s: float
    wall_s: float
    cpu_s: float
    peak_rss_mb: float
    robots: int
    orders: tuple[OrderOutcome, ...] = field(default_factory=tuple)
    collisions: int = 0
    tracking_sha256: str = ""
    tracking_rows: int = 0
    fleet: dict[str, Any] = field(default_factory=dict)

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall second of the run loop."""
        return self.sim_time_s / self.wall_s if self.wall_s > 0 else float("inf")

    @property
    def cpu_real_time_factor(self) -> float:
        """Simulated seconds per CPU second of the run loop (steadier on a shared machine)."""
        return self.sim_time_s / self.cpu_s if self.cpu_s > 0 else float("inf")

    @property
    def succeeded(self) -> int:
        """Orders that succeeded."""
        return sum(o.status == "succeeded" for o in self.orders)

    @property
    def all_succeeded(self) -> bool:
        """True when there were orders and every one succeeded."""
        return bool(self.orders) and self.succeeded == len(self.orders)

    def to_json(self) -> dict[str, Any]:
        """Return the result as a JSON-ready dict."""
        return asdict(self)

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> RunResult:
        """Rebuild a result from :meth:`to_json`'s dict."""
        values = dict(data)
        values["spec"] = RunSpec(**values["spec"])
        values["orders"] = tuple(OrderOutcome(**o) for o in values.get("orders", ()))
        return cls(**values)


def run_script(
    checkout: Checkout,
    script: str | os.PathLike[str],
    args: list[str],
    *,
    timeout_s: float = 3600.0,
) -> dict[str, Any]:
    """Run a benchmark script of this repository with ``checkout``'s auranav; return its result.

    The script runs under the checkout's interpreter with the checkout's ``src`` first on the
    path, and must print its result as one line ``RESULT <json>``.

    Parameters
    ----------
    checkout : Checkout
        Whose auranav the script imports.
    script : str or PathLike
        The script (usually a ``bench/bench_*.py`` with a worker option).
    args : list of str
        Its arguments.
    timeout_s : float
        Wall-clock limit, seconds.

    Returns
    -------
    dict
        The parsed JSON.

    Raises
    ------
    BenchSetupError
        The script failed or printed no result (its last stderr line is in the message).
    """
    env = dict(os.environ)
    env["PYTHONPATH"] = str(checkout.root / "src")
    env.setdefault("PYTHONHASHSEED", "0")
    command = [str(checkout.python), str(script), *args]
    try:
        done = subprocess.run(
            command, capture_output=True, text=True, cwd=checkout.root, env=env, timeout=timeout_s
        )
    except subprocess.TimeoutExpired:
        raise BenchSetupError(
            f"{' '.join(command[1:])} in {checkout.root}: no result within {timeout_s:g} s"
        ) from None
    lines = [line for line in done.stdout.splitlines() if line.startswith(RESULT_PREFIX)]
    if done.returncode != 0 or not lines:
        tail = (done.stderr.strip().splitlines() or ["(no output)"])[-1]
        raise BenchSetupError(
            f"{' '.join(command[1:])} in {checkout.root} failed (exit {done.returncode}): {tail}"
        )
    result: dict[str, Any] = json.loads(lines[-1][len(RESULT_PREFIX) :])
    return result


def run_scenario(spec: RunSpec, checkout: Checkout, *, timeout_s: float = 7200.0) -> RunResult:
    """Run ``spec`` in a child process of ``checkout`` (or answer it from the shared runs).

    Parameters
    ----------
    spec : RunSpec
        What to run.
    checkout : Checkout
        Which checkout runs it.
    timeout_s : float
        Wall-clock limit of the child, seconds.

    Returns
    -------
    RunResult

    Raises
    ------
    BenchSetupError
        The child failed (its last stderr line is in the message).
    """
    commit = checkout.commit
    stored = _stored_path(spec, checkout, commit)
    if stored is not None and stored.is_file():
        return RunResult.from_json(json.loads(stored.read_text(encoding="utf-8")))
    data = run_script(checkout, HERE, [json.dumps(asdict(spec))], timeout_s=timeout_s)
    data.update(checkout=checkout.label, commit=commit)
    result = RunResult.from_json(data)
    if stored is not None:
        stored.parent.mkdir(parents=True, exist_ok=True)
        temp = stored.with_name(stored.name + ".part")
        temp.write_text(json.dumps(result.to_json()), encoding="utf-8")
        os.replace(temp, stored)
    return result


def _source_state(root: Path) -> str:
    """Return the git tree id of ``src`` plus a hash of its uncommitted changes (the run key)."""
    try:
        tree = subprocess.run(
            ["git", "-C", str(root), "rev-parse", "HEAD:src"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
        diff = subprocess.run(
            ["git", "-C", str(root), "diff", "HEAD", "--", "src"],
            capture_output=True,
            check=True,
        ).stdout
    except (OSError, subprocess.CalledProcessError):
        return root.name
    return f"{tree}+{hashlib.sha256(diff).hexdigest()[:12]}" if diff else tree


def _stored_path(spec: RunSpec, checkout: Checkout, commit: str) -> Path | None:
    folder = os.environ.get(RUNS_ENV)
    if not folder:
        return None
    key = json.dumps(
        [str(checkout.root), _source_state(checkout.root), asdict(spec)], sort_keys=True
    )
    return Path(folder) / f"{hashlib.sha256(key.encode()).hexdigest()[:24]}.json"


# --------------------------------------------------------------------------- the child process


def _child(spec: RunSpec) -> dict[str, Any]:
    """Run ``spec`` with the auranav on this interpreter's path; return the result's fields."""
    import logging
    import math
    import resource
    import tempfile
    import time
    from dataclasses import replace

    from auranav.scenario.spec import load_scenario, with_robot_count

    logging.getLogger("auranav").setLevel(logging.ERROR)  # expected failures are not news
    scenario = load_scenario(spec.scenario)
    if spec.seed is not None:
        scenario = replace(scenario, sim=replace(scenario.sim, seed=spec.seed))
    if spec.preset is not None:
        from auranav.schemas.config import SchemaConfig

        scenario = replace(
            scenario, preset=spec.preset, schema_config=SchemaConfig.preset(spec.preset)
        )
    if spec.robots is not None:
        scenario = with_robot_count(scenario, spec.robots)

    def finite(value: float) -> float | None:
        return float(value) if math.isfinite(value) else None

    out: dict[str, Any] = {"spec": asdict(spec), "robots": len(scenario.robots)}
    if spec.mode == "sim":
        import numpy as np

        from auranav.sim.simulator import AmiroSim

        assert spec.sim_time_s is not None
        config = replace(scenario.sim.config, on_collision="continue", time_limit_s=None)
        world = scenario.world
        sim = AmiroSim(
            world, scenario.robots, tags=world.tags, obstacles=scenario.sim.obstacles, config=config
        )
        sim.reset(seed=scenario.seed)
        steps = int(round(spec.sim_time_s / sim.step_s))
        command = np.tile([0.1, 0.1 / 0.15], (len(scenario.robots), 1))
        collisions = 0
        start, start_cpu = time.perf_counter(), time.process_time()
        for _ in range(steps):
            collisions += len(sim.step(command)[4]["events"])
        out.update(
            sim_time_s=sim.time_s,
            wall_s=time.perf_counter() - start,
            cpu_s=time.process_time() - start_cpu,
            collisions=collisions,
        )
    else:
        from auranav.scenario.runner import FleetRun
        from auranav.sim.tracking_log import TrackingLog

        if spec.sim_time_s is not None:
            scenario = replace(scenario, time_limit_s=spec.sim_time_s)
        with tempfile.TemporaryDirectory(prefix="auranav-bench-") as folder:
            path = Path(folder) / "tracking.csv"
            log = TrackingLog(path)
            fleet = FleetRun(scenario, tracking_log=log)
            start, start_cpu = time.perf_counter(), time.process_time()
            summary = fleet.run()
            wall, cpu = time.perf_counter() - start, time.process_time() - start_cpu
            log.close()
            data = path.read_bytes()
            drawn = _drawn_track_xte_mm(fleet, scenario.world, summary.orders)
        out.update(
            sim_time_s=summary.sim_time_s,
            wall_s=wall,
            cpu_s=cpu,
            collisions=summary.collisions,
            tracking_sha256=hashlib.sha256(data).hexdigest(),
            tracking_rows=data.count(b"\n") - 1,
            fleet={
                key: value
                for key, value in summary.to_json().items()
                if key
                in ("passes", "deadlocks", "throughput_orders_per_h", "activity_s", "time_limit_s")
            },
            orders=[
                asdict(
                    OrderOutcome(
                        o.robot,
                        o.to,
                        o.status,
                        finite(o.mean_xte_mm),
                        finite(o.max_xte_mm),
                        finite(o.end_s - o.start_s),
                        along,
                        str(getattr(o, "reason", "") or ""),
                    )
                )
                for o, along in zip(summary.orders, drawn, strict=True)
            ],
        )
    out["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    return out


def _drawn_track_xte_mm(fleet: Any, world: Any, orders: Any) -> list[float | None]:
    """Mean distance of each order's moving samples to the drawn strokes, mm (None: no layout)."""
    import math

    import numpy as np
    from scipy.spatial import cKDTree

    from auranav.scenario.metrics import MOVING_SPEED_MPS
    from auranav.world.layout import Crossbar

    layout = getattr(world, "layout", None)
    if layout is None:
        return [None] * len(orders)
    strokes = [e.sample(0.0005) for e in layout.elements if not isinstance(e, Crossbar)]
    tree = cKDTree(np.concatenate(strokes))
    tracks = {t.robot: t for t in fleet.rig.tracks()}
    out: list[float | None] = []
    for order in orders:
        track = tracks.get(order.robot)
        if track is None or not (math.isfinite(order.start_s) and math.isfinite(order.end_s)):
            out.append(None)
            continue
        weight = track.weights_s()
        moving = (
            (track.time_s >= order.start_s)
            & (track.time_s < order.end_s)
            & (track.speeds_mps() >= MOVING_SPEED_MPS)
            & (weight > 0)
        )
        if not moving.any():
            out.append(None)
            continue
        distance, _ = tree.query(track.xy[moving])
        w = weight[moving]
        out.append(float((distance * w).sum() / w.sum() * 1000.0))
    return out


def main(argv: list[str]) -> int:
    """Child entry point: ``python scenario_runs.py '<RunSpec as JSON>'``."""
    if len(argv) != 1:
        print("usage: scenario_runs.py '<RunSpec JSON>'", file=sys.stderr)
        return 2
    spec = RunSpec(**json.loads(argv[0]))
    result = _child(spec)
    result.update(checkout="", commit="")
    print(RESULT_PREFIX + json.dumps(result), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
