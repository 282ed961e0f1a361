"""The Optuna study of ``auranav tune``: TPE over a preset's gains, constrained, pruned, resumable.

A trial sets every parameter of the space on the base preset (the task's preset with its fixed
overrides, e.g. a faster speed) and runs the scenario once per training seed with the whole
stack (:class:`~auranav.tune.run_score.ScenarioScorer`). Its objective:

``xte``
    the mean over the training runs of each run's worst per-order mean cross-track error, mm
    (minimised): the measure the held-out table reports (a maximum over the seeds would rank
    trials by their unluckiest seed, a noisier figure than the mean the study is judged by);
``time``
    the mean simulated time of the training runs, s (minimised);
``both``
    the two at once (a multi-objective study; the preset written is the trial of the Pareto
    front with the smallest sum of both objectives, each divided by the base preset's).

The hard constraint "every order succeeds, no collision" goes to Optuna as a constraint
(``Trial.set_constraint("violations", failed orders + collisions)``, feasible at 0; TPE
reads it): a trial that fails an order is *infeasible* (TPE ranks it below every feasible trial and
:func:`best_trial` never picks it), not merely worse. Its remaining training seeds are not run.
Single-objective studies prune: after each training seed but the last, the running objective
is reported and a :class:`~optuna.pruners.MedianPruner` stops trials worse than the median of
earlier ones at that step (state PRUNED). Optuna cannot prune multi-objective studies, so
``both`` runs every seed.

The study lives in SQLite (``optuna.storages.RDBStorage``); ``--trials N`` is the number of
finished (complete or pruned) trials the study should hold, so running the same command again
after an interruption runs only the missing ones. The first trial of a new study is the base
preset itself (enqueued), so every study measures the hand-tuned starting point.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import optuna
from optuna.trial import FrozenTrial, Trial, TrialState

from auranav.errors import InputError
from auranav.scenario.spec import Scenario
from auranav.schemas.config import SchemaConfig
from auranav.tune.run_score import RunScore, ScenarioScorer
from auranav.tune.search_space import TunedParameter, check_space, overrides_of

Objective = Literal["xte", "time", "both"]
OBJECTIVES: tuple[Objective, ...] = ("xte", "time", "both")
"""The objectives ``--objective`` takes."""

VIOLATIONS_ATTR = "violations"
"""Constraint (and user attribute) of a trial: failed orders + collisions (feasible at 0)."""


@dataclass(frozen=True)
class TuneTask:
    """What a study tunes and how a trial is scored.

    Parameters
    ----------
    scenario : Scenario
        The task: world, robots, orders, time limit.
    preset_name : str
        Name of the preset the study starts from (``default``), written into the preset file.
    fixed_overrides : dict
        ``{part: {field: value}}`` set on that preset for every trial (e.g. the speed).
    space : tuple of TunedParameter
        The parameters searched.
    objective : {"xte", "time", "both"}
        What is minimised.
    train_seeds : tuple of int
        Simulator seeds of each trial's runs.
    """

    scenario: Scenario
    preset_name: str
    fixed_overrides: dict[str, dict[str, Any]]
    space: tuple[TunedParameter, ...]
    objective: Objective
    train_seeds: tuple[int, ...]
    base: SchemaConfig = field(init=False)

    def __post_init__(self) -> None:
        if self.objective not in OBJECTIVES:
            raise InputError(
                f"objective must be one of {', '.join(OBJECTIVES)}, got {self.objective!r}"
            )
        if not self.train_seeds:
            raise InputError("at least one training seed is needed")
        base = SchemaConfig.preset(self.preset_name).with_overrides(self.fixed_overrides)
        object.__setattr__(self, "base", base)
        check_space(self.space, base)

    @property
    def start_values(self) -> dict[str, float]:
        """The base preset's values of the searched parameters (the first trial)."""
        return check_space(self.space, self.base)

    def config(self, values: dict[str, float]) -> SchemaConfig:
        """Return the base preset with the parameter values set.

        Parameters
        ----------
        values : dict
            ``part.field`` -> value.

        Returns
        -------
        SchemaConfig
        """
        return self.base.with_overrides(overrides_of(values))

    def overrides(self, values: dict[str, float]) -> dict[str, dict[str, Any]]:
        """Return the preset file's overrides: the fixed ones plus the parameter values.

        Parameters
        ----------
        values : dict
            ``part.field`` -> value.

        Returns
        -------
        dict
        """
        return overrides_of(values, self.fixed_overrides)

    def describe(self) -> dict[str, Any]:
        """Return what identifies the task (stored in the study; a resume must match it)."""
        return {
            "scenario": self.scenario.name,
            "preset": self.preset_name,
            "fixed": self.fixed_overrides,
            "space": [[p.name, p.low, p.high, p.log] for p in self.space],
            "objective": self.objective,
            "train_seeds": list(self.train_seeds),
        }


def objective_values(objective: Objective, scores: Sequence[RunScore]) -> list[float]:
    """Return the objective value(s) of some runs of one trial.

    Parameters
    ----------
    objective : {"xte", "time", "both"}
        What is minimised.
    scores : sequence of RunScore
        The trial's runs so far (at least one).

    Returns
    -------
    list of float
        One value, or two for ``both`` (xte mm, time s).
    """
    xte = sum(s.worst_xte_mm for s in scores) / len(scores)
    time_s = sum(s.time_s for s in scores) / len(scores)
    if objective == "xte":
        return [xte]
    if objective == "time":
        return [time_s]
    return [xte, time_s]


def open_study(
    task: TuneTask, storage_path: Path, *, seed: int, study_name: str | None = None
) -> optuna.Study:
    """Create the study in SQLite, or load it to resume (the task must be the same).

    Parameters
    ----------
    task : TuneTask
        What is tuned.
    storage_path : Path
        The SQLite file (created if missing).
    seed : int
        Seed of the TPE sampler.
    study_name : str or None
        Name inside the file; default ``tune-<scenario>-<objective>``.

    Returns
    -------
    optuna.Study
    """
    name = study_name or f"tune-{task.scenario.name}-{task.objective}"
    storage = f"sqlite:///{storage_path.resolve()}"
    sampler = optuna.samplers.TPESampler(seed=seed, n_startup_trials=5, multivariate=True)
    pruner = optuna.pruners.MedianPruner(n_startup_trials=3, n_warmup_steps=0)
    directions: list[Literal["minimize", "maximize"]] = (
        ["minimize", "minimize"] if task.objective == "both" else ["minimize"]
    )
    logging.getLogger("optuna").setLevel(logging.WARNING)
    try:
        study = optuna.create_study(
            storage=storage,
            sampler=sampler,
            pruner=pruner,
            study_name=name,
            directions=directions,
            load_if_exists=True,
        )
    except (ValueError, optuna.exceptions.OptunaError) as error:
        raise InputError(f"study {storage_path}: {error}") from None
    described = task.describe()
    stored = study.user_attrs.get("task")
    if stored is None:
        study.set_user_attr("task", described)
    elif stored != described:
        changed = sorted(k for k in described if stored.get(k) != described[k])
        raise InputError(
            f"study {name!r} in {storage_path} was made for another task "
            f"(differs in {', '.join(changed)}); use another --study file or the same options"
        )
    return study


def finished_trials(study: optuna.Study) -> list[FrozenTrial]:
    """Return the complete and pruned trials (what counts towards ``--trials``)."""
    return study.get_trials(deepcopy=False, states=(TrialState.COMPLETE, TrialState.PRUNED))


def run_study(
    task: TuneTask,
    study: optuna.Study,
    trials: int,
    *,
    scorer: ScenarioScorer | None = None,
    on_trial: Callable[[FrozenTrial], None] | None = None,
) -> int:
    """Run trials until the study holds ``trials`` finished ones; return how many ran now.

    Parameters
    ----------
    task : TuneTask
        What is tuned.
    study : optuna.Study
        From :func:`open_study`.
    trials : int
        Finished trials wanted in the study, >= 1.
    scorer : ScenarioScorer or None
        Runs the scenario (shares route graphs); default a new one.
    on_trial : callable or None
        Called with each trial once it finished (progress output).

    Returns
    -------
    int
        Trials run by this call.
    """
    if trials < 1:
        raise InputError(f"--trials must be at least 1, got {trials}")
    scorer = scorer if scorer is not None else ScenarioScorer(task.scenario)
    if not study.get_trials(deepcopy=False):
        study.enqueue_trial(task.start_values)
    missing = trials - len(finished_trials(study))
    if missing <= 0:
        return 0
    single = task.objective != "both"

    def objective(trial: Trial) -> float | list[float]:
        values = {p.name: trial.suggest_float(p.name, p.low, p.high, log=p.log) for p in task.space}
        try:
            config = task.config(values)
        except InputError as error:  # a combination the preset refuses: infeasible
            trial.set_user_attr(VIOLATIONS_ATTR, 1)
            trial.set_constraint(VIOLATIONS_ATTR, 1.0)
            trial.set_user_attr("error", str(error))
            return math.inf if single else [math.inf, math.inf]
        scores: list[RunScore] = []
        for step, seed in enumerate(task.train_seeds):
            score = scorer.run(config, seed)
            scores.append(score)
            violations = sum(s.violations for s in scores)
            trial.set_user_attr(VIOLATIONS_ATTR, violations)
            trial.set_user_attr(
                "runs",
                [
                    [seed, s.worst_xte_mm, s.time_s, s.failed_orders, s.collisions]
                    for s, seed in zip(scores, task.train_seeds, strict=False)
                ],
            )
            if violations:
                break  # infeasible: the remaining seeds cannot make it feasible
            if single and step + 1 < len(task.train_seeds):
                trial.report(objective_values(task.objective, scores)[0], step)
                if trial.should_prune():
                    trial.set_constraint(VIOLATIONS_ATTR, 0.0)
                    raise optuna.TrialPruned()
        trial.set_constraint(VIOLATIONS_ATTR, float(sum(s.violations for s in scores)))
        found = objective_values(task.objective, scores)
        return found[0] if single else found

    def callback(_: optuna.Study, frozen: FrozenTrial) -> None:
        if on_trial is not None:
            on_trial(frozen)

    study.optimize(objective, n_trials=missing, callbacks=[callback], gc_after_trial=False)
    return missing


def feasible(trial: FrozenTrial) -> bool:
    """Return whether a complete trial met the constraint (every order, no collision)."""
    return (
        trial.state is TrialState.COMPLETE
        and trial.values is not None
        and all(math.isfinite(v) for v in trial.values)
        and all(v <= 0 for v in trial.constraints.values())
    )


def best_trial(study: optuna.Study) -> FrozenTrial | None:
    """Return the best feasible trial (None if there is none).

    Single objective: the smallest value. ``both``: among the feasible Pareto front, the
    smallest sum of the two objectives each divided by the first trial's (the base preset's).

    Parameters
    ----------
    study : optuna.Study
        A study of :func:`open_study`.

    Returns
    -------
    FrozenTrial or None
    """
    good = [t for t in study.get_trials(deepcopy=False) if feasible(t)]
    if not good:
        return None
    if len(study.directions) == 1:
        return min(good, key=lambda t: (t.values[0], t.number))
    front = [
        t
        for t in good
        if not any(
            all(a <= b for a, b in zip(o.values, t.values, strict=True)) and o.values != t.values
            for o in good
        )
    ]
    first = min(study.get_trials(deepcopy=False), key=lambda t: t.number)
    ref = first.values if first.values is not None and feasible(first) else front[0].values
    scale = [r if r > 0 else 1.0 for r in ref]
    return min(
        front, key=lambda t: (sum(v / s for v, s in zip(t.values, scale, strict=True)), t.number)
    )
