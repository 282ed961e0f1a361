"""Score presets on held-out runs: the tables ``auranav tune`` prints.

Two kinds of held-out run, none of which the study trained on: the tuned scenario on held-out
simulator seeds, and held-out *generated worlds* (:mod:`auranav.world.generate`): layouts
drawn from a stated range of generator seeds, each with one robot doing a round of orders
(:func:`~auranav.scenario.generated.generated_scenario`: every other station once, from the
first station), run on the layout's own seed. Every preset runs the same runs; each cell is a
run's worst per-order mean cross-track error (mm, noise-free tracking log), or ``FAIL`` when an
order failed or something collided.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from auranav.scenario.generated import generated_scenario
from auranav.scenario.spec import Scenario
from auranav.schemas.config import SchemaConfig
from auranav.tune.run_score import RunScore, ScenarioScorer
from auranav.world.generate import generate_layouts

WORLD_TIME_LIMIT_S = 900.0
"""Time limit of a held-out world's round (a preset that strands the robot costs this much)."""


@dataclass(frozen=True)
class HoldoutRun:
    """One held-out run: which scenario, which simulator seed.

    Parameters
    ----------
    label : str
        Column of the table (``seed 101``, ``gen-1003``).
    seed : int
        Simulator seed.
    scenario : Scenario or None
        The scenario; None is the scorer's own (the tuned one).
    """

    label: str
    seed: int
    scenario: Scenario | None = None


def seed_runs(seeds: Sequence[int]) -> list[HoldoutRun]:
    """Return the tuned scenario's runs on held-out seeds.

    Parameters
    ----------
    seeds : sequence of int
        Simulator seeds.

    Returns
    -------
    list of HoldoutRun
    """
    return [HoldoutRun(f"seed {seed}", seed) for seed in seeds]


def world_runs(count: int, first_seed: int, folder: Path) -> tuple[list[HoldoutRun], int]:
    """Return runs on ``count`` generated worlds from generator seeds ``first_seed`` upwards.

    Each world is a layout of :func:`~auranav.world.generate.generate_layouts` (draws outside
    the generator's family are skipped, and counted) with one robot doing a round of orders,
    run on the layout's seed.

    Parameters
    ----------
    count : int
        How many worlds (>= 0).
    first_seed : int
        First generator seed.
    folder : Path
        An existing folder for the worlds' files (keep it while the runs are made).

    Returns
    -------
    runs : list of HoldoutRun
    rejected : int
        Generator draws skipped.
    """
    if count <= 0:
        return [], 0
    layouts, rejected = generate_layouts(count, seed=first_seed)
    runs = [
        HoldoutRun(
            layout.name,
            layout.seed,
            generated_scenario(
                layout, folder, robots=1, seed=layout.seed, time_limit_s=WORLD_TIME_LIMIT_S
            ),
        )
        for layout in layouts
    ]
    return runs, rejected


@dataclass(frozen=True)
class HoldoutRow:
    """One preset on every held-out run.

    Parameters
    ----------
    label : str
        The preset, for humans (name and speed).
    runs : tuple of (str, RunScore)
        Run label (``seed 101``, ``gen-1003``) and its score.
    """

    label: str
    runs: tuple[tuple[str, RunScore], ...]

    @property
    def feasible(self) -> bool:
        """Every run succeeded every order without a collision."""
        return all(score.feasible for _, score in self.runs)

    @property
    def mean_xte_mm(self) -> float:
        """Mean over the runs of the worst per-order mean cross-track error, mm."""
        values = [score.worst_xte_mm for _, score in self.runs]
        return sum(values) / len(values) if values else math.nan

    @property
    def mean_time_s(self) -> float:
        """Mean simulated run time, s."""
        values = [score.time_s for _, score in self.runs]
        return sum(values) / len(values) if values else math.nan


def score_holdout(
    scorer: ScenarioScorer,
    presets: Sequence[tuple[str, SchemaConfig]],
    runs: Sequence[HoldoutRun],
    on_run: Callable[[str, str, RunScore], None] | None = None,
) -> list[HoldoutRow]:
    """Make every held-out run with every preset.

    Parameters
    ----------
    scorer : ScenarioScorer
        Runs the task.
    presets : sequence of (label, SchemaConfig)
        The presets compared.
    runs : sequence of HoldoutRun
        The held-out runs (:func:`seed_runs`, :func:`world_runs`).
    on_run : callable or None
        Called with (preset label, run label, score) after each run (progress output).

    Returns
    -------
    list of HoldoutRow
        One per preset, in order.
    """
    rows = []
    for label, config in presets:
        scores: list[tuple[str, RunScore]] = []
        for run in runs:
            score = scorer.run(config, run.seed, run.scenario)
            scores.append((run.label, score))
            if on_run is not None:
                on_run(label, run.label, score)
        rows.append(HoldoutRow(label, tuple(scores)))
    return rows


def holdout_table(rows: Sequence[HoldoutRow]) -> str:
    """Return the rows as a Markdown table (one column per run, then the mean).

    Parameters
    ----------
    rows : sequence of HoldoutRow
        From :func:`score_holdout`, all over the same runs.

    Returns
    -------
    str
    """
    if not rows:
        return ""
    runs = [name for name, _ in rows[0].runs]
    head = ["preset", *runs, "mean xte mm", "mean time s", "all orders, no collision"]
    lines = ["| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]
    for row in rows:
        cells = [
            f"{score.worst_xte_mm:.2f}" if score.feasible else f"FAIL ({score.worst_xte_mm:.2f})"
            for _, score in row.runs
        ]
        lines.append(
            "| "
            + " | ".join(
                [
                    row.label,
                    *cells,
                    f"{row.mean_xte_mm:.2f}",
                    f"{row.mean_time_s:.1f}",
                    "yes" if row.feasible else "no",
                ]
            )
            + " |"
        )
    return "\n".join(lines)
