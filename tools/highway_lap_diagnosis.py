"""Why a comparison's multi-lane stack runs miss good driving: each run's held-out laps (the laps
``icarus compare`` measures), driven greedily and sorted against the reference's time on the same
lap into good, collision (after a lane change or not) and slow; for a slow lap, the seconds held up
(a car within 350 ft ahead, the robot below 58.75 ft/s) and cruising a free road below 63.75 ft/s.

    python -m tools.highway_lap_diagnosis runs/compare_multilane_v1_learners stack_v1
    python -m tools.highway_lap_diagnosis runs/compare_multilane_v1_learners stack_v1 --trace 5 6   # seed 5, lap 6
"""

from __future__ import annotations

import argparse
from collections import Counter
from pathlib import Path

import numpy as np

import envs  # noqa: F401  (registers the ids)
from lab.measure.evaluation import evaluate_target
from lab.run import seeding
from lab.run.experiment import load_experiment_config
from subsumption.stack import SubsumptionStack

HELD_UP_GAP_FT = 350.0
"""A car this close ahead holds the robot up (configs/multilane_v1_stack.yaml's gap edge above 200)."""
HELD_UP_SPEED_FTPS = 58.75
FREE_CRUISE_FTPS = 63.75
"""Below the 65 ft/s bin of the multi-lane speed bins: cruising short of the limit."""
LANE_CHANGE_WINDOW = 4
"""Decisions before a collision in which a lane change (requested or under way) counts as its cause."""


def lateral_row(stack: SubsumptionStack, decision, obs) -> str | None:
    """The lateral winner's command, its side-gap percepts, Q-values and real tries, or None."""
    i = decision.winners.get("lateral")
    if i is None or not hasattr(stack.modules[i].learner, "q_table"):
        return None
    module = stack.modules[i]
    learner, view = module.learner, module.view
    state = learner.interface.state(view.select(obs))
    n = learner.interface.n_actions
    percepts = dict(zip(view.percept_names, np.round(view.select(obs), 1).tolist()))
    q = [round(v, 2) for v in learner.q_table.row(state)]
    tries = [int(c) for c in learner.world_model.count[state * n : (state + 1) * n]]
    return f"{module.name} {decision.commands['lateral']} at {percepts}: Q (keep, left, right) {q}, tries {tries}"


def drive(stack: SubsumptionStack, env, seed: int) -> dict:
    """One greedy lap: its end, the seconds held up and cruising slow, the last lane-change decision."""
    names = env.unwrapped.percept_names
    obs, _ = env.reset(seed=seed)
    carried, done, held, slow, recent, last_change = None, False, 0.0, 0.0, [], None
    while not done:
        decision, carried = stack.decide(obs, carried, deterministic=True)
        p = dict(zip(names, obs.tolist()))
        if decision.commands["lateral"] != "keep":
            last_change = lateral_row(stack, decision, obs)
        dt = 1.0 / env.unwrapped.settings.policy_frequency
        held += dt if p["gap_ahead"] < HELD_UP_GAP_FT and p["speed"] < HELD_UP_SPEED_FTPS else 0.0
        slow += dt if p["gap_ahead"] >= HELD_UP_GAP_FT and HELD_UP_SPEED_FTPS < p["speed"] < FREE_CRUISE_FTPS else 0.0
        recent = [*recent, p["lane_change_active"] > 0 or decision.commands["lateral"] != "keep"][-LANE_CHANGE_WINDOW:]
        obs, _, terminated, truncated, info = env.step(decision.action)
        done = terminated or truncated
    return {
        "crashed": info["crashed"],
        "lap_time_s": info["lap_time_s"],
        "held_s": held,
        "slow_s": slow,
        "after_lane_change": any(recent),
        "last_change": last_change,
    }


def kind_of(lap: dict, reference_time_s: float | None, tolerance: float) -> str:
    if lap["crashed"]:
        return "collision after a lane change" if lap["after_lane_change"] else "collision in lane"
    if reference_time_s is None or lap["lap_time_s"] > (1 + tolerance) * reference_time_s:
        return "slow"
    return "good"


def diagnose(comparison: Path, method: str, reference: str, episodes: int, tolerance: float) -> None:
    kinds: Counter = Counter()
    held, slow = [], []
    for run in sorted((comparison / "runs" / method).glob("seed_*")):
        reference_laps = evaluate_target(
            comparison / "runs" / reference / run.name, episodes=episodes, training_laps=False
        )["episodes"]
        config = load_experiment_config(run / "config.yaml")
        env = config.make_env()
        stack = SubsumptionStack.load(run / "model.zip")
        for k, seed in enumerate(seeding.lap_seeds(config.seed, "final_evaluation", episodes)):
            lap = drive(stack, env, seed)
            kind = kind_of(lap, reference_laps[k].lap_time_s, tolerance)
            kinds[kind] += 1
            if lap["crashed"]:
                print(f"{run.name} lap {k}: {kind}; the last lane change: {lap['last_change']}")
            if kind == "slow":
                held.append(lap["held_s"])
                slow.append(lap["slow_s"])
                print(
                    f"{run.name} lap {k}: {lap['lap_time_s']:.1f} s against {reference_laps[k].lap_time_s:.1f} s, "
                    f"held up {lap['held_s']:.1f} s, free road below {FREE_CRUISE_FTPS} ft/s {lap['slow_s']:.1f} s"
                )
        env.close()
    print(dict(kinds))
    if held:
        print(f"slow laps: median {np.median(held):.1f} s held up, {np.median(slow):.1f} s cruising a free road slow")


def trace(comparison: Path, method: str, seed: int, lap: int, episodes: int) -> None:
    """Every decision of one held-out lap: time, lane, speed, gap ahead, the commands and their modules."""
    run = comparison / "runs" / method / f"seed_{seed}"
    config = load_experiment_config(run / "config.yaml")
    env = config.make_env()
    stack = SubsumptionStack.load(run / "model.zip")
    names = env.unwrapped.percept_names
    obs, _ = env.reset(seed=seeding.lap_seeds(config.seed, "final_evaluation", episodes)[lap])
    carried, done, t = None, False, 0.0
    while not done:
        decision, carried = stack.decide(obs, carried, deterministic=True)
        p = dict(zip(names, obs.tolist()))
        drivers = {c: None if i is None else stack.modules[i].name for c, i in decision.winners.items()}
        print(
            f"t {t:5.1f} s lane {p['lane_index']:.0f} speed {p['speed']:5.1f} gap {p['gap_ahead']:6.1f}: "
            f"{decision.commands} by {drivers}"
        )
        obs, _, terminated, truncated, info = env.step(decision.action)
        done, t = terminated or truncated, info["lap_time_s"]
    env.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("comparison", type=Path, help="an icarus compare output folder with its runs/")
    parser.add_argument("method", help="a subsumption method of that comparison")
    parser.add_argument("--reference", default="rule_based")
    parser.add_argument("--episodes", type=int, default=20, help="held-out laps per run (the comparison's)")
    parser.add_argument("--tolerance", type=float, default=0.05)
    parser.add_argument("--trace", type=int, nargs=2, metavar=("SEED", "LAP"), help="print one lap's decisions")
    args = parser.parse_args()
    if args.trace:
        trace(args.comparison, args.method, *args.trace, args.episodes)
    else:
        diagnose(args.comparison, args.method, args.reference, args.episodes, args.tolerance)


if __name__ == "__main__":
    main()
