"""``icarus compare``: several methods, the same task, seeds and budget, measured by the same code.

Every method is an experiment file (plus ``--set``-style overrides); the comparison imposes on all
of them the task (the ``env`` section), the budget in real environment steps, the evaluation
schedule and the seeds, then trains ``methods x seeds`` runs with the ordinary training runner in
a process pool. Each run's greedy evaluations during training (``evaluations.npz``) give its
learning curve; a final greedy evaluation gives the driving figures.

"Steps to good driving" is the first evaluation at which the mean lap time comes within
``tolerance`` (default 5%) of the reference method's (the rule-based driver, the role Ulysses
plays in the paper); a run that never gets there is reported as never, and counted in the table
as such, not dropped. "Late good laps" is the share of a run's last ``LATE_EVALUATIONS``
evaluations that were good driving: whether what was learned holds while epsilon keeps exploring.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from pydantic import Field, model_validator

from icarus.errors import ConfigError, UserError, validate_model
from lab import seeding
from lab.experiment import EnvSection, StrictModel, apply_overrides, load_experiment_data, make_env, validate_experiment
from lab.plots import plot_learning_curves
from lab.run_folder import RunFolder
from lab.statistics import bootstrap_ci, comparison_rliable, rliable_markdown
from lab.sweep import JobResult, Log, default_log, make_jobs, read_results, run_sweep, write_outputs
from lab.yaml_io import load_yaml_file

#: how many of a run's last evaluations "late good laps" looks at
LATE_EVALUATIONS = 10


class MethodSection(StrictModel):
    experiment: str = Field(..., description="experiment file, relative to the compare file")
    set: list[str] = Field(default_factory=list, description="overrides, as icarus train --set")


class CompareConfig(StrictModel):
    """One comparison: the task, the budget, the seeds and the methods."""

    name: str = Field(..., min_length=1)
    env: EnvSection
    budget_timesteps: int = Field(..., gt=0, description="real environment steps for every method")
    seeds: int = Field(10, gt=0, description="runs per method, seeds first_seed .. first_seed + seeds - 1")
    first_seed: int = Field(0, ge=0)
    evaluation_interval: int = Field(1000, gt=0, description="real steps between greedy evaluations")
    evaluation_episodes: int = Field(1, gt=0)
    final_episodes: int = Field(3, gt=0, description="greedy episodes after training, for the table")
    methods: dict[str, MethodSection]
    reference: str = Field("rule_based", description="the method whose lap time defines good driving")
    tolerance: float = Field(0.05, gt=0, lt=1, description="within this fraction of the reference lap time")
    workers: int = Field(2, gt=0)

    @model_validator(mode="after")
    def _reference_is_a_method(self) -> CompareConfig:
        if self.reference not in self.methods:
            raise ValueError(f"reference {self.reference!r} is not one of the methods: {', '.join(self.methods)}")
        return self


def load_compare_config(path: Path) -> tuple[CompareConfig, dict[str, dict[str, Any]]]:
    """The compare config and, per method, its experiment mapping with the shared settings imposed."""
    path = Path(path)
    config = validate_model(CompareConfig, load_yaml_file(path), source=str(path))
    methods = {}
    for name, method in config.methods.items():
        method_path = (path.parent / method.experiment).resolve()
        data = load_experiment_data(method_path)
        if not isinstance(data, dict):
            raise ConfigError("must be a mapping of sections", source=str(method_path))
        data = apply_overrides(data, method.set, source=str(method_path))
        data["env"] = config.env.model_dump()
        data["budget"] = {"timesteps": config.budget_timesteps}
        data["evaluation"] = {"interval": config.evaluation_interval, "episodes": config.evaluation_episodes}
        data.setdefault("output", {})
        data["output"] = {**data["output"], "checkpoint_interval": 0, "plot": False}
        data["name"] = name
        validate_experiment(data, source=f"{method_path} [{name}]", check_env=False)
        methods[name] = data
    validate_experiment(next(iter(methods.values())), source=str(path))  # builds the env once
    return config, methods


def compare(
    config: CompareConfig,
    methods: dict[str, dict[str, Any]],
    out: Path,
    *,
    log: Log = default_log,
    backend: str = "process",
    address: str | None = None,
) -> dict[str, Any]:
    """Train every method on every seed (:mod:`lab.sweep`, on ``backend``) and analyse into ``out``."""
    seeds = range(config.first_seed, config.first_seed + config.seeds)
    jobs = make_jobs(out, methods, seeds, final_episodes=config.final_episodes)
    log(
        f"training {len(jobs)} runs ({len(methods)} methods x {config.seeds} seeds, "
        f"{config.budget_timesteps} steps each) on {config.workers} workers"
    )
    results = run_sweep(jobs, out, workers=config.workers, what="comparison", log=log, backend=backend, address=address)
    return analyse(config, results, Path(out))


def reanalyse(config: CompareConfig, source: Path, out: Path) -> dict[str, Any]:
    """Re-measure a finished comparison in ``source`` (its sweep.json and each run's
    evaluations.npz; nothing is trained) and write the analysis to ``out``."""
    return analyse(config, read_results(source), Path(out))


def _curve(run_dir: str, lap_time_limit: float | None) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(timesteps, mean lap time with unfinished laps at the limit, mean speed, whether a lap of
    that evaluation did not finish) of one run."""
    with np.load(RunFolder(run_dir).evaluations) as data:
        steps = data["timesteps"].astype(float)
        laps = data["lap_times"].astype(float)
        speeds = data["mean_speeds"].astype(float)
    unfinished = np.isnan(laps).any(axis=1)
    if lap_time_limit is not None:
        laps = np.where(np.isnan(laps), lap_time_limit, laps)
    return steps, laps.mean(axis=1), np.nanmean(speeds, axis=1), unfinished


def analyse(config: CompareConfig, results: list[JobResult], out: Path) -> dict[str, Any]:
    rng = seeding.generator(config.first_seed, "analysis")
    lap_limit = _lap_time_limit(config)
    reference_runs = [r for r in results if r.group == config.reference]
    reference_laps = [r.final["mean_lap_time_s"] for r in reference_runs if r.final["mean_lap_time_s"] is not None]
    if not reference_laps:
        raise UserError(f"the reference method {config.reference!r} completed no lap: good driving is undefined")
    reference_lap = float(np.mean(reference_laps))
    good_lap = reference_lap * (1 + config.tolerance)
    rows = []
    curves: dict[str, list[tuple[np.ndarray, ...]]] = {m: [] for m in config.methods}
    for r in results:
        steps, laps, speeds, unfinished = _curve(r.run_dir, lap_limit)
        curves[r.group].append((steps, laps, speeds, unfinished))
        reached = np.nonzero(laps <= good_lap)[0]
        final = r.final
        rows.append(
            {
                "method": r.group,
                "seed": r.seed,
                "steps_to_good": float(steps[reached[0]]) if len(reached) else None,
                "late_good_share": float(np.mean(laps[-LATE_EVALUATIONS:] <= good_lap)),
                "final_lap_time_s": final["mean_lap_time_s"],
                "mean_speed_ftps": final["mean_speed_ftps"],
                "fraction_above_limit": final["fraction_above_limit"],
                "collisions": final["collisions"],
                "filtered_commands": final["filtered_commands"],
                "wall_time_s": r.wall_time_s,
                "steps_per_s": r.steps_per_s,
            }
        )
    table: dict[str, Any] = {}
    for method in config.methods:
        mine = [row for row in rows if row["method"] == method]
        entry: dict[str, Any] = {"runs": len(mine)}
        reached = [row["steps_to_good"] for row in mine if row["steps_to_good"] is not None]
        entry["reached_good"] = len(reached)
        entry["steps_to_good"] = _stat(reached, rng) if reached else None
        for key in (
            "late_good_share",
            "final_lap_time_s",
            "mean_speed_ftps",
            "fraction_above_limit",
            "collisions",
            "filtered_commands",
            "wall_time_s",
            "steps_per_s",
        ):
            entry[key] = _stat([row[key] for row in mine if row[key] is not None], rng)
        table[method] = entry
    ratio = _dqn_icarus_ratio(table)
    summary = {
        "name": config.name,
        "env": config.env.model_dump(),
        "budget_timesteps": config.budget_timesteps,
        "seeds": config.seeds,
        "reference": config.reference,
        "reference_lap_time_s": reference_lap,
        "good_lap_time_s": good_lap,
        "tolerance": config.tolerance,
        "methods": table,
        "dqn_to_icarus_steps_ratio": ratio,
    }
    # rliable's IQM and probability of improvement (lab/statistics.py), on their own bootstrap stream.
    rliable_rng = np.random.default_rng(seeding.stream(config.first_seed, "analysis").spawn(1)[0])
    summary["rliable"] = comparison_rliable(
        rows, list(config.methods), budget=config.budget_timesteps, lap_limit=lap_limit, rng=rliable_rng
    )
    write_outputs(out, rows=rows, csv_name="comparison.csv", summary=summary, table=markdown_table(summary))
    plot_learning_curves(
        curves,
        out / "learning_curves.png",
        reference_lap=reference_lap,
        title=config.name,
        speed_limit_ftps=_env_fact(config, "speed_limit_ftps"),
        lap_time_limit_s=lap_limit,
    )
    return summary


def _lap_time_limit(config: CompareConfig) -> float | None:
    return _env_fact(config, "max_lap_time_s")


def _env_fact(config: CompareConfig, name: str) -> float | None:
    """A task fact of the comparison's env (``max_lap_time_s``, ``speed_limit_ftps``), None without it."""
    env = make_env(config.env.id, config.env.config)
    try:
        return getattr(env.unwrapped, name, None)
    finally:
        env.close()


def _stat(values: list[float], rng: np.random.Generator) -> dict[str, Any] | None:
    if not values:
        return None
    low, high = bootstrap_ci(values, rng)
    return {"mean": float(np.mean(values)), "ci95": [low, high], "n": len(values)}


def _dqn_icarus_ratio(table: dict[str, Any]) -> dict[str, Any] | None:
    """DQN's mean steps-to-good over Icarus' (each Icarus variant against each DQN variant)."""
    ratios = {}
    for dqn in (m for m in table if m.startswith("dqn")):
        for icarus in (m for m in table if m.startswith("icarus")):
            d, i = table[dqn]["steps_to_good"], table[icarus]["steps_to_good"]
            key = f"{dqn}/{icarus}"
            if d is None or i is None:
                ratios[key] = {"ratio": None, "note": f"{dqn if d is None else icarus} never reached good driving"}
            else:
                ratios[key] = {"ratio": d["mean"] / i["mean"]}
    return ratios or None


def _fmt(stat: dict[str, Any] | None, digits: int = 1, scale: float = 1.0) -> str:
    if stat is None:
        return "never"
    m, (lo, hi) = stat["mean"] * scale, stat["ci95"]
    if np.isnan(lo):
        return f"{m:.{digits}f}"
    return f"{m:.{digits}f} [{lo * scale:.{digits}f}, {hi * scale:.{digits}f}]"


def markdown_table(summary: dict[str, Any]) -> str:
    lines = [
        f"Task {summary['env']['id']}, {summary['budget_timesteps']} real steps per run, {summary['seeds']} seeds. "
        f"Good driving: lap time within {100 * summary['tolerance']:.0f}% of {summary['reference']}'s "
        f"{summary['reference_lap_time_s']:.2f} s. Mean [95% bootstrap CI].",
        "",
        "| method | runs reaching good | steps to good driving | late good laps | final lap time (s) "
        "| mean speed (ft/s) | time above limit | collisions | filtered commands | training time (s) | env steps/s |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for method, e in summary["methods"].items():
        lines.append(
            f"| {method} | {e['reached_good']}/{e['runs']} | {_fmt(e['steps_to_good'], 0)} "
            f"| {_fmt(e['late_good_share'], 0, 100)}% | {_fmt(e['final_lap_time_s'], 2)} "
            f"| {_fmt(e['mean_speed_ftps'])} | {_fmt(e['fraction_above_limit'], 1, 100)}% | {_fmt(e['collisions'], 2)} "
            f"| {_fmt(e['filtered_commands'], 1)} | {_fmt(e['wall_time_s'], 1)} | {_fmt(e['steps_per_s'], 0)} |"
        )
    ratios = summary.get("dqn_to_icarus_steps_ratio")
    if ratios:
        lines.append("")
        for key, r in ratios.items():
            dqn, icarus = key.split("/")
            text = f"{r['ratio']:.1f}x" if r["ratio"] is not None else f"undefined ({r['note']})"
            lines.append(f"- steps to good driving, {dqn} / {icarus}: {text}")
    lines += rliable_markdown(summary.get("rliable"))
    lines.append("")
    lines.append(
        "`never`: no run of the method reached good driving within the budget "
        "(runs that never did are counted in `runs reaching good`, not dropped). "
        f"`late good laps`: share of each run's last {LATE_EVALUATIONS} evaluations that were good driving."
    )
    return "\n".join(lines) + "\n"
