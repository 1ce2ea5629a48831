"""The paper's figure: robot speed (ft/s) against cumulative distance (ft) while learning.

Figures 4 and 5 of the paper plot each run this way; the lap resets (back to the start at 0 ft/s
every 3500 ft) show as downward spikes. Drawn with matplotlib's object API on the Agg canvas, so
nothing needs a display and no global pyplot state is touched.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from icarus_common.atomic import atomic_write
from lab.run.run_folder import RunFolder
from lab.run.trajectory_log import read_trajectory


def draw_speed_vs_distance(
    ax: Axes,
    columns: Mapping[str, np.ndarray],
    *,
    speed_limit_ftps: float | None,
    title: str | None = None,
    settled_at_ft: float | None = None,
) -> None:
    distance = np.asarray(columns["cumulative_distance_ft"])
    speed = np.asarray(columns["speed_ftps"])
    # Start each lap from (its start distance, 0 ft/s) so the reset spikes reach zero as in the paper.
    lap = np.asarray(columns["lap"])
    xs, ys = [0.0], [0.0]
    for i in range(len(distance)):
        if i > 0 and lap[i] != lap[i - 1]:
            xs.append(distance[i - 1])
            ys.append(0.0)
        xs.append(distance[i])
        ys.append(speed[i])
    ax.plot(xs, ys, linewidth=0.8, color="tab:blue", label="robot speed")
    if speed_limit_ftps is not None:
        ax.axhline(speed_limit_ftps, color="tab:red", linestyle="--", linewidth=0.8, label="speed limit")
    if settled_at_ft is not None:
        ax.axvline(settled_at_ft, color="tab:green", linestyle=":", linewidth=1.0, label="settled")
    ax.set_xlabel("distance (ft)")
    ax.set_ylabel("speed (ft/s)")
    ax.set_ylim(bottom=0)
    ax.set_xlim(left=0)
    if title:
        ax.set_title(title, fontsize=9)
    ax.grid(True, linewidth=0.3, alpha=0.5)


def save_figure(fig: Figure, path: Path) -> Path:
    path = Path(path)
    with atomic_write(path, "wb") as handle:
        fig.savefig(handle, format=path.suffix.lstrip(".") or "png", dpi=120, bbox_inches="tight")
    return path


def plot_run(run_dir: Path, out: Path | None = None, *, speed_limit_ftps: float | None = None) -> Path:
    """Write the speed-versus-distance figure of a run folder (:func:`run_figure`); returns the image path."""
    run_dir = Path(run_dir)
    columns = read_trajectory(RunFolder(run_dir).trajectory)
    facts = run_facts(run_dir)
    if speed_limit_ftps is not None:
        facts = {**facts, "speed_limit_ftps": speed_limit_ftps}
    return save_figure(run_figure(columns, facts), out or RunFolder(run_dir).plot)


def run_figure(columns: Mapping[str, np.ndarray], facts: Mapping[str, Any]) -> Figure:
    """One run's speed against distance while learning, as the paper draws it, with what happened marked.

    The title names the algorithm, the env and the seed. Lap resets are dotted lines (each lap
    restarts at 0 ft/s), crashes crosses, stops in the middle of a lap circles (on streets: a red
    light, a stop sign or a queue), traffic-rule violations triangles; on the one-lane tasks without
    traffic rules the settling point of :mod:`lab.measure.settling` is a dashed line. The legend
    sits below the axes, off the data.

    :param facts: :func:`run_facts` of the run (algorithm, env id, seed, the env's speed limit, ...)
    """
    fig = Figure(figsize=(9, 3.9))
    ax = fig.add_subplot()
    draw_speed_vs_distance(ax, columns, speed_limit_ftps=facts.get("speed_limit_ftps"))
    events = lap_events(columns)
    draw_lap_events(ax, events, rules=bool(facts.get("has_rules")))
    settling = run_settling(columns, facts)
    settled = settling[1] if settling is not None else None
    if settled is not None and settled.settled:
        ax.axvline(
            settled.distance_ft,
            color="tab:green",
            linestyle="--",
            linewidth=1.2,
            label=f"settled at {settled.distance_ft:,.0f} ft (for good)",
        )
    ax.set_title(_run_title(facts, columns, events, settling), fontsize=9)
    handles, labels = ax.get_legend_handles_labels()
    ax.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=3, fontsize=8, frameon=False)
    fig.tight_layout()
    return fig


def _run_title(facts: Mapping[str, Any], columns: Mapping[str, np.ndarray], events: Mapping[str, Any], settling) -> str:
    who = _who(facts)
    laps = len(np.unique(np.asarray(columns["lap"]))) if len(columns["lap"]) else 0
    steps = len(columns["lap"])
    line = f"{who}: speed against distance while learning ({steps:,} steps, {laps} laps"
    if len(events["crashes"][0]):
        line += f", {len(events['crashes'][0])} crashed"
    line += ")"
    if settling is not None:
        target, settled = settling
        at = f"{target:g} ft/s (the best speed the commands reach below the limit)"
        distance = float(np.asarray(columns["cumulative_distance_ft"])[-1])
        line += (
            f"\nsettled at {at} after {settled.distance_ft:,.0f} ft"
            if settled.settled
            else f"\ndid not settle at {at} within {distance:,.0f} ft"
        )
    return line


def _who(facts: Mapping[str, Any]) -> str:
    """``icarus on pharos-accel-v0, seed 3``: who made the run a figure shows."""
    return f"{facts.get('algorithm') or 'agent'} on {facts.get('env_id') or 'its env'}, seed {facts.get('seed')}"


def lap_events(columns: Mapping[str, np.ndarray]) -> dict[str, Any]:
    """Where a run's laps reset, crashed, stopped and broke a traffic rule (distances in ft).

    ``resets``: the distance of every lap boundary; ``crashes``: (distance, speed) of each step that
    ended its lap in a collision; ``stops``: distance of the first step of each standstill inside a
    lap after the robot had moved (not the start from rest); ``violations``: (distance, speed) of
    each step with a ``reward.violation`` term (a red light or a stop sign run; the log holds the
    unweighted term).
    """
    distance = np.asarray(columns["cumulative_distance_ft"], dtype=float)
    speed = np.asarray(columns["speed_ftps"], dtype=float)
    lap = np.asarray(columns["lap"])
    new_lap = np.r_[True, lap[1:] != lap[:-1]] if len(lap) else np.zeros(0, dtype=bool)
    resets = distance[np.flatnonzero(new_lap)[1:] - 1] if len(lap) else np.zeros(0)
    crashed = np.asarray(columns.get("crashed", np.zeros(len(lap))), dtype=float) > 0
    moved = np.zeros(len(lap), dtype=bool)  # the robot has moved earlier in this lap
    for k in range(1, len(lap)):
        moved[k] = not new_lap[k] and (moved[k - 1] or speed[k - 1] > STOPPED_FTPS)
    still = speed <= STOPPED_FTPS
    stop_starts = still & moved & np.r_[False, ~still[:-1]] if len(lap) else still
    violation = np.asarray(columns.get("reward.violation", np.zeros(len(lap))), dtype=float) != 0
    return {
        "resets": resets,
        "crashes": (distance[crashed], speed[crashed]),
        "stops": distance[stop_starts],
        "violations": (distance[violation], speed[violation]),
    }


#: a speed at or below this is a standstill (ft/s): the speed lattice's steps are 2.5 ft/s and more
STOPPED_FTPS = 0.5


def draw_lap_events(ax: Axes, events: Mapping[str, Any], *, rules: bool) -> None:
    """The markers of :func:`lap_events` on a speed-versus-distance axes, each kind in its own style."""
    if len(events["resets"]):
        ax.vlines(
            events["resets"],
            0,
            1,
            transform=ax.get_xaxis_transform(),
            colors="0.55",
            linestyles=":",
            linewidth=0.7,
            label="lap reset (back to the start at 0 ft/s)",
        )
    x, y = events["crashes"]
    if len(x):
        ax.plot(x, y, linestyle="none", marker="X", color="black", markersize=6, label="crash (the lap ends)")
    if len(events["stops"]):
        what = "stopped mid-lap (red light, stop sign or queue)" if rules else "stopped mid-lap"
        ax.plot(
            events["stops"],
            np.zeros(len(events["stops"])),
            linestyle="none",
            marker="o",
            markersize=5,
            markerfacecolor="none",
            color="tab:purple",
            label=what,
            clip_on=False,
        )
    x, y = events["violations"]
    if len(x):
        ax.plot(
            x,
            y,
            linestyle="none",
            marker="^",
            markersize=9,
            markerfacecolor="none",
            markeredgewidth=1.3,
            color="tab:orange",
            label="ran a red light or a stop sign",
        )


def run_settling(columns: Mapping[str, np.ndarray], facts: Mapping[str, Any]):
    """The run's settling point (:func:`lab.measure.settling.settling_point`) on a one-lane task without
    traffic rules and with a speed limit, where "settled at the optimal speed" means what the paper means:
    ``(target speed, Settling)``; ``None`` elsewhere."""
    from lab.measure.settling import best_reachable_speed, settling_point

    limit, accelerations = facts.get("speed_limit_ftps"), facts.get("accelerations_ftps2")
    if facts.get("has_rules") or facts.get("lanes_count", 1) != 1 or limit is None or not accelerations:
        return None
    if not len(columns["lap"]):
        return None
    target = best_reachable_speed(limit, accelerations, facts.get("decision_interval_s") or 0.5)
    distance, speed, lap = columns["cumulative_distance_ft"], columns["speed_ftps"], columns["lap"]
    return target, settling_point(distance, speed, lap, target_ftps=target)


def draw_climbs(
    ax: Axes,
    columns: Mapping[str, np.ndarray],
    *,
    decision_interval_s: float,
    speed_limit_ftps: float | None,
    horizon_s: float = 15.0,
    reference_ftps2: float | None = 15.0,
) -> None:
    """Speed against time since the start of each lap (every lap starts from rest): the first lap
    and the climb after each reset, one line each, beside the paper's ~15 ft/s^2 as a dashed slope."""
    speed = np.asarray(columns["speed_ftps"], dtype=float)
    lap = np.asarray(columns["lap"])
    boundaries = np.flatnonzero(np.diff(lap)) + 1
    starts, stops = np.r_[0, boundaries], np.r_[boundaries, len(speed)]
    cmap = matplotlib.colormaps["viridis"]
    steps = max(1, round(horizon_s / decision_interval_s))
    for index, (start, stop) in enumerate(zip(starts, stops, strict=True)):
        climb = speed[start : min(stop, start + steps)]
        times = decision_interval_s * np.arange(len(climb) + 1)
        label = "first lap" if index == 0 else f"after reset {index}"
        color = "tab:orange" if index == 0 else cmap(0.15 + 0.7 * (index - 1) / max(1, len(starts) - 2))
        ax.plot(times, np.r_[0.0, climb], linewidth=1.0, color=color, label=label)
    if reference_ftps2 is not None:
        ax.plot(
            [0, horizon_s],
            [0, reference_ftps2 * horizon_s],
            color="black",
            linestyle="--",
            linewidth=0.8,
            label=f"{reference_ftps2:g} ft/s² (paper)",
        )
    if speed_limit_ftps is not None:
        ax.axhline(speed_limit_ftps, color="tab:red", linestyle="--", linewidth=0.8, label="speed limit")
    ax.set_xlim(0, horizon_s)
    ax.set_xlabel("time since the lap's start (s)")
    ax.set_title("climb from rest, each lap", fontsize=9)
    ax.grid(True, linewidth=0.3, alpha=0.5)


def plot_runs_grid(
    panels: Sequence[tuple[str, Mapping[str, np.ndarray], float | None]],
    out: Path,
    *,
    speed_limit_ftps: float | None,
    suptitle: str | None = None,
    speed_max_ftps: float | None = None,
    decision_interval_s: float | None = None,
) -> Path:
    """Several runs stacked, like the paper's Figures 4 and 5 (three runs each): (title, columns,
    settled_at_ft). Every panel shares one y-scale, 0 to ``speed_max_ftps`` (pass the same value to
    both figures to compare them; default the highest speed plotted). With ``decision_interval_s``
    each run gets a second panel, its climbs from rest against time (:func:`draw_climbs`)."""
    fig = runs_grid_figure(
        panels,
        speed_limit_ftps=speed_limit_ftps,
        suptitle=suptitle,
        speed_max_ftps=speed_max_ftps,
        decision_interval_s=decision_interval_s,
    )
    return save_figure(fig, out)


def runs_grid_figure(
    panels: Sequence[tuple[str, Mapping[str, np.ndarray], float | None]],
    *,
    speed_limit_ftps: float | None,
    suptitle: str | None = None,
    speed_max_ftps: float | None = None,
    decision_interval_s: float | None = None,
) -> Figure:
    """The figure :func:`plot_runs_grid` saves."""
    if speed_max_ftps is None:
        speed_max_ftps = max(float(np.max(c["speed_ftps"], initial=0.0)) for _, c, _ in panels)
    top = 1.05 * max(speed_max_ftps, speed_limit_ftps or 0.0, 1.0)
    climbs = decision_interval_s is not None
    fig = Figure(figsize=(12 if climbs else 8, 2.4 * len(panels) + 0.6))
    axes = fig.subplots(
        len(panels),
        2 if climbs else 1,
        squeeze=False,
        sharey=True,
        gridspec_kw={"width_ratios": [3, 1]} if climbs else None,
    )
    for row, (title, columns, settled) in zip(axes, panels, strict=True):
        draw_speed_vs_distance(row[0], columns, speed_limit_ftps=speed_limit_ftps, title=title, settled_at_ft=settled)
        row[0].set_ylim(0, top)
        if climbs:
            draw_climbs(row[1], columns, decision_interval_s=decision_interval_s, speed_limit_ftps=speed_limit_ftps)
            row[1].set_ylim(0, top)
    axes[0][0].legend(loc="lower right", fontsize=7, framealpha=0.9)
    if climbs:
        axes[0][1].legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=7, borderaxespad=0)
    if suptitle:
        fig.suptitle(suptitle)
    fig.tight_layout()
    return fig


def speed_limit_of_run(run_dir: Path) -> float | None:
    """The speed limit of the run's env (None for an env without one)."""
    return env_facts_of_run(run_dir)["speed_limit_ftps"]


#: the env attributes the run figures read (None where the env has no such attribute)
ENV_FACTS = ("speed_limit_ftps", "segment_length_ft", "decision_interval_s", "accelerations_ftps2", "lanes_count")


def env_facts_of_run(run_dir: Path) -> dict[str, Any]:
    """The task facts of the run's env the plots draw (None where the env has no such fact); ``has_rules``:
    whether its laps have traffic rules (lights, stop signs)."""
    from lab.run.experiment import load_experiment_config

    config = load_experiment_config(RunFolder(run_dir).config, check_env=False)
    env = config.make_env()
    try:
        facts = {name: getattr(env.unwrapped, name, None) for name in ENV_FACTS}
        facts["has_rules"] = hasattr(env.unwrapped, "street") or "street" in config.env.id
        return facts
    finally:
        env.close()


def run_facts(run_dir: Path) -> dict[str, Any]:
    """:func:`env_facts_of_run` plus who ran: ``algorithm``, ``env_id``, ``seed`` (the run's resolved config)."""
    from lab.run.experiment import load_experiment_config

    config = load_experiment_config(RunFolder(run_dir).config, check_env=False)
    return {
        **env_facts_of_run(run_dir),
        "algorithm": config.agent["algorithm"],
        "env_id": config.env.id,
        "seed": config.seed,
    }


#: ``icarus plot`` adds the lap-time-per-lap figure for runs of at least this many laps, where the
#: speed-versus-distance figure gets too dense to read lap by lap
LAP_PLOT_MIN_LAPS = 5


def lap_table(columns: Mapping[str, np.ndarray], segment_length_ft: float | None) -> list[dict[str, float | str]]:
    """One entry per lap of a trajectory log: ``lap``, ``steps`` and how it ended (``end``):
    "finished" (reached the segment's end), "crashed", "timed out" (the lap-time limit) or
    "cut off" (the log stops inside it: the step budget ended, or a resume restarted from an earlier
    checkpoint)."""
    laps = np.asarray(columns["lap"]).astype(int)
    table = []
    for lap in np.unique(laps):
        rows = np.flatnonzero(laps == lap)
        last = rows[-1]
        if columns["terminated"][last] or columns["truncated"][last]:
            if columns["crashed"][last]:
                end = "crashed"
            elif segment_length_ft is None or columns["position_ft"][last] >= segment_length_ft:
                end = "finished"
            else:
                end = "timed out"
        else:
            end = "cut off"
        table.append({"lap": int(lap), "steps": len(rows), "end": end})
    return table


def lap_times_figure(
    table: Sequence[Mapping[str, float | str]],
    *,
    decision_interval_s: float,
    title: str,
    reference_lap_s: float | None = None,
) -> Figure:
    """Lap time against lap number; laps that did not finish as crosses at their length so far."""
    fig = Figure(figsize=(8, 3.8))
    ax = fig.add_subplot()
    lap = np.array([row["lap"] for row in table], dtype=float)
    seconds = np.array([row["steps"] for row in table], dtype=float) * decision_interval_s
    finished = np.array([row["end"] == "finished" for row in table])
    ax.plot(lap[finished], seconds[finished], marker="o", markersize=3, linewidth=0.8, label="finished lap")
    for end, color in (("crashed", "tab:red"), ("timed out", "tab:orange"), ("cut off", "tab:gray")):
        mask = np.array([row["end"] == end for row in table])
        if mask.any():
            ax.plot(lap[mask], seconds[mask], linestyle="none", marker="x", color=color, label=f"{end} (time so far)")
    if reference_lap_s is not None:
        ax.axhline(reference_lap_s, color="0.45", linestyle="-.", linewidth=1.0, label="segment at the speed limit")
    from matplotlib.ticker import MaxNLocator

    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("lap")
    ax.set_ylabel("lap time (s)")
    ax.set_ylim(bottom=0)
    ax.set_title(title, fontsize=9)
    ax.grid(True, linewidth=0.3, alpha=0.5)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=3, frameon=False)
    fig.tight_layout()
    return fig


def plot_lap_times(run_dir: Path, out: Path | None = None) -> Path:
    """Write the lap-time-per-lap figure of a run folder (``lap_times.png``); returns its path."""
    run = RunFolder(run_dir)
    columns = read_trajectory(run.trajectory)
    facts = run_facts(run.path)
    table = lap_table(columns, facts["segment_length_ft"])
    finished = sum(row["end"] == "finished" for row in table)
    reference = None
    if facts["segment_length_ft"] and facts["speed_limit_ftps"]:
        reference = facts["segment_length_ft"] / facts["speed_limit_ftps"]
    fig = lap_times_figure(
        table,
        decision_interval_s=facts["decision_interval_s"] or 1.0,
        title=f"{_who(facts)}: lap time per lap while learning ({finished} of {len(table)} laps finished)",
        reference_lap_s=reference,
    )
    return save_figure(fig, out or run.lap_plot)


def plot_run_figures(run_dir: Path, out: Path | None = None) -> list[Path]:
    """What ``icarus plot`` writes: the speed-versus-distance figure, and for a run of at least
    ``LAP_PLOT_MIN_LAPS`` laps the lap-time-per-lap figure (beside ``out`` when it is given)."""
    written = [plot_run(run_dir, out)]
    columns = read_trajectory(RunFolder(run_dir).trajectory)
    if len(np.unique(columns["lap"])) >= LAP_PLOT_MIN_LAPS:
        lap_out = None if out is None else Path(out).with_name(Path(out).stem + "_lap_times" + Path(out).suffix)
        written.append(plot_lap_times(run_dir, lap_out))
    return written


def learning_curves_figure(
    curves: Mapping[str, Sequence[tuple[np.ndarray, ...]]],
    *,
    reference_lap: float,
    title: str,
    speed_limit_ftps: float | None = None,
    lap_time_limit_s: float | None = None,
    tolerance: float | None = None,
    reference: str | None = None,
) -> Figure:
    """Greedy lap time and mean speed against training steps, per method: the mean over its runs,
    a 95% band (1.96 standard errors) only where there are at least two runs (noted as rough below
    ``MIN_SEEDS_FOR_BAND``), n in the legend and the title, a cross on each evaluation in which a lap
    did not finish (its lap time is counted at the lap-time limit, ``lap_time_limit_s``), the
    good-driving threshold (the reference's lap time x (1 + ``tolerance``), the table's "steps to good
    driving" line) on the lap-time panel and the speed limit on the speed panel. One legend for both
    panels, below them.

    :param curves: method -> one ``(steps, lap_time_s, mean_speed_ftps[, unfinished])`` per run
        (``unfinished``: per evaluation, whether one of its laps did not finish)
    :param tolerance: the comparison's tolerance; ``None`` draws no threshold
    :param reference: the reference method's name, for the labels
    """
    fig = Figure(figsize=(10, 4.6))
    ax_lap, ax_speed = fig.subplots(1, 2)
    counts = {method: len(runs) for method, runs in curves.items() if runs}
    marked = False
    for method, runs in curves.items():
        if not runs:
            continue
        length = min(len(r[0]) for r in runs)
        steps = runs[0][0][:length]
        n = len(runs)
        unfinished = np.zeros(length, dtype=bool)
        for run in runs:
            if len(run) > 3:
                unfinished |= np.asarray(run[3][:length], dtype=bool)
        label = f"{method} (n={n})" + (", rough band" if 2 <= n < MIN_SEEDS_FOR_BAND else "")
        for ax, index in ((ax_lap, 1), (ax_speed, 2)):
            values = np.array([r[index][:length] for r in runs], dtype=float)
            mean = np.nanmean(values, axis=0)
            (line,) = ax.plot(steps, mean, label=label, linewidth=1.2)
            if n >= 2:
                sem = np.nanstd(values, axis=0, ddof=1) / np.sqrt(n)
                ax.fill_between(steps, mean - 1.96 * sem, mean + 1.96 * sem, color=line.get_color(), alpha=0.2)
            if ax is ax_lap and unfinished.any():
                ax.plot(
                    steps[unfinished],
                    mean[unfinished],
                    linestyle="none",
                    marker="x",
                    markersize=5,
                    color=line.get_color(),
                    label=None if marked else _unfinished_label(lap_time_limit_s),
                )
                marked = True
    who = reference or "the reference"
    ax_lap.axhline(
        reference_lap, color="black", linestyle=":", linewidth=0.9, label=f"{who}'s lap time ({reference_lap:.1f} s)"
    )
    if tolerance is not None:
        good = reference_lap * (1 + tolerance)
        ax_lap.axhline(
            good,
            color="black",
            linestyle="--",
            linewidth=0.9,
            label=f"good driving: within {tolerance:.0%} of {who}'s lap ({good:.1f} s)",
        )
    if speed_limit_ftps is not None:
        ax_speed.axhline(speed_limit_ftps, color="0.45", linestyle="-.", linewidth=1.0, label="speed limit")
    ax_lap.set_xlabel("environment steps")
    ax_lap.set_ylabel("greedy lap time (s)")
    ax_speed.set_xlabel("environment steps")
    ax_speed.set_ylabel("greedy mean speed (ft/s)")
    for ax in (ax_lap, ax_speed):
        ax.grid(True, linewidth=0.3, alpha=0.5)
    handles, labels = _unique_legend_entries((ax_lap, ax_speed))
    rows = -(-len(labels) // 3)
    fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=8, frameon=False)
    fig.suptitle(f"{title}: {_curves_summary(counts)}", fontsize=10)
    fig.tight_layout(rect=(0, 0.045 * rows + 0.02, 1, 1))
    return fig


#: fewer seeds than this give a 95% band from a standard error of 2 points: drawn, but noted as rough
MIN_SEEDS_FOR_BAND = 3


def _unique_legend_entries(axes: Iterable[Axes]) -> tuple[list, list[str]]:
    """The legend entries of several axes, each label once (a method appears on both panels)."""
    handles, labels = [], []
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels()):
            if label not in labels:
                handles.append(handle)
                labels.append(label)
    return handles, labels


def _unfinished_label(lap_time_limit_s: float | None) -> str:
    at = f" (counted as {lap_time_limit_s:g} s)" if lap_time_limit_s is not None else ""
    return f"a lap did not finish{at}"


def _curves_summary(counts: Mapping[str, int]) -> str:
    """What the curves are: the mean over n seeds, with a band only where n >= 2, rough below 3."""
    sizes = sorted(set(counts.values()))
    if not sizes:
        return "no runs"
    rough = [n for n in sizes if 2 <= n < MIN_SEEDS_FOR_BAND]
    note = f"; a band from {rough[0]} seeds is rough, not a reliable interval" if rough else ""
    if len(sizes) == 1:
        n = sizes[0]
        return (f"mean and 95% band over n={n} seeds" if n >= 2 else "one seed (n=1): no band") + note
    return "mean over n seeds (n per method in the legend), 95% band where n ≥ 2" + note


def plot_learning_curves(
    curves,
    out: Path,
    *,
    reference_lap: float,
    title: str,
    speed_limit_ftps: float | None = None,
    lap_time_limit_s: float | None = None,
    tolerance: float | None = None,
    reference: str | None = None,
) -> Path:
    """``learning_curves.png`` of a comparison (:func:`learning_curves_figure`)."""
    fig = learning_curves_figure(
        curves,
        reference_lap=reference_lap,
        title=title,
        speed_limit_ftps=speed_limit_ftps,
        lap_time_limit_s=lap_time_limit_s,
        tolerance=tolerance,
        reference=reference,
    )
    return save_figure(fig, out)


def traffic_figure(
    summary: Mapping[str, Any],
    *,
    title: str,
    laps: Mapping[str, Sequence[tuple[int, float | None]]] | None = None,
) -> Figure:
    """The evaluated laps' traffic (zombies per lap, their desired speeds) and, given ``laps``, what it did to
    the driving: each method's mean lap time against the zombies in the lap.

    :param summary: :func:`lab.measure.evaluation.traffic_summary` of the laps
    :param laps: method -> ``(zombies in the lap, lap time in s or None if the lap did not finish)`` per lap
    """
    from matplotlib.ticker import MaxNLocator

    panels = 3 if laps else 2
    fig = Figure(figsize=(4.2 * panels, 3.6))
    axes = fig.subplots(1, panels)
    counts = np.asarray(summary["counts"], dtype=int)
    left = axes[0]
    left.hist(counts, bins=np.arange(counts.min() - 0.5, counts.max() + 1.5, 1.0), color="tab:blue", rwidth=0.9)
    left.set_xlabel("zombies in the lap")
    left.set_ylabel("laps")
    speeds = summary["desired_speeds_ftps"]
    if speeds:
        axes[1].hist(speeds, bins=20, color="tab:orange")
    axes[1].set_xlabel("zombie desired speed (ft/s)")
    axes[1].set_ylabel("zombies")
    for ax in axes[:2]:
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    left.xaxis.set_major_locator(MaxNLocator(integer=True))
    if laps:
        draw_lap_time_by_traffic(axes[2], laps)
    fig.suptitle(f"{_short_title(title)} (n = {summary['laps']} laps)", fontsize=10)
    fig.tight_layout()
    return fig


def draw_lap_time_by_traffic(ax: Axes, laps: Mapping[str, Sequence[tuple[int, float | None]]]) -> None:
    """Mean lap time over each method's finished laps per zombie count, with how many laps did not finish."""
    from matplotlib.ticker import MaxNLocator

    for method, entries in laps.items():
        by_count: dict[int, list[float | None]] = {}
        for count, lap_time in entries:
            by_count.setdefault(int(count), []).append(lap_time)
        xs = sorted(c for c, times in by_count.items() if any(t is not None for t in times))
        means = [np.mean([t for t in by_count[c] if t is not None]) for c in xs]
        unfinished = sum(t is None for times in by_count.values() for t in times)
        total = sum(len(times) for times in by_count.values())
        ax.plot(xs, means, marker="o", markersize=3, linewidth=1.0, label=f"{method} ({unfinished}/{total} unfinished)")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("zombies in the lap")
    ax.set_ylabel("lap time (s)")
    ax.set_title("mean lap time of the finished laps, by traffic", fontsize=9)
    ax.grid(True, linewidth=0.3, alpha=0.5)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0, frameon=False)


def lap_times_by_traffic(results: Iterable[Any]) -> dict[str, list[tuple[int, float | None]]]:
    """Per method, ``(zombies, lap time or None)`` of every held-out lap of a sweep's job results
    (:class:`lab.run.sweep.JobResult`: ``group``, ``final_traffic``, ``final_laps``); fixed-traffic laps left out."""
    laps: dict[str, list[tuple[int, float | None]]] = {}
    for result in results:
        for traffic, lap in zip(result.final_traffic, result.final_laps):
            if traffic is not None:
                lap_time = lap.get("lap_time_s") if lap.get("lap_completed", True) else None
                laps.setdefault(result.group, []).append((int(traffic["count"]), lap_time))
    return laps


def _short_title(title: str) -> str:
    """A title that is an absolute path (``icarus evaluate /abs/runs/x``) shown as its last folder's name."""
    return Path(title).name if Path(title).is_absolute() else title
