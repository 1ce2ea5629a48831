"""Training throughput: environment steps per second while each method learns, in one process.

Every method trains on pharos-accel-v0 from its shipped experiment file (configs/accel.yaml,
configs/dqn_accel.yaml, configs/rule_based_accel.yaml) through the same training code as
``icarus train`` minus the run folder, and the reference is a random policy stepping the same
env in the same run, so the printed ratios compare like with like on a noisy machine.

    python benchmarks/training_speed.py [--icarus-steps 20000] [--dqn-steps 3000]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from lab.run.experiment import load_experiment_config

ROOT = Path(__file__).resolve().parents[1]


def random_steps_per_s(config, steps: int) -> float:
    env = config.make_env()
    rng = np.random.default_rng(0)
    env.reset(seed=0)
    t0 = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(int(rng.integers(env.action_space.n)))
        if terminated or truncated:
            env.reset()
    elapsed = time.perf_counter() - t0
    env.close()
    return steps / elapsed


def training_steps_per_s(config, steps: int) -> float:
    env = config.make_env()
    agent = config.algorithm.build(config.agent_config, env, 0)
    t0 = time.perf_counter()
    agent.learn(steps)
    elapsed = time.perf_counter() - t0
    env.close()
    return agent.num_timesteps / elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--icarus-steps", type=int, default=20_000)
    parser.add_argument("--dqn-steps", type=int, default=3_000)
    args = parser.parse_args()
    configs = {
        "icarus (prioritized sweeping)": (ROOT / "configs/accel.yaml", args.icarus_steps),
        "rule_based": (ROOT / "configs/rule_based_accel.yaml", args.icarus_steps),
        "dqn": (ROOT / "configs/dqn_accel.yaml", args.dqn_steps),
    }
    reference_config = load_experiment_config(ROOT / "configs/accel.yaml")
    reference = random_steps_per_s(reference_config, args.icarus_steps)
    print(f"reference, random policy stepping pharos-accel-v0: {reference:,.0f} steps/s")
    rates = {}
    for name, (path, steps) in configs.items():
        rates[name] = training_steps_per_s(load_experiment_config(path), steps)
        print(
            f"{name:>30}: {rates[name]:>9,.0f} env steps/s while learning ({steps} steps), "
            f"{rates[name] / reference:.3f} x the random-policy rate"
        )
    print(f"icarus / dqn training throughput: {rates['icarus (prioritized sweeping)'] / rates['dqn']:.1f}x")


if __name__ == "__main__":
    main()
