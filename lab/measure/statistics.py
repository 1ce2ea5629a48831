"""Percentile-bootstrap confidence intervals, drawn from an explicit ``np.random.Generator``, and the
aggregate figures of rliable (IQM, stratified bootstrap, probability of improvement)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

#: resamples per interval: enough that the 2.5% and 97.5% percentiles move by well under 1%
DEFAULT_RESAMPLES = 10_000


def bootstrap_ci(
    values: Sequence[float],
    rng: np.random.Generator,
    *,
    statistic: Callable[[np.ndarray], float] = np.mean,
    confidence: float = 0.95,
    resamples: int = DEFAULT_RESAMPLES,
) -> tuple[float, float]:
    """Percentile bootstrap interval of ``statistic`` over ``values`` (NaN, NaN if fewer than 2)."""
    data = np.asarray(values, dtype=float)
    if len(data) < 2:
        return (float("nan"), float("nan"))
    indices = rng.integers(0, len(data), size=(resamples, len(data)))
    stats = np.apply_along_axis(statistic, 1, data[indices]) if statistic is not np.mean else data[indices].mean(axis=1)
    tail = (1 - confidence) / 2
    return (float(np.quantile(stats, tail)), float(np.quantile(stats, 1 - tail)))


def paired_relative_reduction(
    baseline: Sequence[float],
    treatment: Sequence[float],
    rng: np.random.Generator,
    *,
    confidence: float = 0.95,
    resamples: int = DEFAULT_RESAMPLES,
) -> tuple[float, tuple[float, float]]:
    """``1 - mean(treatment) / mean(baseline)`` and its bootstrap interval, resampling pairs.

    Run i of both conditions shares seed i, so pairs are resampled together.
    """
    base = np.asarray(baseline, dtype=float)
    treat = np.asarray(treatment, dtype=float)
    if base.shape != treat.shape:
        raise ValueError("baseline and treatment must pair up run by run")
    point = float(1 - treat.mean() / base.mean())
    if len(base) < 2:
        return point, (float("nan"), float("nan"))
    indices = rng.integers(0, len(base), size=(resamples, len(base)))
    stats = 1 - treat[indices].mean(axis=1) / base[indices].mean(axis=1)
    tail = (1 - confidence) / 2
    return point, (float(np.quantile(stats, tail)), float(np.quantile(stats, 1 - tail)))


# --- aggregate figures as rliable reports them (Agarwal et al., 2021, "Deep RL at the edge of the
# statistical precipice"). The rliable package (1.2) is not used: it imports arch, whose 7.2 release
# fails to import with pandas 3 (``deprecate_kwarg() missing ... 'new_arg_name'``), and it would pull
# arch, statsmodels, scipy and seaborn (~190 MB) for three functions. These follow rliable's
# definitions: ``metrics.aggregate_iqm`` (scipy's ``trim_mean(scores, 0.25)`` over all runs and
# tasks), ``library.get_interval_estimates`` with ``StratifiedBootstrap`` (runs resampled within each
# task, percentile intervals) and ``metrics.probability_of_improvement`` (the Mann-Whitney U
# statistic per task, averaged over tasks).


def iqm(scores: Sequence[float] | np.ndarray) -> float:
    """Interquartile mean: the mean of the middle 50% of all scores (``int(0.25 n)`` cut at each end,
    as ``scipy.stats.trim_mean(scores, 0.25, axis=None)``)."""
    data = np.sort(np.asarray(scores, dtype=float).ravel())
    cut = int(0.25 * len(data))
    return float(data[cut : len(data) - cut].mean())


def _as_runs_by_tasks(scores) -> np.ndarray:
    data = np.asarray(scores, dtype=float)
    return data[:, None] if data.ndim == 1 else data


def stratified_bootstrap_ci(
    scores: Sequence[float] | np.ndarray,
    rng: np.random.Generator,
    *,
    statistic: Callable[[np.ndarray], float] = iqm,
    confidence: float = 0.95,
    resamples: int = DEFAULT_RESAMPLES,
) -> tuple[float, float]:
    """Percentile interval of ``statistic`` over a ``runs x tasks`` score matrix (1-D: one task),
    resampling runs with replacement within each task (NaN, NaN with fewer than 2 runs)."""
    data = _as_runs_by_tasks(scores)
    runs, tasks = data.shape
    if runs < 2:
        return (float("nan"), float("nan"))
    indices = rng.integers(0, runs, size=(resamples, runs, tasks))
    resampled = np.take_along_axis(data[None, :, :], indices, axis=1)
    stats = np.array([statistic(sample) for sample in resampled])
    tail = (1 - confidence) / 2
    return (float(np.quantile(stats, tail)), float(np.quantile(stats, 1 - tail)))


def probability_of_improvement(x, y, *, lower_is_better: bool = False) -> float:
    """P(a run of X scores better than a run of Y), ties counting half, averaged over tasks:
    ``runs x tasks`` matrices (1-D: one task) with the same tasks, any run counts."""
    a, b = _as_runs_by_tasks(x), _as_runs_by_tasks(y)
    if a.shape[1] != b.shape[1]:
        raise ValueError("X and Y must have the same tasks (columns)")
    if lower_is_better:
        a, b = -a, -b
    per_task = [
        float(np.mean((a[:, m, None] > b[None, :, m]) + 0.5 * (a[:, m, None] == b[None, :, m])))
        for m in range(a.shape[1])
    ]
    return float(np.mean(per_task))


def probability_of_improvement_ci(
    x, y, rng: np.random.Generator, *, lower_is_better: bool = False, confidence: float = 0.95, resamples: int = 2000
) -> tuple[float, float]:
    """Stratified bootstrap interval of :func:`probability_of_improvement`, X and Y resampled apart."""
    a, b = _as_runs_by_tasks(x), _as_runs_by_tasks(y)
    if len(a) < 2 or len(b) < 2:
        return (float("nan"), float("nan"))
    stats = []
    for _ in range(resamples):
        ia = rng.integers(0, len(a), size=a.shape)
        ib = rng.integers(0, len(b), size=b.shape)
        stats.append(
            probability_of_improvement(
                np.take_along_axis(a, ia, axis=0), np.take_along_axis(b, ib, axis=0), lower_is_better=lower_is_better
            )
        )
    tail = (1 - confidence) / 2
    return (float(np.quantile(stats, tail)), float(np.quantile(stats, 1 - tail)))


def rliable_summary(
    scores: dict[str, dict[str, Sequence[float]]],
    pairs: Sequence[tuple[str, str]],
    rng: np.random.Generator,
    *,
    lower_is_better: bool = True,
) -> dict[str, Any]:
    """IQM [95% stratified bootstrap CI] per metric and method, and P(X better than Y) [CI] for ``pairs``.

    ``scores[metric][method]`` are the runs' scores (one task: a comparison is one env).
    """
    out: dict[str, Any] = {"iqm": {}, "probability_of_improvement": {}}
    for metric, by_method in scores.items():
        out["iqm"][metric] = {
            method: {"iqm": iqm(values), "ci95": list(stratified_bootstrap_ci(values, rng)), "n": len(values)}
            for method, values in by_method.items()
            if len(values)
        }
        out["probability_of_improvement"][metric] = {
            f"{x}>{y}": {
                "p": probability_of_improvement(by_method[x], by_method[y], lower_is_better=lower_is_better),
                "ci95": list(
                    probability_of_improvement_ci(by_method[x], by_method[y], rng, lower_is_better=lower_is_better)
                ),
            }
            for x, y in pairs
            if len(by_method.get(x, ())) and len(by_method.get(y, ()))
        }
    return out


#: method-name prefixes of the learners a comparison pits Icarus against (SB3 families)
SB3_PREFIXES = ("dqn", "ppo")


def comparison_rliable(
    rows: Sequence[dict[str, Any]],
    methods: Sequence[str],
    *,
    budget: int,
    lap_limit: float | None,
    rng: np.random.Generator,
) -> dict[str, Any]:
    """rliable's figures for a comparison's per-run rows (``lab.experiments.comparison``): IQM of steps to good
    driving (a run that never got there counts at the budget, a lower bound) and of the final lap
    time (no lap completed: the env's lap-time limit), and P(Icarus variant better than SB3 method)."""
    scores: dict[str, dict[str, list[float]]] = {"steps_to_good": {}, "final_lap_time_s": {}}
    for method in methods:
        mine = [row for row in rows if row["method"] == method]
        scores["steps_to_good"][method] = [
            float(budget) if row["steps_to_good"] is None else float(row["steps_to_good"]) for row in mine
        ]
        laps = [row["final_lap_time_s"] if row["final_lap_time_s"] is not None else lap_limit for row in mine]
        scores["final_lap_time_s"][method] = [float(v) for v in laps if v is not None]
    pairs = [(x, y) for x in methods if x.startswith("icarus") for y in methods if y.startswith(SB3_PREFIXES)]
    return rliable_summary(scores, pairs, rng, lower_is_better=True)


def rliable_markdown(part: dict[str, Any] | None) -> list[str]:
    """Lines for a comparison's table.md: IQM per method, then each probability of improvement."""
    if not part:
        return []

    def fmt(value: float, ci: Sequence[float], digits: int) -> str:
        if np.isnan(ci[0]):
            return f"{value:.{digits}f}"
        return f"{value:.{digits}f} [{ci[0]:.{digits}f}, {ci[1]:.{digits}f}]"

    steps, laps = part["iqm"]["steps_to_good"], part["iqm"]["final_lap_time_s"]
    lines = [
        "",
        "rliable figures (IQM and probability of improvement, 95% stratified bootstrap CIs; a run that never "
        "reached good driving counts at the budget):",
        "",
        "| method | IQM steps to good driving | IQM final lap time (s) |",
        "|---|---|---|",
    ]
    for method, entry in steps.items():
        lap = laps.get(method)
        lap_text = fmt(lap["iqm"], lap["ci95"], 2) if lap else "n/a"
        lines.append(f"| {method} | {fmt(entry['iqm'], entry['ci95'], 0)} | {lap_text} |")
    poi = part["probability_of_improvement"]
    if poi["steps_to_good"]:
        lines.append("")
    for key, entry in poi["steps_to_good"].items():
        x, y = key.split(">")
        lap = poi["final_lap_time_s"].get(key)
        lap_text = f"; faster final lap: {fmt(lap['p'], lap['ci95'], 2)}" if lap else ""
        lines.append(
            f"- P({x} better than {y}): fewer steps to good driving {fmt(entry['p'], entry['ci95'], 2)}{lap_text}"
        )
    return lines
