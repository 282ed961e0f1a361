"""``auranav tune``: search a preset's gains with Optuna on whole scenario runs, write a preset."""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
from dataclasses import fields
from pathlib import Path
from typing import Any

from auranav.errors import InputError, UsageError


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``tune`` subcommand.

    Parameters
    ----------
    subparsers : argparse subparsers action
        The top-level parser's subcommands.
    """
    p = subparsers.add_parser(
        "tune",
        help="search the schema preset's gains with Optuna and write the best as a preset file",
        description="Tune the schema preset of a scenario with Optuna (TPE): each trial runs "
        "the scenario with the whole stack on the training seeds; the objective is the worst "
        "per-order mean cross-track error and/or the run time; a trial that fails an order or "
        "collides is infeasible (an Optuna constraint). The study is kept in SQLite and resumed "
        "by running the same command again. The best trial is scored beside the base preset on "
        "held-out seeds and on held-out generated worlds (one robot doing a round of orders on "
        "each) and written as a preset file for `auranav run --preset FILE`; the "
        "study's history and parameter importances are drawn to PNG next to it.",
    )
    p.add_argument("scenario", help="built-in scenario (thesis_lap, ...) or a YAML file")
    p.add_argument(
        "--trials",
        type=int,
        required=True,
        metavar="N",
        help="finished trials the study should hold (a resumed study runs the rest)",
    )
    p.add_argument(
        "--objective",
        choices=("xte", "time", "both"),
        default="xte",
        help="minimise the worst per-order mean cross-track error, the run time, "
        "or both (multi-objective) (default: xte)",
    )
    p.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the TPE sampler")
    p.add_argument("--out", required=True, metavar="PRESET.yaml", help="preset file to write")
    p.add_argument(
        "--speed",
        type=float,
        metavar="MPS",
        help="drive at this speed: move-robot's nominal speed and move-to-target's "
        "speed (m/s; the task, not searched)",
    )
    p.add_argument(
        "--train-seeds",
        default="1,2",
        metavar="LIST",
        help="simulator seeds of each trial's runs (default: 1,2)",
    )
    p.add_argument(
        "--holdout-seeds",
        default="101,102,103,104,105",
        metavar="LIST",
        help="seeds the best trial is scored on afterwards, never trained on "
        "(default: 101..105; '' for none)",
    )
    p.add_argument(
        "--holdout-worlds",
        type=int,
        default=3,
        metavar="N",
        help="also score on N generated worlds, one robot doing a round of orders on each "
        "(default: 3; 0 for none)",
    )
    p.add_argument(
        "--world-seed",
        type=int,
        default=1000,
        metavar="S",
        help="first generator seed of the held-out worlds (layouts gen-S, gen-S+1, ... that "
        "the generator accepts; default: 1000)",
    )
    p.add_argument(
        "--reference-speed",
        type=float,
        metavar="MPS",
        help="also score the base preset at this speed on the held-out seeds",
    )
    p.add_argument(
        "--study",
        metavar="FILE.db",
        help="SQLite file of the study (default: next to --out, .study.db)",
    )
    p.add_argument(
        "--param",
        action="append",
        metavar="PART.FIELD=LOW:HIGH[:log]",
        help="search this preset field (repeatable; replaces the default space)",
    )
    p.set_defaults(handler=run)


def _seeds(text: str, option: str) -> tuple[int, ...]:
    try:
        seeds = tuple(int(s) for s in text.split(",") if s.strip())
    except ValueError:
        raise UsageError(
            f"{option} must be a comma-separated list of integers, got {text!r}"
        ) from None
    if any(s < 0 for s in seeds):
        raise UsageError(f"{option}: seeds must be >= 0, got {text!r}")
    return seeds


def _speed(value: float | None, option: str) -> float | None:
    if value is not None and not (math.isfinite(value) and 0 < value <= 0.8):
        raise UsageError(f"{option} must be a speed in (0, 0.8] m/s, got {value}")
    return value


def speed_overrides(speed_mps: float) -> dict[str, dict[str, Any]]:
    """Return the overrides that make the default (HEADING-law) preset drive at ``speed_mps``.

    Parameters
    ----------
    speed_mps : float
        Speed along the path, m/s.

    Returns
    -------
    dict
        ``move_robot.nominal_speed_mps`` and ``move_to_target.speed_mps``.
    """
    return {
        "move_robot": {"nominal_speed_mps": speed_mps},
        "move_to_target": {"speed_mps": speed_mps},
    }


def preset_differences(config: Any, base: Any) -> dict[str, dict[str, Any]]:
    """Return the numeric fields in which a schema config differs from a preset, by part.

    Parameters
    ----------
    config : SchemaConfig
        A scenario's preset with its overrides applied.
    base : SchemaConfig
        The named preset.

    Returns
    -------
    dict
        ``{part: {field: value}}``.
    """
    out: dict[str, dict[str, Any]] = {}
    for part in fields(config):
        mine, theirs = getattr(config, part.name), getattr(base, part.name)
        if not hasattr(mine, "__dataclass_fields__"):
            continue
        for f in fields(mine):
            value = getattr(mine, f.name)
            if value == getattr(theirs, f.name):
                continue
            if isinstance(value, bool | int | float):
                out.setdefault(part.name, {})[f.name] = value
            else:
                raise InputError(
                    f"the scenario's preset sets {part.name}.{f.name} to {value!r}, which a "
                    "tuned preset file cannot carry; tune a scenario without that override"
                )
    return out


def run(args: argparse.Namespace) -> int:
    """Tune, score on held-out seeds, write the preset and the pictures.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments of ``auranav tune``.

    Returns
    -------
    int
        0 when a feasible preset was written, 1 when no trial was feasible.
    """
    if args.trials < 1:
        raise UsageError(f"--trials must be at least 1, got {args.trials}")
    out = Path(args.out)
    if out.suffix.lower() not in (".yaml", ".yml"):
        raise UsageError(f"--out must name a .yaml or .yml file, got {args.out!r}")
    train = _seeds(args.train_seeds, "--train-seeds")
    if not train:
        raise UsageError("--train-seeds must name at least one seed")
    holdout = _seeds(args.holdout_seeds, "--holdout-seeds")
    clash = sorted(set(train) & set(holdout))
    if clash:
        raise UsageError(f"held-out seeds must not be training seeds, both: {clash}")
    speed = _speed(args.speed, "--speed")
    reference = _speed(args.reference_speed, "--reference-speed")
    if args.holdout_worlds < 0:
        raise UsageError(f"--holdout-worlds must be >= 0, got {args.holdout_worlds}")
    if args.world_seed < 0:
        raise UsageError(f"--world-seed must be >= 0, got {args.world_seed}")
    with tempfile.TemporaryDirectory(prefix="auranav-tune-") as folder:
        return _tune(args, out, train, holdout, speed, reference, Path(folder))


def _tune(
    args: argparse.Namespace,
    out: Path,
    train: tuple[int, ...],
    holdout: tuple[int, ...],
    speed: float | None,
    reference: float | None,
    folder: Path,
) -> int:

    from auranav.scenario.spec import load_scenario
    from auranav.schemas.config import DriveLaw, SchemaConfig
    from auranav.tune.holdout import holdout_table, score_holdout, seed_runs, world_runs
    from auranav.tune.preset_file import write_preset_file
    from auranav.tune.run_score import ScenarioScorer
    from auranav.tune.search_space import DEFAULT_SPACE, parse_parameter
    from auranav.tune.study import TuneTask, best_trial, finished_trials, open_study, run_study
    from auranav.tune.study_plots import draw_study

    scenario = load_scenario(args.scenario)
    named = SchemaConfig.preset(scenario.preset)
    fixed = preset_differences(scenario.schema_config, named)
    if (speed is not None or reference is not None) and (
        scenario.schema_config.move_robot.law is not DriveLaw.HEADING
    ):
        raise UsageError("--speed and --reference-speed need a preset with the heading drive law")
    if speed is not None:
        for part, values in speed_overrides(speed).items():
            fixed.setdefault(part, {}).update(values)
    space = tuple(parse_parameter(t) for t in args.param) if args.param else DEFAULT_SPACE
    task = TuneTask(scenario, scenario.preset, fixed, space, args.objective, train)
    worlds, rejected = world_runs(args.holdout_worlds, args.world_seed, folder)
    clash = sorted({run.seed for run in worlds} & set(train))
    if clash:
        raise UsageError(
            f"held-out worlds run on their generator seeds, and {clash} are training seeds; "
            "choose another --world-seed"
        )
    study_path = Path(args.study) if args.study else out.with_name(out.stem + ".study.db")
    try:
        study_path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise InputError(f"cannot create folder {study_path.parent}: {error.strerror}") from None
    study = open_study(task, study_path, seed=args.seed)
    done_before = len(finished_trials(study))
    speed_text = f" at {speed:g} m/s" if speed is not None else ""
    print(
        f"tuning {scenario.name}{speed_text}: {len(space)} parameters, objective {args.objective},"
        f" training seeds {', '.join(map(str, train))}; study {study_path} "
        f"({done_before} trials finished before)",
        file=sys.stderr,
    )
    scorer = ScenarioScorer(scenario)

    def progress(trial: Any) -> None:
        runs = trial.user_attrs.get("runs", [])
        violations = trial.user_attrs.get("violations", 0)
        state = trial.state.name.lower()
        value = ", ".join(f"{v:.3f}" for v in trial.values) if trial.values else "-"
        why = f" infeasible ({violations} failed orders/collisions)" if violations else ""
        seeds = "; ".join(f"seed {r[0]}: {r[1]:.2f} mm {r[2]:.1f} s" for r in runs)
        print(f"trial {trial.number}: {state} {value}{why} [{seeds}]", file=sys.stderr)

    run_study(task, study, args.trials, scorer=scorer, on_trial=progress)
    best = best_trial(study)
    stem = out.with_suffix("")
    pictures = draw_study(study, args.objective, stem)
    if best is None:
        print(
            f"no feasible trial in {len(finished_trials(study))}: no preset written; "
            f"pictures: {', '.join(map(str, pictures))}"
        )
        return 1
    values = {p.name: float(best.params[p.name]) for p in space}
    tuned = task.config(values)
    label = f"tuned{speed_text}"
    presets = [(f"{scenario.preset}{speed_text}", task.base), (label, tuned)]
    if reference is not None:
        ref_overrides = preset_differences(scenario.schema_config, named)
        for part, part_values in speed_overrides(reference).items():
            ref_overrides.setdefault(part, {}).update(part_values)
        presets.insert(
            0, (f"{scenario.preset} at {reference:g} m/s", named.with_overrides(ref_overrides))
        )

    def report(preset: str, run_label: str, score: Any) -> None:
        state = "ok" if score.feasible else "FAILED"
        print(f"  {preset}, {run_label}: {score.worst_xte_mm:.2f} mm, {state}", file=sys.stderr)

    rows = []
    if holdout:
        print(f"scoring on held-out seeds {', '.join(map(str, holdout))}", file=sys.stderr)
        rows = score_holdout(scorer, presets, seed_runs(holdout), on_run=report)
    world_rows = []
    if worlds:
        names = ", ".join(run.label for run in worlds)
        skipped = f", {rejected} draws outside the generator's family skipped" if rejected else ""
        print(
            f"scoring on held-out generated worlds {names} (generator seeds from "
            f"{args.world_seed}{skipped}; one robot, a round of orders each)",
            file=sys.stderr,
        )
        world_rows = score_holdout(scorer, presets, worlds, on_run=report)
    notes = [
        f"auranav tune {scenario.name}{speed_text}: objective {args.objective}, "
        f"best of {len(finished_trials(study))} trials: trial {best.number} "
        f"({', '.join(f'{v:.4g}' for v in best.values)})",
        f"training seeds {', '.join(map(str, train))}; study {study_path}",
    ]
    for what, table_rows in (("held-out seeds", rows), ("held-out worlds", world_rows)):
        for row in table_rows:
            notes.append(
                f"{what}: {row.label}: mean of worst per-order mean xte {row.mean_xte_mm:.3f}"
                f" mm, {'every order, no collision' if row.feasible else 'FAILED runs'}"
            )
    write_preset_file(out, scenario.preset, task.overrides(values), notes)
    print(f"best trial {best.number}: " + ", ".join(f"{k} = {v:.4g}" for k, v in values.items()))
    if rows:
        print(f"\nheld-out seeds ({scenario.name}):\n" + holdout_table(rows))
    if world_rows:
        print(
            f"\nheld-out generated worlds (generator seeds from {args.world_seed}, "
            "one robot, a round of orders each):\n" + holdout_table(world_rows)
        )
    print(f"wrote {out}, {', '.join(map(str, pictures))}")
    tuned_rows = [r for r in (*rows, *world_rows) if r.label == label]
    return 0 if all(r.feasible for r in tuned_rows) else 1
