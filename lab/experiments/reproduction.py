"""``icarus reproduce``: the paper's section 4 experiment, bias from past experience or not.

N runs per condition (default 12, as in the paper), run i of every condition with seed
``first_seed + i`` and the same budget, trained by the sweep engine (:mod:`lab.run.sweep`: the
ordinary training runner, one run folder each, in a process pool). Each run's settling distance
comes from :mod:`lab.measure.settling`; the
table gives mean, standard deviation and a 95% bootstrap interval per condition, the paired
relative reduction with its own interval, and the paper's figures beside them.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import Field, field_validator

from icarus_common.atomic import atomic_write_text
from icarus_common.errors import ConfigError, UserError, validate_model
from lab.measure.plots import plot_runs_grid
from lab.measure.settling import (
    CLIMB_TO_FTPS,
    NEAR_LIMIT_FTPS,
    OVERSHOOT_FTPS,
    Settling,
    SettlingCriterion,
    after_settling,
    best_reachable_speed,
    climb_accelerations,
    settling_point,
)
from lab.measure.statistics import bootstrap_ci, paired_relative_reduction
from lab.run import seeding
from lab.run.experiment import StrictModel, apply_overrides, load_experiment_data, validate_experiment
from lab.run.run_folder import RunFolder
from lab.run.sweep import (
    JobResult,
    Log,
    check_sweep_folder,
    default_log,
    make_jobs,
    read_results,
    run_sweep,
    slug,
    write_outputs,
)
from lab.run.trajectory_log import read_trajectory
from lab.run.yaml_io import load_yaml_file

#: section 4: "In a total of 12 runs, the average distance travelled before settling at the
#: optimal speed was 4897 feet. With bias from past experience, this distance ... dropped to 3436"
PAPER_RUNS = 12
#: runs per condition below which a 95% bootstrap interval is flagged as not meaningful
MIN_RUNS_FOR_CI = 3
PAPER_SETTLING_FT = {"without bias": 4897.0, "with bias": 3436.0}
PAPER_REDUCTION = 1 - 3436.0 / 4897.0
#: section 3: after a reset "the average acceleration is in the region of 15 ft/s^2"
PAPER_REACCELERATION_FTPS2 = 15.0
#: the climb measures, per run: (CSV column, what it averages)
#: the settling definition's defaults, written once in lab/measure/settling.py
_CRITERION = SettlingCriterion()
CLIMBS = (
    ("climb_first_lap_ftps2", "first lap"),
    ("climb_first_reset_ftps2", "after the first reset"),
    ("climb_later_resets_ftps2", "after later resets"),
)


class SettlingSection(StrictModel):
    """The knobs of :class:`lab.measure.settling.SettlingCriterion`; its docstring says what each means and
    gives the defaults (``SettlingCriterion.lenient()``: the first definition, kept for comparison,
    ``configs/reproduce_lenient.yaml``)."""

    band_ftps: float = Field(_CRITERION.band_ftps, gt=0)
    min_stretch_ft: float = Field(_CRITERION.min_stretch_ft, gt=0)
    max_excursion_steps: int = Field(_CRITERION.max_excursion_steps, ge=0)
    max_overshoot_ftps: float | None = Field(_CRITERION.max_overshoot_ftps, ge=0, description="None: off")
    max_departure_ft: float | None = Field(_CRITERION.max_departure_ft, ge=0, description="None: off")
    max_mean_offset_ftps: float | None = Field(_CRITERION.max_mean_offset_ftps, ge=0, description="None: off")


class ReproduceConfig(StrictModel):
    """The reproduction: a base experiment file and one override set per condition."""

    experiment: str = Field(..., description="base experiment file, relative to this file")
    overrides: list[str] = Field(
        default_factory=list, description="--set-style overrides of the base experiment, for every condition"
    )
    runs: int = Field(PAPER_RUNS, gt=0)
    first_seed: int = Field(0, ge=0)
    conditions: dict[str, list[str]] = Field(
        default_factory=lambda: {
            "without bias": ["agent.bias_from_past_experience=false"],
            "with bias": ["agent.bias_from_past_experience=true"],
        },
        description="condition name -> --set overrides; the first is the baseline",
    )
    settling: SettlingSection = SettlingSection()
    plots_per_condition: int = Field(3, ge=0)
    workers: int = Field(2, gt=0)

    @field_validator("conditions")
    @classmethod
    def _two_or_more(cls, value: dict[str, list[str]]) -> dict[str, list[str]]:
        if len(value) < 2:
            raise ValueError("needs at least two conditions (the first is the baseline)")
        return value


def load_reproduce_config(path: Path, overrides: list[str] = ()) -> tuple[ReproduceConfig, dict[str, Any]]:
    """The reproduction config (``--set`` overrides applied) and its base experiment mapping."""
    data = load_yaml_file(path)
    if isinstance(data, dict):
        data = apply_overrides(data, overrides, source=str(path))
    config = validate_model(ReproduceConfig, data, source=str(path))
    base_path = (Path(path).parent / config.experiment).resolve()
    base = load_experiment_data(base_path)
    if not isinstance(base, dict):
        raise ConfigError("must be a mapping of sections", source=str(base_path))
    return config, base


def condition_experiments(config: ReproduceConfig, base: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """Condition -> its experiment mapping (the base with the shared and the condition's overrides),
    validated up front, the env built once."""
    experiments = {}
    for i, (condition, overrides) in enumerate(config.conditions.items()):
        data = apply_overrides(
            base, [*config.overrides, *overrides, "output.plot=false", "output.checkpoint_interval=0"]
        )
        validate_experiment(data, source=f"{config.experiment} [{condition}]", check_env=i == 0)
        experiments[condition] = data
    return experiments


def reproduce(
    config: ReproduceConfig,
    base: dict[str, Any],
    out: Path,
    *,
    reanalyse: Path | None = None,
    log: Log = default_log,
    backend: str = "process",
    address: str | None = None,
    progress: bool = False,
) -> dict[str, Any]:
    """Train every run into ``out/runs`` and analyse into ``out`` (a reproduction already in ``out``
    is resumed: its finished runs are kept). With ``reanalyse=DIR``, train
    nothing: re-measure the runs of the sweep in ``DIR`` (for another settling criterion; the
    trajectories do not depend on it) and write the analysis to ``out``. ``DIR`` may hold more seeds
    than ``config.runs``: the first ``config.runs`` from ``first_seed`` are re-measured, which is
    exactly the smaller reproduction (each run depends only on its own seed)."""
    out = Path(out)
    experiments = condition_experiments(config, base)
    if reanalyse is not None:
        check_sweep_folder(out, "reproduction", analysis=True)
        seeds = range(config.first_seed, config.first_seed + config.runs)
        # the first N seeds of a larger sweep are the N-run reproduction: runs do not depend on each other
        results = [r for r in read_results(reanalyse) if r.group in experiments and r.seed in seeds]
        missing = [r.run_dir for r in results if not RunFolder(r.run_dir).trajectory.exists()]
        if missing or len(results) != len(experiments) * config.runs:
            raise UserError(
                f"--reanalyse: {reanalyse} does not hold {config.runs} finished runs per condition "
                + (f"({len(missing)} missing, e.g. {missing[0]})" if missing else f"({len(results)} runs)")
            )
        return analyse(config, experiments, results, out, log=log)
    jobs = make_jobs(out, experiments, range(config.first_seed, config.first_seed + config.runs))
    check_sweep_folder(out, "reproduction")
    workers = min(config.workers, len(jobs))
    log(f"{len(jobs)} runs ({config.runs} per condition) on {workers} worker{'s' * (workers != 1)}")
    results = run_sweep(
        jobs,
        out,
        workers=config.workers,
        what="reproduction",
        log=log,
        backend=backend,
        address=address,
        progress=progress,
    )
    return analyse(config, experiments, results, out, log=log)


def _target_speed(data: dict[str, Any]) -> tuple[float, float, float]:
    """(speed limit, best reachable speed, decision interval) of the base experiment's env."""
    experiment = validate_experiment(data, check_env=False)
    env = experiment.make_env()
    try:
        unwrapped = env.unwrapped
        limit = float(unwrapped.speed_limit_ftps)
        interval = float(unwrapped.decision_interval_s)
        target = best_reachable_speed(limit, unwrapped.accelerations_ftps2, interval)
    finally:
        env.close()
    return limit, target, interval


def analyse(
    config: ReproduceConfig,
    experiments: dict[str, dict[str, Any]],
    results: list[JobResult],
    out: Path,
    *,
    log: Log = default_log,
) -> dict[str, Any]:
    """Settling distances, the table, the figures; everything written to ``out``."""
    if config.runs < MIN_RUNS_FOR_CI:
        log(
            f"warning: {config.runs} run(s) per condition: the 95% bootstrap intervals from fewer than "
            f"{MIN_RUNS_FOR_CI} runs are not meaningful (use --runs {MIN_RUNS_FOR_CI} or more for the table)"
        )
    criterion = SettlingCriterion(**config.settling.model_dump())
    limit, target, interval = _target_speed(next(iter(experiments.values())))
    rows = []
    trajectories: dict[str, list[tuple[int, dict, Settling]]] = {c: [] for c in config.conditions}
    for result in sorted(results, key=lambda r: (list(config.conditions).index(r.group), r.seed)):
        condition, seed, run_dir = result.group, result.seed, result.run_dir
        columns = read_trajectory(RunFolder(run_dir).trajectory)
        result = settling_point(
            columns["cumulative_distance_ft"],
            columns["speed_ftps"],
            columns["lap"],
            target_ftps=target,
            criterion=criterion,
        )
        total = float(columns["cumulative_distance_ft"][-1]) if len(columns["step"]) else 0.0
        climbs = climb_accelerations(columns["speed_ftps"], columns["lap"], decision_interval_s=interval)
        later = [a for a in climbs[2:] if a is not None]
        after = (
            after_settling(columns["speed_ftps"], columns["lap"], result.step_index, speed_limit_ftps=limit)
            if result.settled
            else None
        )
        rows.append(
            {
                "condition": condition,
                "seed": seed,
                "settled": result.settled,
                "settling_distance_ft": result.distance_ft,
                "distance_driven_ft": total,
                "steps": int(columns["step"][-1]) if len(columns["step"]) else 0,
                "climb_first_lap_ftps2": climbs[0] if climbs else None,
                "climb_first_reset_ftps2": climbs[1] if len(climbs) > 1 else None,
                "climb_later_resets_ftps2": float(np.mean(later)) if later else None,
                "near_limit_share_after": after.share_near_limit if after else None,
                "max_speed_after_ftps": after.max_speed_ftps if after else None,
                "exceeded_after": after.exceeded if after else None,
                "run_dir": str(run_dir),
            }
        )
        trajectories[condition].append((seed, columns, result))
    summary = summarise(config, rows)
    summary["speed_limit_ftps"] = limit
    summary["target_speed_ftps"] = target
    summary["decision_interval_s"] = interval
    summary["criterion"] = config.settling.model_dump()
    write_outputs(out, rows=rows, csv_name="settling.csv", summary=summary, table=markdown_table(summary))
    figures = []
    shown = [cols for runs in trajectories.values() for _, cols, _ in runs[: config.plots_per_condition]]
    top = max((float(np.max(c["speed_ftps"], initial=0.0)) for c in shown), default=limit)
    for index, (condition, runs) in enumerate(trajectories.items()):
        if not config.plots_per_condition:
            break
        panels = [
            (
                f"{condition}, seed {seed}: "
                + (f"settled at {r.distance_ft:.0f} ft" if r.settled else "did not settle"),
                cols,
                r.distance_ft,
            )
            for seed, cols, r in runs[: config.plots_per_condition]
        ]
        name = f"figure{4 + index}_{slug(condition)}.png"
        plot_runs_grid(
            panels,
            out / name,
            speed_limit_ftps=limit,
            suptitle=f"Figure {4 + index}: speed versus distance, {condition} (one y-scale in both figures)",
            speed_max_ftps=top,  # the same for every figure, so Figures 4 and 5 compare at a glance
            decision_interval_s=interval,
        )
        figures.append(name)
    summary["figures"] = figures
    atomic_write_text(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    return summary


def summarise(config: ReproduceConfig, rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Per condition: mean/std/CI of settling distance; unsettled runs count at the distance they
    drove (a lower bound, marked) and are reported, never dropped."""
    rng = seeding.generator(config.first_seed, "analysis")
    # the claims' bootstrap on a child of the analysis stream, so the intervals above stay put
    claims_rng = np.random.default_rng(seeding.stream(config.first_seed, "analysis").spawn(1)[0])
    conditions: dict[str, Any] = {}
    values: dict[str, np.ndarray] = {}
    for condition in config.conditions:
        mine = sorted((r for r in rows if r["condition"] == condition), key=lambda r: r["seed"])
        distances = np.array(
            [r["settling_distance_ft"] if r["settled"] else r["distance_driven_ft"] for r in mine], dtype=float
        )
        values[condition] = distances
        settled = sum(r["settled"] for r in mine)
        low, high = bootstrap_ci(distances, rng)
        conditions[condition] = {
            "runs": len(mine),
            "settled": settled,
            "mean_ft": float(distances.mean()),
            "std_ft": float(distances.std(ddof=1)) if len(distances) > 1 else float("nan"),
            "ci95_ft": [low, high],
            "censored": settled < len(mine),
            "paper_mean_ft": PAPER_SETTLING_FT.get(condition),
            "claims": claims(mine, claims_rng),
        }
    names = list(config.conditions)
    baseline = names[0]
    reductions = {}
    for other in names[1:]:
        point, (low, high) = paired_relative_reduction(values[baseline], values[other], rng)
        reductions[other] = {"vs": baseline, "reduction": point, "ci95": [low, high]}
    return {
        "runs_per_condition": config.runs,
        "first_seed": config.first_seed,
        "conditions": conditions,
        "reductions": reductions,
        "paper": {
            "runs": PAPER_RUNS,
            "settling_ft": PAPER_SETTLING_FT,
            "reduction": PAPER_REDUCTION,
            "reacceleration_ftps2": PAPER_REACCELERATION_FTPS2,
        },
        "measures": {
            "climb_to_ftps": CLIMB_TO_FTPS,
            "near_limit_ftps": NEAR_LIMIT_FTPS,
            "overshoot_ftps": OVERSHOOT_FTPS,
        },
    }


def claims(rows: list[dict[str, Any]], rng: np.random.Generator) -> dict[str, Any]:
    """The section 3 claims over one condition's runs: each climb measure's mean (95% bootstrap CI)
    and median over the runs that have it; after settling, the mean share of cruising time near the
    limit and how many settled runs exceed it by more than ``OVERSHOOT_FTPS``."""
    out: dict[str, Any] = {}
    for column, _ in CLIMBS:
        values = np.array([r[column] for r in rows if r.get(column) is not None], dtype=float)
        out[column] = {
            "runs": len(values),
            "mean": float(values.mean()) if len(values) else float("nan"),
            "median": float(np.median(values)) if len(values) else float("nan"),
            "ci95": list(bootstrap_ci(values, rng)),
        }
    settled = [r for r in rows if r["settled"] and r.get("near_limit_share_after") is not None]
    shares = np.array([r["near_limit_share_after"] for r in settled], dtype=float)
    shares = shares[~np.isnan(shares)]
    out["near_limit_share_after"] = {
        "runs": len(shares),
        "mean": float(shares.mean()) if len(shares) else float("nan"),
        "ci95": list(bootstrap_ci(shares, rng)),
    }
    out["exceeded_after"] = {"runs": sum(bool(r["exceeded_after"]) for r in settled), "of": len(settled)}
    return out


def markdown_table(summary: dict[str, Any]) -> str:
    lines = [
        "| condition | runs settled | mean settling distance (ft) | std (ft) | 95% CI (ft) | paper (12 runs) |",
        "|---|---|---|---|---|---|",
    ]
    for name, c in summary["conditions"].items():
        mark = ">= " if c["censored"] else ""
        paper = f"{c['paper_mean_ft']:.0f} ft" if c["paper_mean_ft"] else "-"
        lines.append(
            f"| {name} | {c['settled']}/{c['runs']} | {mark}{c['mean_ft']:.0f} | {c['std_ft']:.0f} "
            f"| {c['ci95_ft'][0]:.0f} – {c['ci95_ft'][1]:.0f} | {paper} |"
        )
    lines.append("")
    lines.append("| reduction | measured | 95% CI (paired bootstrap) | paper |")
    lines.append("|---|---|---|---|")
    for name, r in summary["reductions"].items():
        lines.append(
            f"| {name} vs {r['vs']} | {100 * r['reduction']:.1f}% "
            f"| {100 * r['ci95'][0]:.1f}% – {100 * r['ci95'][1]:.1f}% "
            f"| {100 * summary['paper']['reduction']:.0f}% |"
        )
    if any(c["censored"] for c in summary["conditions"].values()):
        lines.append("")
        lines.append("`>=`: some runs never settled within the budget; they count at the distance they drove.")
    if all("claims" in c for c in summary["conditions"].values()):
        lines.append("")
        lines.extend(claims_table(summary))
    return "\n".join(lines) + "\n"


def claims_table(summary: dict[str, Any]) -> list[str]:
    """The paper's section 3 statements beside what the runs do (mean [95% CI], median)."""
    names = list(summary["conditions"])
    m = summary["measures"]
    limit = summary.get("speed_limit_ftps", 66.0)
    paper = summary["paper"]["reacceleration_ftps2"]
    lines = [
        "| section 3 measure | " + " | ".join(names) + " | paper |",
        "|---|" + "---|" * len(names) + "---|",
    ]
    said = {
        "climb_first_lap_ftps2": '"the first time ... it accelerates slowly"',
        "climb_first_reset_ftps2": f'"accelerate quite rapidly", "in the region of {paper:.0f} ft/s²"',
        "climb_later_resets_ftps2": f'"in the region of {paper:.0f} ft/s²"',
    }
    for column, what in CLIMBS:
        cells = []
        for name in names:
            c = summary["conditions"][name]["claims"][column]
            runs = summary["conditions"][name]["runs"]
            cells.append(
                f"{c['mean']:.1f} [{c['ci95'][0]:.1f}, {c['ci95'][1]:.1f}], median {c['median']:.1f}"
                + (f" ({c['runs']}/{runs} runs)" if c["runs"] < runs else "")
            )
        lines.append(
            f"| mean acceleration 0 → {m['climb_to_ftps']:.0f} ft/s, {what} (ft/s²) | "
            + " | ".join(cells)
            + f" | {said[column]} |"
        )
    cells = []
    for name in names:
        c = summary["conditions"][name]["claims"]["near_limit_share_after"]
        cells.append(f"{100 * c['mean']:.0f}% [{100 * c['ci95'][0]:.0f}, {100 * c['ci95'][1]:.0f}]")
    lines.append(
        f"| cruising time within ±{m['near_limit_ftps']:g} ft/s of the {limit:g} ft/s limit after settling | "
        + " | ".join(cells)
        + ' | "once the robot reaches the speed limit it oscillates about that speed" |'
    )
    cells = []
    for name in names:
        c = summary["conditions"][name]["claims"]["exceeded_after"]
        cells.append(f"{c['runs']}/{c['of']} settled runs")
    lines.append(
        f"| runs exceeding the limit by > {m['overshoot_ftps']:g} ft/s after settling | "
        + " | ".join(cells)
        + " | none (it oscillates about the limit) |"
    )
    overshoot = summary.get("criterion", {}).get("max_overshoot_ftps")
    if overshoot is not None and overshoot <= m["overshoot_ftps"]:
        lines.append("")
        lines.append(
            f"No settled run exceeds the limit by > {m['overshoot_ftps']:g} ft/s afterwards by construction: "
            f"settling.max_overshoot_ftps = {overshoot:g} puts the settling point after the last such speeding."
        )
    return lines


#: the sensitivity table's rows: one knob of the settling definition moved at a time from the
#: default (lab/measure/settling.py), and the first definition whole
SENSITIVITY_GRID: tuple[tuple[str, dict[str, Any]], ...] = (
    ("default (new definition)", {}),
    ("band_ftps=1.25", {"band_ftps": 1.25}),
    ("band_ftps=5", {"band_ftps": 5.0}),
    ("min_stretch_ft=500", {"min_stretch_ft": 500.0}),
    ("min_stretch_ft=2000", {"min_stretch_ft": 2000.0}),
    ("min_stretch_ft=3500", {"min_stretch_ft": 3500.0}),
    ("max_excursion_steps=0", {"max_excursion_steps": 0}),
    ("max_excursion_steps=1", {"max_excursion_steps": 1}),
    ("max_excursion_steps=6", {"max_excursion_steps": 6}),
    ("max_overshoot_ftps=10", {"max_overshoot_ftps": 10.0}),
    ("max_overshoot_ftps=30", {"max_overshoot_ftps": 30.0}),
    ("max_overshoot_ftps=null (off)", {"max_overshoot_ftps": None}),
    ("max_departure_ft=500", {"max_departure_ft": 500.0}),
    ("max_departure_ft=2000", {"max_departure_ft": 2000.0}),
    ("max_departure_ft=null (off)", {"max_departure_ft": None}),
    ("both for-good checks off", {"max_overshoot_ftps": None, "max_departure_ft": None}),
    ("max_mean_offset_ftps=1.25", {"max_mean_offset_ftps": 1.25}),
    ("max_mean_offset_ftps=5", {"max_mean_offset_ftps": 5.0}),
    ("max_mean_offset_ftps=null (off)", {"max_mean_offset_ftps": None}),
    ("lenient (first definition)", dataclasses.asdict(SettlingCriterion.lenient())),
    ("lenient, max_excursion_steps=0", {**dataclasses.asdict(SettlingCriterion.lenient()), "max_excursion_steps": 0}),
    ("lenient, max_excursion_steps=6", {**dataclasses.asdict(SettlingCriterion.lenient()), "max_excursion_steps": 6}),
)
SENSITIVITY_RUNS = (12, 30, 100)
#: z for a two-sided 95% interval, and for 80% power at that level
Z95, Z_POWER80 = 1.96, 0.8416


def sensitivity(
    config: ReproduceConfig,
    base: dict[str, Any],
    source: Path,
    out: Path,
    *,
    runs: tuple[int, ...] = SENSITIVITY_RUNS,
    log: Log = default_log,
) -> dict[str, Any]:
    """Re-measure the sweep in ``source`` under every row of :data:`SENSITIVITY_GRID`, on its first
    12, 30 and 100 seeds (each exactly that reproduction, see :func:`reproduce`), and write
    ``sensitivity.md`` and ``sensitivity.json`` to ``out``: the paired reduction with its 95%
    interval per row and sample size, and a power statement per row from the largest sample."""
    experiments = condition_experiments(config, base)
    largest = max(runs)
    seeds = range(config.first_seed, config.first_seed + largest)
    results = [r for r in read_results(source) if r.group in experiments and r.seed in seeds]
    if len(results) != len(experiments) * largest:
        raise UserError(f"--sensitivity: {source} does not hold {largest} runs per condition ({len(results)} runs)")
    _, target, _ = _target_speed(next(iter(experiments.values())))
    trajectories = [(r, read_trajectory(RunFolder(r.run_dir).trajectory)) for r in results]
    log(f"re-measuring {len(trajectories)} runs under {len(SENSITIVITY_GRID)} settling criteria")
    table = []
    for name, knobs in SENSITIVITY_GRID:
        settling = {**config.settling.model_dump(), **knobs}
        criterion = SettlingCriterion(**settling)
        rows = []
        for result, columns in trajectories:
            s = settling_point(
                columns["cumulative_distance_ft"],
                columns["speed_ftps"],
                columns["lap"],
                target_ftps=target,
                criterion=criterion,
            )
            rows.append(
                {
                    "condition": result.group,
                    "seed": result.seed,
                    "settled": s.settled,
                    "settling_distance_ft": s.distance_ft,
                    "distance_driven_ft": float(columns["cumulative_distance_ft"][-1]),
                }
            )
        cells = {}
        for n in runs:
            sub = config.model_copy(update={"runs": n})
            mine = [r for r in rows if r["seed"] < config.first_seed + n]
            summary = summarise(sub, mine)
            cells[str(n)] = {"conditions": summary["conditions"], "reductions": summary["reductions"]}
        table.append({"row": name, "criterion": settling, "by_runs": cells, "power": power(cells[str(largest)])})
    document = {"source": str(source), "runs": list(runs), "target_speed_ftps": target, "rows": table}
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(out / "sensitivity.json", json.dumps(document, indent=2) + "\n")
    atomic_write_text(out / "sensitivity.md", sensitivity_table(document))
    return document


def power(cell: dict[str, Any]) -> dict[str, Any]:
    """Runs per condition the measured reduction needs for a 95% interval that excludes zero: the
    interval's half-width shrinks as ``1 / sqrt(n)``, so from ``n`` runs with half-width ``h`` and
    point ``r``, ``n (h / r)^2`` runs put the bound at zero for this very estimate, and
    ``n ((1.96 + 0.84) / 1.96 * h / r)^2`` exclude zero in 80% of repetitions (normal approximation)."""
    reduction = next(iter(cell["reductions"].values()))
    n = next(iter(cell["conditions"].values()))["runs"]
    point = reduction["reduction"]
    half = (reduction["ci95"][1] - reduction["ci95"][0]) / 2
    if not point > 0 or not half > 0:
        return {"runs_for_ci_excluding_zero": None, "runs_for_80pct_power": None}
    ratio = half / point
    return {
        "runs_for_ci_excluding_zero": math.ceil(n * ratio**2),
        "runs_for_80pct_power": math.ceil(n * ((Z95 + Z_POWER80) / Z95 * ratio) ** 2),
    }


def sensitivity_table(document: dict[str, Any]) -> str:
    runs = document["runs"]
    largest = str(max(runs))
    lines = [
        "| settling criterion (one knob moved from the default) | "
        + " | ".join(f"reduction, {n} runs [95% CI]" for n in runs)
        + f" | without / with bias, {largest} runs (ft) | runs needed: CI excludes 0 / 80% power |",
        "|---|" + "---|" * len(runs) + "---|---|",
    ]
    for row in document["rows"]:
        cells = []
        for n in runs:
            r = next(iter(row["by_runs"][str(n)]["reductions"].values()))
            cells.append(f"{100 * r['reduction']:.1f}% [{100 * r['ci95'][0]:.1f}, {100 * r['ci95'][1]:.1f}]")
        conditions = list(row["by_runs"][largest]["conditions"].values())
        means = " / ".join(
            (">= " if c["censored"] else "")
            + f"{c['mean_ft']:.0f}"
            + (f" ({c['settled']}/{c['runs']})" if c["censored"] else "")
            for c in conditions
        )
        p = row["power"]
        need = (
            f"{p['runs_for_ci_excluding_zero']} / {p['runs_for_80pct_power']}"
            if p["runs_for_ci_excluding_zero"] is not None
            else "- (no reduction)"
        )
        lines.append(f"| {row['row']} | " + " | ".join(cells) + f" | {means} | {need} |")
    lines.append("")
    lines.append(
        f"Runs needed (per condition): from the {largest}-run interval, scaled as 1/sqrt(n); the first figure puts "
        "the lower bound of the 95% interval at zero for the measured reduction, the second excludes zero in 80% "
        "of repetitions (normal approximation)."
    )
    return "\n".join(lines) + "\n"


class AblationConfig(StrictModel):
    """Rows of an ablation: each a set of ``overrides`` of the reproduction's base experiment."""

    runs: int = Field(30, gt=0, description="runs per condition and row")
    rows: dict[str, list[str]] = Field(..., min_length=1, description="row name -> --set overrides")
    table: str = Field(
        "reacceleration",
        pattern=r"^[A-Za-z0-9][A-Za-z0-9._-]*$",
        description="the table's folder, results/ablations/<table> (table.md, ablation.json)",
    )
    definitions: dict[str, SettlingSection] = Field(
        default_factory=dict,
        description="settling definitions to measure every row under, name -> the settling.* keys moved from the "
        "reproduction config's ({}: the config's own); the first into the row's folder, each other into "
        "<folder>-<name>; empty: the config's own only",
    )


def ablation(
    config: ReproduceConfig,
    base: dict[str, Any],
    ablation_config: AblationConfig,
    results_dir: Path,
    *,
    baseline: Path | None = None,
    log: Log = default_log,
) -> dict[str, Any]:
    """Each row into ``results_dir/ablations/<row>``: trained if it holds no runs yet, otherwise
    re-measured (the settling definition may have changed since), and re-measured under every further
    definition into ``<row>-<name>``. The table (the baseline row from ``baseline``, a reproduction
    with at least as many runs, re-measured on its first seeds into ``results_dir/reproduce/<runs>``,
    or in place if that is ``baseline`` itself) goes to ``results_dir/ablations/<table>``."""
    results_dir = Path(results_dir)
    rows: list[tuple[str, str, list[str], dict[str, Any]]] = []
    plain = config.model_copy(update={"runs": ablation_config.runs, "plots_per_condition": 0})
    definitions = {
        name: plain.model_copy(
            update={
                "settling": SettlingSection(**{**config.settling.model_dump(), **knobs.model_dump(exclude_unset=True)})
            }
        )
        for name, knobs in (ablation_config.definitions or {"": SettlingSection()}).items()
    }
    for overrides in ablation_config.rows.values():  # every row's experiments valid before anything is written
        condition_experiments(plain.model_copy(update={"overrides": [*config.overrides, *overrides]}), base)
    first = next(iter(definitions))
    if baseline is not None:  # its first seeds are the baseline reproduction, written to results/reproduce/<runs>
        for name, measured in definitions.items():
            out = results_dir / "reproduce" / (str(ablation_config.runs) + (f"-{name}" if name != first else ""))
            if out.resolve() == Path(baseline).resolve():  # re-measured in place: written as `reproduce` wrote it
                measured = measured.model_copy(update={"plots_per_condition": config.plots_per_condition})
            rows.append(("defaults", name, [], reproduce(measured, base, out, reanalyse=Path(baseline), log=log)))
    for row_name, overrides in ablation_config.rows.items():
        folder = results_dir / "ablations" / row_name
        trained = (folder / "runs").exists()
        log(f"{row_name}: {'re-measuring' if trained else 'training'} ({' '.join(overrides)})")
        for name, measured in definitions.items():
            row = measured.model_copy(update={"overrides": [*config.overrides, *overrides]})
            out = folder if name == first else folder.with_name(f"{row_name}-{name}")
            source = folder if trained or name != first else None
            rows.append((row_name, name, overrides, reproduce(row, base, out, reanalyse=source, log=log)))
            trained = True
    named = bool(ablation_config.definitions)  # the table says which definition each line is measured under
    document: dict[str, Any] = {
        "runs_per_condition": ablation_config.runs,
        "rows": [
            {"row": n, **({"definition": d} if named else {}), "overrides": o, "summary": s} for n, d, o, s in rows
        ],
    }
    if named:
        document["definitions"] = {name: d.settling.model_dump() for name, d in definitions.items()}
    table_dir = results_dir / "ablations" / ablation_config.table
    table_dir.mkdir(parents=True, exist_ok=True)
    atomic_write_text(table_dir / "ablation.json", json.dumps(document, indent=2) + "\n")
    atomic_write_text(table_dir / "table.md", ablation_table(document))
    return document


def ablation_table(document: dict[str, Any]) -> str:
    """One line per row (and settling definition, when the ablation names several): the climbs after
    the first and later resets, the first lap's, time near the limit after settling (each without /
    with bias) and the settling reduction; with named definitions also the settled runs that later
    exceed the limit by more than ``OVERSHOOT_FTPS``."""

    def pair(summary: dict[str, Any], key: str, scale: float = 1.0, fmt: str = "{:.1f}") -> str:
        return " / ".join(fmt.format(scale * c["claims"][key]["mean"]) for c in summary["conditions"].values())

    named = "definitions" in document
    lines = [
        f"| row ({document['runs_per_condition']} runs per condition) | "
        + ("settling definition | " if named else "")
        + "climb after 1st reset (ft/s²) | after later resets (ft/s²) | first lap (ft/s²) "
        "| near the limit after settling | "
        + (f"exceeding the limit by > {OVERSHOOT_FTPS:g} ft/s after settling | " if named else "")
        + "settled | settling distance (ft) | reduction [95% CI] |",
        "|---|---|---|---|---|---|---|---|" + ("---|---|" if named else ""),
    ]
    for row in document["rows"]:
        s = row["summary"]
        conditions = list(s["conditions"].values())
        settled = " / ".join(f"{c['settled']}/{c['runs']}" for c in conditions)
        distance = " / ".join((">= " if c["censored"] else "") + f"{c['mean_ft']:.0f}" for c in conditions)
        exceeded = " / ".join(
            f"{c['claims']['exceeded_after']['runs']}/{c['claims']['exceeded_after']['of']}" for c in conditions
        )
        r = next(iter(s["reductions"].values()))
        lines.append(
            f"| {row['row']} | "
            + (f"{row['definition']} | " if named else "")
            + f"{pair(s, 'climb_first_reset_ftps2')} | {pair(s, 'climb_later_resets_ftps2')} "
            f"| {pair(s, 'climb_first_lap_ftps2')} | {pair(s, 'near_limit_share_after', 100, '{:.0f}%')} | "
            + (f"{exceeded} | " if named else "")
            + f"{settled} | {distance} "
            f"| {100 * r['reduction']:.1f}% [{100 * r['ci95'][0]:.1f}, {100 * r['ci95'][1]:.1f}] |"
        )
    lines.append("")
    lines.append(
        "Each cell: without / with bias, the mean over runs (a climb over the runs whose lap reaches 60 ft/s). "
        "Paper: ~15 ft/s² after a reset, a 30% reduction."
    )
    return "\n".join(lines) + "\n"
