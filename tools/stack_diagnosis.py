"""Why a trained subsumption stack fails on streets: greedy laps with, for every violation and
collision, the decisions before it (the module that drove, its percepts, its Q-values and the real
tries of each command in that state), and per module the visits of the states it drove.

    python -m tools.stack_diagnosis results/learners_pilot/runs/new_stack/seed_0 --laps 10
"""

from __future__ import annotations

import argparse
from collections import Counter
from pathlib import Path

import gymnasium as gym
import numpy as np

import envs  # noqa: F401  (registers the ids)
from envs.commands import ACCELERATIONS_FTPS2
from lab.run.yaml_io import load_yaml_file
from subsumption.stack import SubsumptionStack

FIRST_SEED = 900_000
"""Reset seeds of the diagnosed laps: far from the lab's training and evaluation streams."""


def _decision_row(stack: SubsumptionStack, observation) -> dict:
    decision, _ = stack.decide(observation, deterministic=True)
    i = decision.winners["longitudinal"]
    row = {"winner": None if i is None else stack.modules[i].name, "command": decision.commands["longitudinal"]}
    if i is not None and hasattr(stack.modules[i].learner, "q_table"):
        module = stack.modules[i]
        learner = module.learner
        state = learner.interface.state(module.view.select(observation))
        n = learner.interface.n_actions
        row["state"] = state
        row["q"] = [round(v, 3) for v in learner.q_table.row(state)]
        row["tries"] = learner.world_model.count[state * n : (state + 1) * n]
        row["percepts"] = dict(zip(module.view.percept_names, np.round(module.view.select(observation), 1).tolist()))
    return row


def diagnose(run: Path, laps: int, before: int = 3) -> None:
    config = load_yaml_file(run / "config.yaml")
    env = gym.make(config["env"]["id"], config=config["env"].get("config") or {})
    stack = SubsumptionStack.load(run / "model.zip")
    visited: dict[str, Counter] = {m.name: Counter() for m in stack.modules}
    events = Counter()
    for lap in range(laps):
        observation, _ = env.reset(seed=FIRST_SEED + lap)
        history: list[dict] = []
        done = False
        while not done:
            row = _decision_row(stack, observation)
            history.append(row)
            if "state" in row:
                visited[row["winner"]][row["state"]] += 1
            observation, _, terminated, truncated, info = env.step(ACCELERATIONS_FTPS2.index(row["command"]))
            done = terminated or truncated
            kinds = [e for e in ("violation", "collision") if info["rewards"].get(e, 0) > 0] or []
            for kind in kinds:
                events[kind] += 1
                print(f"lap {lap} t={info['lap_time_s']:.1f}s {kind} (filtered {info['filtered']}); decisions before:")
                for past in history[-before:]:
                    print("   ", past)
    print(f"{laps} laps: {dict(events)}")
    for name, counts in visited.items():
        module = stack.module(name)
        if counts and hasattr(module.learner, "world_model"):
            tries = module.learner.world_model.count
            n = module.learner.interface.n_actions
            top = counts.most_common(3)
            print(f"{name}: {len(counts)} states driven; most driven (state, greedy visits, real tries per command):")
            for state, visits in top:
                print(f"    {state} {visits} {tries[state * n : (state + 1) * n]}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path, help="a run folder with config.yaml and model.zip")
    parser.add_argument("--laps", type=int, default=10)
    args = parser.parse_args()
    diagnose(args.run, args.laps)


if __name__ == "__main__":
    main()
