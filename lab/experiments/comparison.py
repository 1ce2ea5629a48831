"""``icarus compare``: several methods, the same task, seeds and budget, measured by the same code.

Every method is an experiment file (plus ``--set``-style overrides); the comparison imposes on all
of them the task (the ``env`` section), the budget in real environment steps, the evaluation
schedule and the seeds, then trains ``methods x seeds`` runs with the ordinary training runner in
a process pool. Each run's greedy evaluations during training (``evaluations.npz``) give its
learning curve; a final greedy evaluation gives the driving figures.

Good driving is judged per lap against the reference method (the rule-based driver, the role
Ulysses plays in the paper) *on the same lap*: runs of every method with seed ``s`` drive the same
evaluation and held-out laps (:mod:`lab.run.seeding`), so a lap is good when it is completed without a
collision within ``tolerance`` (default 5%) of the reference run's time on that lap
(:func:`lab.measure.evaluation.good_laps`; a lap with a collision is never good). "Steps to good driving"
is the first in-training evaluation at which every lap is good; a run that never gets there is
reported as never, and counted in the table as such, not dropped. "Late good laps" is the share of
a run's last ``LATE_EVALUATIONS`` evaluations that were good driving: whether what was learned holds
while epsilon keeps exploring. The final figures are on ``final_episodes`` held-out laps per run
(never trained on); the generalisation gap is those figures minus the same figures on as many of
the run's own training laps, replayed (:func:`lab.run.seeding.training_lap_seeds`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from pydantic import Field, model_validator

from icarus_common.errors import ConfigError, UserError, validate_model
from lab.measure.evaluation import generalisation_gap, good_laps, plot_traffic, traffic_summary
from lab.measure.plots import lap_times_by_traffic, plot_learning_curves
from lab.measure.statistics import bootstrap_ci, comparison_rliable, rliable_markdown
from lab.run import seeding
from lab.run.experiment import (
    EnvSection,
    StrictModel,
    apply_overrides,
    load_experiment_data,
    make_env,
    validate_experiment,
)
from lab.run.run_folder import RunFolder
from lab.run.sweep import (
    JobResult,
    Log,
    check_complete,
    check_sweep_folder,
    default_log,
    make_jobs,
    read_results,
    run_sweep,
    write_outputs,
)
from lab.run.yaml_io import load_yaml_file

#: how many of a run's last evaluations "late good laps" looks at
LATE_EVALUATIONS = 10
#: seeds per method below which a 95% bootstrap interval is flagged as not meaningful
MIN_SEEDS_FOR_CI = 3
#: held-out laps per run at least, on a task whose traffic varies (the lap-time estimate's SE: README)
MIN_FINAL_EPISODES_VARIED = 20


class MethodSection(StrictModel):
    experiment: str = Field(..., description="experiment file, relative to the compare file")
    set: list[str] = Field(default_factory=list, description="overrides, as icarus train --set")
    env: EnvSection | None = Field(
        None,
        description="this method's own task instead of the shared env section: a variant of the same laps (e.g. "
        "pharos-multilane-active-v0 on pharos-multilane-v1's road and traffic); the reference keeps the shared one",
    )


class CompareConfig(StrictModel):
    """One comparison: the task, the budget, the seeds and the methods."""

    name: str = Field(..., min_length=1)
    env: EnvSection
    budget_timesteps: int = Field(..., gt=0, description="real environment steps for every method")
    seeds: int = Field(10, gt=0, description="runs per method, seeds first_seed .. first_seed + seeds - 1")
    first_seed: int = Field(0, ge=0)
    evaluation_interval: int = Field(1000, gt=0, description="real steps between greedy evaluations")
    evaluation_episodes: int = Field(1, gt=0)
    final_episodes: int = Field(
        MIN_FINAL_EPISODES_VARIED,
        gt=0,
        description="greedy held-out laps after training, for the table (at least 20 when the traffic varies)",
    )
    methods: dict[str, MethodSection]
    reference: str = Field("rule_based", description="the method whose lap time defines good driving")
    tolerance: float = Field(0.05, gt=0, lt=1, description="within this fraction of the reference lap time")
    workers: int = Field(2, gt=0)
    ratios: list[tuple[str, str]] = Field(
        default_factory=list,
        description="pairs [A, B] of methods: the table gives A's mean steps to good driving over B's",
    )

    @model_validator(mode="after")
    def _ratio_pairs_are_methods(self) -> CompareConfig:
        for pair in self.ratios:
            unknown = [m for m in pair if m not in self.methods]
            if unknown:
                raise ValueError(f"ratios: {unknown[0]!r} is not one of the methods: {', '.join(self.methods)}")
            if pair[0] == pair[1]:
                raise ValueError(f"ratios: a pair names two different methods, got [{pair[0]}, {pair[1]}]")
        return self

    @model_validator(mode="after")
    def _reference_is_a_method(self) -> CompareConfig:
        if self.reference not in self.methods:
            raise ValueError(f"reference {self.reference!r} is not one of the methods: {', '.join(self.methods)}")
        if self.methods[self.reference].env is not None:
            raise ValueError(f"the reference {self.reference!r} drives the shared env section: drop its env")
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
        data["env"] = (method.env or config.env).model_dump()
        data["budget"] = {"timesteps": config.budget_timesteps}
        data["evaluation"] = {"interval": config.evaluation_interval, "episodes": config.evaluation_episodes}
        data.setdefault("output", {})
        data["output"] = {**data["output"], "checkpoint_interval": 0, "plot": False}
        data["name"] = name
        validate_experiment(data, source=f"{method_path} [{name}]", check_env=False)
        methods[name] = data
    validate_experiment(next(iter(methods.values())), source=str(path))  # builds the env once
    if _env_facts(config)[1] and config.final_episodes < MIN_FINAL_EPISODES_VARIED:
        raise ConfigError(
            f"final_episodes must be at least {MIN_FINAL_EPISODES_VARIED} on {config.env.id} (its traffic varies: "
            f"the held-out lap-time estimate needs the laps), got {config.final_episodes}",
            source=str(path),
        )
    return config, methods


def compare(
    config: CompareConfig,
    methods: dict[str, dict[str, Any]],
    out: Path,
    *,
    log: Log = default_log,
    backend: str = "process",
    address: str | None = None,
    progress: bool = False,
) -> dict[str, Any]:
    """Train every method on every seed (:mod:`lab.run.sweep`, on ``backend``) and analyse into
    ``out``; a comparison already in ``out`` is resumed (its finished runs kept)."""
    seeds = range(config.first_seed, config.first_seed + config.seeds)
    jobs = make_jobs(out, methods, seeds, final_episodes=config.final_episodes, training_laps=True)
    check_sweep_folder(out, "comparison")
    log(
        f"{len(jobs)} runs ({len(methods)} methods x {plural(config.seeds, 'seed')}, "
        f"{config.budget_timesteps} steps each) on {plural(min(config.workers, len(jobs)), 'worker')}"
    )
    results = run_sweep(
        jobs,
        out,
        workers=config.workers,
        what="comparison",
        log=log,
        backend=backend,
        address=address,
        progress=progress,
    )
    return analyse(config, results, Path(out), log=log)


def reanalyse(config: CompareConfig, source: Path, out: Path, *, log: Log = default_log) -> dict[str, Any]:
    """Re-measure a finished comparison in ``source`` (its sweep.json and each run's
    evaluations.npz, in ``source``; nothing is trained) and write the analysis to ``out``."""
    check_sweep_folder(out, "comparison", analysis=True)
    results = read_results(source)
    missing = [r.run_dir for r in results if not RunFolder(r.run_dir).evaluations.exists()]
    if missing:
        raise UserError(
            f"cannot re-analyse {source}: {len(missing)} of its runs have no evaluations.npz (first: "
            f"{missing[0]}; results/ commits no run folders: re-run the comparison)"
        )
    check_complete(results, len(config.methods) * config.seeds, Path(source), log)
    return analyse(config, results, Path(out), log=log)


def plural(count: int, noun: str) -> str:
    """``1 seed``, ``2 seeds``."""
    return f"{count} {noun}" if count == 1 else f"{count} {noun}s"


def _evaluations(run_dir: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(timesteps, lap times per round and lap with NaN for unfinished laps, mean speeds) of one run."""
    with np.load(RunFolder(run_dir).evaluations) as data:
        return data["timesteps"].astype(float), data["lap_times"].astype(float), data["mean_speeds"].astype(float)


def _violations(run_dir: str) -> np.ndarray | None:
    """Traffic-rule violations per round and lap of one run; None on an env without rules."""
    with np.load(RunFolder(run_dir).evaluations) as data:
        return data["violations"].astype(float) if "violations" in data.files else None


def _curve(
    steps: np.ndarray, laps: np.ndarray, speeds: np.ndarray, lap_time_limit: float | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A run's learning curve: (timesteps, mean lap time with unfinished laps at the limit, mean
    speed, whether a lap of that evaluation did not finish)."""
    unfinished = np.isnan(laps).any(axis=1)
    shown = np.where(np.isnan(laps), lap_time_limit, laps) if lap_time_limit is not None else laps
    return steps, shown.mean(axis=1), np.nanmean(speeds, axis=1), unfinished


def _good_rounds(
    laps: np.ndarray, reference: np.ndarray, tolerance: float, violations: np.ndarray | None = None
) -> np.ndarray:
    """Per evaluation round: every lap good against the reference's time on the same lap (its
    unfinished laps, NaN, are no yardstick and left out; an unfinished lap of the run is never good,
    nor, on an env with rules, a lap with a violation)."""
    judged = ~np.isnan(reference)
    if not judged.any():
        return np.zeros(len(laps), dtype=bool)
    limit = reference[judged] * (1 + tolerance)
    run = laps[:, judged]
    good = np.all(~np.isnan(run) & (np.nan_to_num(run, nan=np.inf) <= limit), axis=1)
    if violations is not None:
        good &= np.all(violations[:, judged] == 0, axis=1)
    return good


def analyse(config: CompareConfig, results: list[JobResult], out: Path, *, log: Log = default_log) -> dict[str, Any]:
    rng = seeding.generator(config.first_seed, "analysis")
    fewest = min((sum(r.group == m for r in results) for m in config.methods), default=0)
    if fewest < MIN_SEEDS_FOR_CI:
        log(
            f"warning: {plural(fewest, 'run')} per method at the fewest: the 95% bootstrap intervals from fewer than "
            f"{MIN_SEEDS_FOR_CI} seeds are not meaningful (use --seeds {MIN_SEEDS_FOR_CI} or more for the table)"
        )
    lap_limit, varied, speed_limit = _env_facts(config)
    reference_runs = {r.seed: r for r in results if r.group == config.reference}
    reference_laps = [
        r.final["mean_lap_time_s"] for r in reference_runs.values() if r.final["mean_lap_time_s"] is not None
    ]
    if not reference_laps:
        raise UserError(f"the reference method {config.reference!r} completed no lap: good driving is undefined")
    reference_lap = float(np.mean(reference_laps))
    reference_rounds = {seed: _evaluations(r.run_dir)[1][-1] for seed, r in reference_runs.items()}
    rows = []
    curves: dict[str, list[tuple[np.ndarray, ...]]] = {m: [] for m in config.methods}
    for r in results:
        steps, laps, speeds = _evaluations(r.run_dir)
        curves[r.group].append(_curve(steps, laps, speeds, lap_limit))
        good = (
            _good_rounds(laps, reference_rounds[r.seed], config.tolerance, _violations(r.run_dir))
            if r.seed in reference_runs
            else None
        )
        reached = np.nonzero(good)[0] if good is not None else []
        final = r.final
        reference_final = reference_runs[r.seed].final_laps if r.seed in reference_runs else []
        verdicts = (
            [v for v in good_laps(r.final_laps, reference_final, config.tolerance) if v is not None]
            if (r.final_laps and len(reference_final) == len(r.final_laps))
            else []
        )
        gap = generalisation_gap(final, r.training) if r.training else {}
        reference_run = reference_runs.get(r.seed)
        reference_gap = (
            generalisation_gap(reference_run.final, reference_run.training)
            if reference_run is not None and reference_run.training
            else {}
        )
        own, ref = gap.get("mean_lap_time_s"), reference_gap.get("mean_lap_time_s")
        rows.append(
            {
                "method": r.group,
                "seed": r.seed,
                "steps_to_good": float(steps[reached[0]]) if len(reached) else None,
                "late_good_share": float(np.mean(good[-LATE_EVALUATIONS:])) if good is not None else None,
                "held_out_laps": final["episodes"],
                "held_out_good_share": float(np.mean(verdicts)) if verdicts else None,
                "final_lap_time_s": final["mean_lap_time_s"],
                "lap_time_se_s": final.get("lap_time_se_s"),
                "laps_completed_share": final.get("laps_completed_share"),
                "mean_speed_ftps": final["mean_speed_ftps"],
                "fraction_above_limit": final["fraction_above_limit"],
                "collisions": final["collisions"],
                "collisions_per_lap": final.get("collisions_per_lap"),
                "filtered_commands": final["filtered_commands"],
                "filtered_per_lap": final.get("filtered_per_lap"),
                **({"violations_per_lap": final["violations_per_lap"]} if "violations_per_lap" in final else {}),
                "training_lap_time_s": r.training["mean_lap_time_s"] if r.training else None,
                **{f"gap_{key}": value for key, value in gap.items()},
                # the training and held-out laps are different laps: the reference's own gap on the
                # very same laps (it does not learn) is the sampling part, taken off here
                "gap_vs_reference_lap_time_s": None if own is None or ref is None else own - ref,
                "wall_time_s": r.wall_time_s,
                "steps_per_s": r.steps_per_s,
            }
        )
    table: dict[str, Any] = {}
    stat_keys = [key for key in rows[0] if key not in ("method", "seed", "steps_to_good", "held_out_laps")]
    for method in config.methods:
        mine = [row for row in rows if row["method"] == method]
        entry: dict[str, Any] = {"runs": len(mine)}
        reached = [row["steps_to_good"] for row in mine if row["steps_to_good"] is not None]
        entry["reached_good"] = len(reached)
        entry["steps_to_good"] = _stat(reached, rng) if reached else None
        for key in stat_keys:
            entry[key] = _stat([row[key] for row in mine if row[key] is not None], rng)
        table[method] = entry
    ratio = steps_ratios(
        {m: [row["steps_to_good"] for row in rows if row["method"] == m] for m in config.methods},
        config.ratios,
        config.budget_timesteps,
    )
    traffic = traffic_summary([t for r in reference_runs.values() for t in r.final_traffic])
    summary = {
        "name": config.name,
        "env": config.env.model_dump(),
        "budget_timesteps": config.budget_timesteps,
        "seeds": config.seeds,
        "final_episodes": config.final_episodes,
        "held_out": True,
        "varied_traffic": varied,
        "reference": config.reference,
        "reference_lap_time_s": reference_lap,
        "good_lap_time_s": reference_lap * (1 + config.tolerance),
        "tolerance": config.tolerance,
        "methods": table,
        "steps_to_good_ratios": ratio,
        "held_out_traffic": None
        if traffic is None
        else {k: v for k, v in traffic.items() if k not in ("counts", "desired_speeds_ftps")},
    }
    # rliable's IQM and probability of improvement (lab/measure/statistics.py), on their own bootstrap stream.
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
        speed_limit_ftps=speed_limit,
        lap_time_limit_s=lap_limit,
        tolerance=config.tolerance,
        reference=config.reference,
    )
    if traffic is not None:
        laps = lap_times_by_traffic(results)
        plot_traffic(traffic, out / "traffic.png", title=f"{config.name}: held-out laps' traffic", laps=laps)
    return summary


def _env_facts(config: CompareConfig) -> tuple[float | None, bool, float | None]:
    """(the task's lap-time limit, whether its traffic varies from lap to lap, its speed limit)."""
    env = make_env(config.env.id, config.env.config)
    try:
        settings = getattr(env.unwrapped, "settings", None)
        varied = getattr(settings, "traffic", None) is not None
        return (
            getattr(env.unwrapped, "max_lap_time_s", None),
            varied,
            getattr(env.unwrapped, "speed_limit_ftps", None),
        )
    finally:
        env.close()


def _stat(values: list[float], rng: np.random.Generator) -> dict[str, Any] | None:
    if not values:
        return None
    low, high = bootstrap_ci(values, rng)
    return {"mean": float(np.mean(values)), "ci95": [low, high], "n": len(values)}


def steps_ratios(
    steps: dict[str, list[float | None]], pairs: list[tuple[str, str]], budget: int
) -> dict[str, Any] | None:
    """For each pair ``(A, B)`` of the config's ``ratios``: A's mean steps to good driving over B's.

    ``steps`` holds each method's runs (None: never reached good driving). A run that never reached
    counts at the budget, so a method with such runs has a mean that is a lower bound: the ratio is then
    "at least" (only A's runs short of it), "at most" (only B's) or neither bound (both). The
    means of the runs that reached alone would compare different subsets of seeds. Undefined when
    either method never reached good driving in any run.
    """
    ratios = {}
    for first, second in pairs:
        ratios[f"{first}/{second}"] = _ratio(first, second, steps, budget)
    return ratios or None


def _ratio(first: str, second: str, steps: dict[str, list[float | None]], budget: int) -> dict[str, Any]:
    a, b = steps[first], steps[second]
    if all(x is None for x in a) or all(x is None for x in b):
        who = first if all(x is None for x in a) else second
        return {"ratio": None, "note": f"{who} never reached good driving"}
    never = {first: sum(x is None for x in a), second: sum(x is None for x in b)}
    mean_a, mean_b = (float(np.mean([budget if x is None else x for x in runs])) for runs in (a, b))
    bound = {(True, False): "at least", (False, True): "at most", (True, True): "neither"}.get(
        (never[first] > 0, never[second] > 0)
    )
    entry: dict[str, Any] = {"ratio": mean_a / mean_b}
    if bound is not None:
        short = ", ".join(f"{m} {n} of {len(steps[m])}" for m, n in never.items() if n)
        entry["bound"] = bound
        entry["note"] = f"runs that never reached good driving count at the {budget:,}-step budget: {short}"
    return entry


def _fmt(stat: dict[str, Any] | None, digits: int = 1, scale: float = 1.0, *, missing: str = "n/a") -> str:
    """``mean [lo, hi]``; ``missing`` where there is no figure (steps to good driving: "never"; a
    measure an older sweep did not record: "n/a")."""
    if stat is None:
        return missing
    m, (lo, hi) = stat["mean"] * scale, stat["ci95"]
    if np.isnan(lo):
        return f"{m:.{digits}f}"
    return f"{m:.{digits}f} [{lo * scale:.{digits}f}, {hi * scale:.{digits}f}]"


def _pct(stat: dict[str, Any] | None, digits: int) -> str:
    return "n/a" if stat is None else f"{_fmt(stat, digits, 100)}%"


def terminal_summary(summary: dict[str, Any]) -> str:
    """A few short lines for the terminal (the full table is table.md): per method, the runs that
    reached good driving, the steps it took and the held-out lap time; then the ratios."""
    lines = [
        f"{summary['name']}: {summary['env']['id']}, {summary['budget_timesteps']} steps per run, "
        f"{plural(summary['seeds'], 'seed')}; good driving within {100 * summary['tolerance']:.0f}% of "
        f"{summary['reference']}'s lap time ({summary['reference_lap_time_s']:.2f} s)"
    ]
    width = max(len(m) for m in summary["methods"])
    for method, e in summary["methods"].items():
        lines.append(
            f"  {method:<{width}}  good {e['reached_good']}/{e['runs']}, steps to good "
            f"{_fmt(e['steps_to_good'], 0, missing='never')}, held-out lap {_fmt(e['final_lap_time_s'], 2)} s"
        )
    for key, r in (summary.get("steps_to_good_ratios") or {}).items():
        text = "undefined" if r["ratio"] is None else f"{r.get('bound', '').replace('neither', '')} {r['ratio']:.1f}x"
        lines.append(f"  steps to good driving, {key}: {text.strip()}")
    return "\n".join(lines)


def markdown_table(summary: dict[str, Any]) -> str:
    n = summary.get("final_episodes")
    laps = f"{n} held-out laps per run" if n else "held-out laps"
    fixed = "" if summary.get("varied_traffic", True) else " (fixed traffic: every lap is the same lap)"
    rules = any("violations_per_lap" in e for e in summary["methods"].values())  # pharos-street-v0
    without_violations = " or a traffic-rule violation" if rules else ""
    lines = [
        f"Task {summary['env']['id']}, {summary['budget_timesteps']} real steps per run, "
        f"{plural(summary['seeds'], 'seed')}. "
        f"Final figures on {laps}{fixed}: reset seeds from each run's final_evaluation stream, never trained on "
        f"(lab/run/seeding.py). Good driving, per lap: completed without a collision{without_violations} within "
        f"{100 * summary['tolerance']:.0f}% of {summary['reference']}'s time on the same lap "
        f"({summary['reference']} mean {summary['reference_lap_time_s']:.2f} s). Mean [95% bootstrap CI] over runs.",
        "",
        "| method | runs reaching good | steps to good driving | late good laps | held-out good laps "
        "| held-out lap time (s) | mean speed (ft/s) | time above limit | collisions / lap | "
        + ("violations / lap | " if rules else "")
        + "filtered / lap | training time (s) | env steps/s |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|" + ("---|" if rules else ""),
    ]
    for method, e in summary["methods"].items():
        violations = f"| {_fmt(e.get('violations_per_lap'), 2)} " if rules else ""
        lines.append(
            f"| {method} | {e['reached_good']}/{e['runs']} | {_fmt(e['steps_to_good'], 0, missing='never')} "
            f"| {_pct(e['late_good_share'], 0)} | {_pct(e.get('held_out_good_share'), 0)} "
            f"| {_fmt(e['final_lap_time_s'], 2)} "
            f"| {_fmt(e['mean_speed_ftps'])} | {_pct(e['fraction_above_limit'], 1)} "
            f"| {_fmt(e.get('collisions_per_lap'), 2)} {violations}"
            f"| {_fmt(e.get('filtered_per_lap'), 1)} | {_fmt(e['wall_time_s'], 1)} | {_fmt(e['steps_per_s'], 0)} |"
        )
    if any(e.get("gap_mean_lap_time_s") for e in summary["methods"].values()):
        lines += [
            "",
            "Generalisation gap: held-out laps minus as many of the run's own training laps, replayed "
            "(positive lap time: slower on laps never trained on).",
            "",
            f"`lap time gap less {summary['reference']}'s`: the same gap minus the reference's own on the very "
            "same laps (it does not learn, so its gap is how different the two sets of laps are).",
            "",
            "| method | held-out lap time (s) | training lap time (s) | lap time gap (s) "
            f"| lap time gap less {summary['reference']}'s (s) | mean speed gap (ft/s) "
            "| collisions / lap gap | filtered / lap gap | laps completed gap |",
            "|---|---|---|---|---|---|---|---|---|",
        ]
        for method, e in summary["methods"].items():
            lines.append(
                f"| {method} | {_fmt(e['final_lap_time_s'], 2)} | {_fmt(e.get('training_lap_time_s'), 2)} "
                f"| {_fmt(e.get('gap_mean_lap_time_s'), 2)} | {_fmt(e.get('gap_vs_reference_lap_time_s'), 2)} "
                f"| {_fmt(e.get('gap_mean_speed_ftps'), 2)} "
                f"| {_fmt(e.get('gap_collisions_per_lap'), 2)} | {_fmt(e.get('gap_filtered_per_lap'), 2)} "
                f"| {_fmt(e.get('gap_laps_completed_share'), 0, 100)}% |"
            )
    ratios = summary.get("steps_to_good_ratios", summary.get("dqn_to_icarus_steps_ratio"))  # the older name
    if ratios:
        lines.append("")
        for key, r in ratios.items():
            dqn, icarus = key.split("/")
            if r["ratio"] is None:
                text = f"undefined ({r['note']})"
            elif "bound" in r:
                bound = "" if r["bound"] == "neither" else f"{r['bound']} "
                text = f"{bound}{r['ratio']:.1f}x ({r['note']})"
            else:
                text = f"{r['ratio']:.1f}x"
            lines.append(f"- steps to good driving, {dqn} / {icarus}: {text}")
    lines += rliable_markdown(summary.get("rliable"))
    traffic = summary.get("held_out_traffic")
    if traffic:
        lines.append("")
        lines.append(
            f"Held-out traffic ({traffic['laps']} laps, traffic.png): {traffic['count_mean']:.1f} zombies a lap "
            f"({traffic['count_range'][0]}..{traffic['count_range'][1]}), desired speeds "
            + (
                f"{traffic['speed_mean_ftps']:.1f} ft/s on average "
                f"({traffic['speed_range_ftps'][0]:.1f}..{traffic['speed_range_ftps'][1]:.1f})."
                if traffic["speed_mean_ftps"] is not None
                else "none (no zombie)."
            )
        )
    lines.append("")
    lines.append(
        "`never`: no run of the method reached good driving within the budget "
        "(runs that never did are counted in `runs reaching good`, not dropped). "
        f"`late good laps`: share of each run's last {LATE_EVALUATIONS} evaluations that were good driving. "
        "`held-out good laps`: share of the held-out laps that were good driving."
    )
    return "\n".join(lines) + "\n"
