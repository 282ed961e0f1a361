"""Pictures of a study with ``optuna.visualization.matplotlib``: objective history, importances."""

from __future__ import annotations

import warnings
from pathlib import Path

import optuna
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from optuna.trial import FrozenTrial

from auranav.files import atomic_write
from auranav.tune.study import feasible, finished_trials

OBJECTIVE_NAMES = {"xte": "worst mean cross-track error, mm", "time": "run time, s"}
"""Axis labels of the objectives."""


def _target(index: int) -> object:
    def value(trial: FrozenTrial) -> float:
        assert trial.values is not None
        return float(trial.values[index])

    return value


def draw_study(study: optuna.Study, objective: str, stem: Path) -> list[Path]:
    """Write ``<stem>.history.png`` and ``<stem>.importances.png``; return the files written.

    The history shows every complete trial's objective (the first objective for ``both``) and
    the best so far; the importances are PED-ANOVA's (no extra dependency), and need at least
    two complete trials, so with fewer only the history is drawn.

    Parameters
    ----------
    study : optuna.Study
        The study.
    objective : str
        ``xte``, ``time`` or ``both`` (for the labels).
    stem : Path
        File name without the suffix.

    Returns
    -------
    list of Path
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from optuna.visualization import matplotlib as ovm

    name = OBJECTIVE_NAMES.get(objective, OBJECTIVE_NAMES["xte"])
    target = None if len(study.directions) == 1 else _target(0)
    written: list[Path] = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # optuna marks its matplotlib plots experimental
        ax = ovm.plot_optimization_history(study, target=target, target_name=name)  # type: ignore[arg-type]
        figure = _figure(ax)
        written.append(_save(figure, stem.with_name(stem.name + ".history.png")))
        plt.close(figure)
        complete = [t for t in finished_trials(study) if feasible(t)]
        if len(complete) >= 2:
            try:
                ax = ovm.plot_param_importances(
                    study,
                    evaluator=optuna.importance.PedAnovaImportanceEvaluator(),
                    target=target,  # type: ignore[arg-type]
                    target_name=name,
                )
            except (ValueError, RuntimeError):
                return written  # too few distinct trials for the evaluator
            figure = _figure(ax)
            figure.set_size_inches(8, 4)
            figure.tight_layout()
            written.append(_save(figure, stem.with_name(stem.name + ".importances.png")))
            plt.close(figure)
    return written


def _figure(ax: Axes) -> Figure:
    figure = ax.get_figure()
    if not isinstance(figure, Figure):
        raise TypeError(f"optuna drew into {figure!r}, not a matplotlib figure")
    return figure


def _save(figure: Figure, path: Path) -> Path:
    def write(tmp: Path) -> None:
        figure.savefig(tmp, dpi=100)

    return atomic_write(path, write)
