"""Why a trained subsumption stack fails on streets: greedy laps with, for every violation and
collision, the decisions before it (the module that drove, its percepts, its Q-values and the real
tries of each command in that state), and per module the visits of the states it drove.

    python -m tools.stack_diagnosis results/learners_pilot/runs/new_stack/seed_0 --laps 10

A violation is a lap's ``info["violations"]`` going up (on pharos-street-v1 its reward weight is 0),
with the rule's own event (red_light, stop_sign); a collision names what the robot hit: a cross
vehicle (``envs.street.cross_traffic.CrossVehicle``) or a street vehicle.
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


def _events(env, info, seen: int, violated: bool) -> list[str]:
    """What went wrong on this step: each new rule event (``violation: red_light``) and a collision
    with what the robot hit."""
    base = env.unwrapped
    kinds = []
    if violated:
        rules = getattr(base.road, "rules", None)
        new = [] if rules is None else [e["kind"] for e in rules.events[seen:] if e["kind"] != "left_road"]
        kinds += [f"violation: {kind}" for kind in new] or ["violation"]
    if info["rewards"].get("collision", 0) > 0 or (base.vehicle.crashed and info.get("crashed", True)):
        kinds.append(f"collision with {_partner(base)}")
    return kinds


def _partner(base) -> str:
    """The crashed vehicle nearest the robot: a cross vehicle or a street one (ahead or behind)."""
    from envs.street.cross_traffic import CrossVehicle

    robot = base.vehicle
    cross = getattr(base.road, "cross", None)
    others = list(base.road.vehicles) + ([] if cross is None else list(cross.vehicles()))
    crashed = [v for v in others if v is not robot and v.crashed]
    if not crashed:
        return "nothing (left the road)"
    other = min(crashed, key=lambda v: float(np.linalg.norm(v.position - robot.position)))
    if isinstance(other, CrossVehicle):
        return "a cross vehicle"
    return "a street vehicle " + ("ahead" if other.position[0] > robot.position[0] else "behind")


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
        info_violations = 0
        while not done:
            row = _decision_row(stack, observation)
            history.append(row)
            if "state" in row:
                visited[row["winner"]][row["state"]] += 1
            seen = len(env.unwrapped.road.rules.events) if hasattr(env.unwrapped.road, "rules") else 0
            violations = info_violations
            observation, _, terminated, truncated, info = env.step(ACCELERATIONS_FTPS2.index(row["command"]))
            done = terminated or truncated
            info_violations = info.get("violations", 0) or 0
            kinds = _events(env, info, seen, info_violations > violations)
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
