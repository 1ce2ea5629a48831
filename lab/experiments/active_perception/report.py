"""Where the agents look: requests per decision, request frequencies by situation, states visited.

Reads a finished ``lab.cli compare`` folder of configs/compare_active_perception.yaml (its sweep.json
and run folders), loads each run's final model, and drives the run's first ``laps`` held-out laps
(the ``final_evaluation`` stream, :mod:`lab.run.seeding`: the laps the comparison's table is on) greedily
on the run's own task. Per decision it records the situation (the true gap to the car ahead in the
robot's lane, read from the simulator, not by the agent: "close car ahead" below
``CLOSE_AHEAD_FT``, "free road" when nothing is within the sensor range, else "car in range") and
which sensors the agent requested. A passive agent reads every percept at every decision (its
requests are not actions); it appears only in the states-visited column.

    nice -n 5 python -m lab.experiments.active_perception.report results/active_perception \
        [--laps 5] [--stack-budget 20000]

writes ``looking.json``, ``looking.md`` and ``looking.png`` into that folder. With
``--stack-budget B`` it also trains the default subsumption stack (configs/multilane_subsumption.yaml)
for ``B`` steps on the comparison's passive task for each of its seeds, and drives the same held-out
laps on the active task with per-module requests (``lab.experiments.active_perception.requests``, up to five a
decision): the stack's row of requests per decision, lap time and collisions.
"""

from __future__ import annotations

import argparse
import json
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

from lab.measure.evaluation import run_episode
from lab.run import seeding
from lab.run.algorithms import get_algorithm
from lab.run.experiment import load_experiment_data, make_env
from lab.run.run_folder import RunFolder
from lab.run.shipped import shipped_config
from lab.run.sweep import read_results
from lab.run.yaml_io import load_yaml_file

CLOSE_AHEAD_FT = 100.0
"""A car ahead in the robot's lane nearer than this (bumper to bumper) is "close" (3 bins of the
passive table's gap_ahead: 0-25, 25-50, 50-100 ft)."""
SITUATIONS = ("close car ahead", "car in range", "free road")
LIGHT_AHEAD_FT = 150.0
"""A light's stop line nearer than this is "near" (where the street stack's stop-line module applies,
subsumption/street_layers.py; the stopping distance from 44 ft/s at 10 ft/s^2 is about 100 ft)."""
STREET_SITUATIONS = ("red/yellow light near", "green light near", "close car ahead", "otherwise")


def situations_of(env) -> tuple[str, ...]:
    """The situations a decision on ``env`` (reset) falls into: the street's or the highway's."""
    return STREET_SITUATIONS if getattr(env.unwrapped, "street", None) is not None else SITUATIONS


def situation(env) -> str:
    """The decision's situation, from the simulator (the agent may not have looked)."""
    u = env.unwrapped
    values = u._road_percepts.values()
    gap = values["gap_ahead"]
    if getattr(u, "street", None) is not None:
        if values["stop_line_kind"] == 1.0 and values["distance_to_stop_line"] < LIGHT_AHEAD_FT:
            return STREET_SITUATIONS[0] if values["light_state"] >= 2.0 else STREET_SITUATIONS[1]
        return STREET_SITUATIONS[2] if gap < CLOSE_AHEAD_FT else STREET_SITUATIONS[3]
    if gap < CLOSE_AHEAD_FT:
        return SITUATIONS[0]
    return SITUATIONS[2] if gap >= float(u.settings.sensor_range_ft) else SITUATIONS[1]


def looking(agent, env, seeds: list[int]) -> dict[str, Any]:
    """Greedy laps on ``env``: per situation, decisions and requests of each sensor."""
    sensors = list(env.unwrapped.sensor_names)
    decisions: Counter = Counter()
    requests: dict[str, Counter] = {}
    per_decision: list[int] = []
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        situations = situations_of(env)
        for s in situations:
            requests.setdefault(s, Counter())
        where = situation(env)
        done = False
        while not done:
            action, _ = agent.predict(obs, deterministic=True)
            obs, _, terminated, truncated, info = env.step(int(action))
            done = terminated or truncated
            if info["request"] is not None:
                requests[where][info["request"]] += 1
                continue
            # a command (or an excess request, which ends the decision): the decision is over
            decisions[where] += 1
            per_decision.append(info["decision_requests"])
            if not done:
                where = situation(env)
    return {
        "sensors": sensors,
        "decisions": {s: decisions[s] for s in requests},
        "request_rate": {
            s: {name: (requests[s][name] / decisions[s] if decisions[s] else None) for name in sensors}
            for s in requests
        },
        "requests_per_decision": float(np.mean(per_decision)) if per_decision else None,
    }


def report(folder: Path, laps: int, stack_budget: int = 0) -> dict[str, Any]:
    folder = Path(folder)
    results = read_results(folder)
    rows = []
    for r in results:
        config = load_yaml_file(RunFolder(r.run_dir).config)
        algorithm = get_algorithm(config["agent"]["algorithm"])
        if not algorithm.name.endswith("icarus"):
            continue
        model = RunFolder(r.run_dir).model(algorithm.file_suffix)
        env = make_env(config["env"]["id"], config["env"].get("config") or {})
        agent = algorithm.load(model, None, None)
        row = {"method": r.group, "seed": r.seed, "states_visited": int(sum(agent.world_model.known))}
        row["table_states"] = agent.interface.n_states
        if hasattr(agent, "suppressed"):
            row["suppressed_states"] = len(agent.suppressed)
        if hasattr(env.unwrapped, "sensor_names"):
            row.update(looking(agent, env, seeding.lap_seeds(r.seed, "final_evaluation", laps)))
        rows.append(row)
        env.close()
    if stack_budget:
        passive = next(
            load_yaml_file(RunFolder(r.run_dir).config)["env"] for r in results if r.group == "icarus_passive"
        )
        rows += stack_rows(sorted({r.seed for r in results}), stack_budget, laps, passive)
    stack = [r for r in rows if r["method"] == "stack_active_requests"]
    return {
        "laps_per_run": laps,
        "close_ahead_ft": CLOSE_AHEAD_FT,
        "light_ahead_ft": LIGHT_AHEAD_FT if any(STREET_SITUATIONS[0] in r.get("decisions", {}) for r in rows) else None,
        "stack_budget": stack_budget,
        "runs": rows,
        "methods": summarise(rows),
        "stack_note": None
        if not stack
        else "stack: trained on the passive task; states visited summed over its two modules' tables",
    }


STACK_CONFIG = shipped_config("multilane_subsumption.yaml")
STACK_MAX_REQUESTS = 5
"""The default stack's lane-change module reads five sensors behind a close car."""


def stack_rows(seeds: list[int], budget: int, laps: int, passive_env: dict[str, Any]) -> list[dict[str, Any]]:
    """The default stack trained on the passive task, driving held-out laps of the active one."""
    from lab.experiments.active_perception.requests import ActiveStackDriver
    from subsumption.stack import SubsumptionStack

    agent_section = dict(load_experiment_data(STACK_CONFIG)["agent"])
    agent_section.pop("algorithm")
    rows = []
    for seed in seeds:
        stack = SubsumptionStack(make_env(passive_env["id"], passive_env.get("config") or {}), agent_section, seed=seed)
        stack.learn(budget)
        env = make_env(
            "pharos-multilane-active-v0",
            {**(passive_env.get("config") or {}), "active_perception": {"max_requests": STACK_MAX_REQUESTS}},
        )
        driver = ActiveStackDriver(stack, env)
        held_out = seeding.lap_seeds(seed, "final_evaluation", laps)
        row = {"method": "stack_active_requests", "seed": seed, "table_states": None}
        row["states_visited"] = int(sum(sum(m.learner.world_model.known) for m in stack.modules))
        row.update(looking(driver, env, held_out))
        episodes = [run_episode(driver, env, seed=s) for s in held_out]
        times = [e.lap_time_s for e in episodes if e.lap_time_s is not None]
        row["lap_time_s"] = float(np.mean(times)) if times else None
        row["collisions_per_lap"] = float(np.mean([e.collisions for e in episodes]))
        rows.append(row)
        env.close()
    return rows


def summarise(rows: list[dict[str, Any]]) -> dict[str, Any]:
    methods: dict[str, Any] = {}
    for method in dict.fromkeys(r["method"] for r in rows):
        mine = [r for r in rows if r["method"] == method]
        entry: dict[str, Any] = {
            "runs": len(mine),
            "states_visited": float(np.mean([r["states_visited"] for r in mine])),
            "table_states": mine[0]["table_states"],
        }
        for key in ("lap_time_s", "collisions_per_lap", "suppressed_states"):
            if key in mine[0]:
                entry[key] = _mean([r[key] for r in mine if r[key] is not None])
        if "sensors" in mine[0]:
            sensors = mine[0]["sensors"]
            entry["requests_per_decision"] = float(np.mean([r["requests_per_decision"] for r in mine]))
            situations = list(mine[0]["decisions"])
            entry["decisions"] = {s: int(sum(r["decisions"][s] for r in mine)) for s in situations}
            entry["request_rate"] = {
                s: {
                    n: _mean([r["request_rate"][s][n] for r in mine if r["request_rate"][s][n] is not None])
                    for n in sensors
                }
                for s in situations
            }
        methods[method] = entry
    return methods


def _mean(values: list[float]) -> float | None:
    return float(np.mean(values)) if values else None


def markdown(summary: dict[str, Any]) -> str:
    lines = [
        f"Greedy, on each run's first {summary['laps_per_run']} held-out laps; mean over runs. "
        f"Close car ahead: a car in the robot's lane within {summary['close_ahead_ft']:.0f} ft."
        + (
            f" Light near: a traffic light's stop line within {summary['light_ahead_ft']:.0f} ft (first)."
            if summary.get("light_ahead_ft") is not None
            else ""
        ),
        "",
        "| method | runs | Q-table states visited (of) | suppressed states | requests / decision |",
        "|---|---|---|---|---|",
    ]
    for method, e in summary["methods"].items():
        rpd = e.get("requests_per_decision")
        suppressed = e.get("suppressed_states")
        lines.append(
            f"| {method} | {e['runs']} | {e['states_visited']:.0f}"
            + ("" if e["table_states"] is None else f" (of {e['table_states']:,})")
            + f" | {'n/a' if suppressed is None else f'{suppressed:.1f}'} "
            f"| {'all percepts (passive)' if rpd is None else f'{rpd:.2f}'} |"
        )
    for method, e in summary["methods"].items():
        if "lap_time_s" in e:
            lap = "n/a" if e["lap_time_s"] is None else f"{e['lap_time_s']:.2f} s"
            lines += [
                "",
                f"{method} ({summary.get('stack_note')}): held-out lap time {lap}, "
                f"collisions per lap {e['collisions_per_lap']:.2f}, on the same laps.",
            ]
    for method, e in summary["methods"].items():
        if "request_rate" not in e:
            continue
        sensors = list(next(iter(e["request_rate"].values())))
        lines += ["", f"{method}: requests of each sensor per decision, by situation (decisions in brackets)", ""]
        lines.append("| situation | " + " | ".join(sensors) + " |")
        lines.append("|---|" + "---|" * len(sensors))
        for s, rates in e["request_rate"].items():
            cells = " | ".join("n/a" if rates[n] is None else f"{rates[n]:.2f}" for n in sensors)
            lines.append(f"| {s} ({e['decisions'][s]}) | {cells} |")
    return "\n".join(lines) + "\n"


def plot(summary: dict[str, Any], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    active = {m: e for m, e in summary["methods"].items() if "request_rate" in e}
    fig, axes = plt.subplots(1, len(active), figsize=(6 * len(active), 4), sharey=True, squeeze=False)
    for ax, (method, e) in zip(axes[0], active.items()):
        sensors = list(next(iter(e["request_rate"].values())))
        situations = list(e["decisions"])
        width = 0.8 / len(situations)
        for i, s in enumerate(situations):
            rates = [e["request_rate"][s][n] or 0.0 for n in sensors]
            ax.bar(np.arange(len(sensors)) + i * width, rates, width, label=f"{s} ({e['decisions'][s]} decisions)")
        ax.set_xticks(np.arange(len(sensors)) + width * (len(situations) - 1) / 2, sensors, rotation=20)
        ax.set_title(method)
        ax.set_ylabel("requests per decision")
        ax.legend(fontsize=8)
    fig.suptitle("Where active Icarus looks, by situation (greedy, held-out laps)")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m lab.experiments.active_perception.report", description=__doc__.splitlines()[0]
    )
    parser.add_argument("folder", type=Path, help="a finished compare folder (configs/compare_active_perception.yaml)")
    parser.add_argument("--laps", type=int, default=5, help="held-out laps per run (default 5)")
    parser.add_argument("--stack-budget", type=int, default=0, help="train the default stack this many steps (0: no)")
    args = parser.parse_args(argv)
    summary = report(args.folder, args.laps, args.stack_budget)
    (args.folder / "looking.json").write_text(json.dumps(summary, indent=2) + "\n")
    (args.folder / "looking.md").write_text(markdown(summary))
    plot(summary, args.folder / "looking.png")
    print(markdown(summary))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
