"""Score presets on held-out seeds (and held-out worlds): the table ``auranav tune`` prints.

Every preset runs the same scenario(s) on the same seeds, none of which the study trained on;
each cell is a run's worst per-order mean cross-track error (mm, noise-free tracking log), or
``FAIL`` when an order failed or something collided.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from auranav.scenario.spec import Scenario
from auranav.schemas.config import SchemaConfig
from auranav.tune.run_score import RunScore, ScenarioScorer


@dataclass(frozen=True)
class HoldoutRow:
    """One preset on every held-out run.

    Parameters
    ----------
    label : str
        The preset, for humans (name and speed).
    runs : tuple of (str, RunScore)
        Run label (``seed 11``, ``world gen-3 seed 11``) and its score.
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
    seeds: Sequence[int],
    scenarios: Sequence[tuple[str, Scenario]] = (),
    on_run: Callable[[str, str, RunScore], None] | None = None,
) -> list[HoldoutRow]:
    """Run every preset on every held-out seed (of the scorer's scenario and of ``scenarios``).

    Parameters
    ----------
    scorer : ScenarioScorer
        Runs the task.
    presets : sequence of (label, SchemaConfig)
        The presets compared.
    seeds : sequence of int
        Held-out simulator seeds.
    scenarios : sequence of (label, Scenario)
        Further held-out scenarios (generated worlds), each run on every seed too.
    on_run : callable or None
        Called with (preset label, run label, score) after each run (progress output).

    Returns
    -------
    list of HoldoutRow
    """
    rows = []
    for label, config in presets:
        runs: list[tuple[str, RunScore]] = []
        for where, scenario in [("", None), *scenarios]:
            for seed in seeds:
                run_label = f"{where} seed {seed}".strip()
                score = scorer.run(config, seed, scenario)
                runs.append((run_label, score))
                if on_run is not None:
                    on_run(label, run_label, score)
        rows.append(HoldoutRow(label, tuple(runs)))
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
