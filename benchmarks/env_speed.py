"""Policy steps per second of the Pharos/R tasks and highway-fast-v0, same process.

Random policy, fixed seed; episodes are reset as they end. Targets: >= 500 steps/s for
pharos-accel-v0 and >= 10x highway-fast-v0 (issue #2); pharos-multilane-v1 at every traffic preset,
heavy >= 50x highway-fast-v0 (issue 12); pharos-street-v0 and pharos-street-v1 (cross vehicles included)
at every street preset >= 50x highway-fast-v0. Usage: python benchmarks/env_speed.py [--steps N] [--highway-steps M]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import gymnasium as gym
import highway_env  # noqa: F401  (registers highway-fast-v0)

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # this checkout's envs, not the installed one

import envs  # noqa: F401  (registers pharos-*)
from envs.street.config import STREET_PRESETS
from envs.street.config_v1 import STREET_V1_PRESETS
from envs.traffic import TRAFFIC_PRESETS


def steps_per_second(env_id: str, steps: int, seed: int = 0, config: dict | None = None) -> float:
    """Mean env.step() rate over ``steps`` random-policy steps (reset time included, creation not)."""
    env = gym.make(env_id, config=config) if config is not None else gym.make(env_id)
    env.reset(seed=seed)
    env.action_space.seed(seed)
    start = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()
    elapsed = time.perf_counter() - start
    env.close()
    return steps / elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=5000, help="steps per pharos env")
    parser.add_argument(
        "--highway-steps",
        type=int,
        default=1000,
        help="highway-fast-v0 steps (about 55 steps/s: 1000 steps take ~20 s)",
    )
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    pharos = steps_per_second("pharos-accel-v0", args.steps, args.seed)
    multilane = steps_per_second("pharos-multilane-v0", args.steps, args.seed)
    accel_v1 = steps_per_second("pharos-accel-v1", args.steps, args.seed)
    presets = {
        preset: steps_per_second("pharos-multilane-v1", args.steps, args.seed, {"traffic": {"preset": preset}})
        for preset in TRAFFIC_PRESETS
    }
    streets = {
        preset: steps_per_second("pharos-street-v0", args.steps, args.seed, {"road": {"preset": preset}})
        for preset in STREET_PRESETS
    }
    streets_v1 = {
        preset: steps_per_second("pharos-street-v1", args.steps, args.seed, {"road": {"preset": preset}})
        for preset in STREET_V1_PRESETS
    }
    highway = steps_per_second("highway-fast-v0", args.highway_steps, args.seed)
    print(f"pharos-accel-v0:     {pharos:8.0f} steps/s")
    print(f"pharos-multilane-v0: {multilane:8.0f} steps/s")
    print(f"pharos-accel-v1:     {accel_v1:8.0f} steps/s")
    for preset, rate in presets.items():
        print(f"pharos-multilane-v1 {preset + ':':<8}{rate:8.0f} steps/s  ({rate / highway:.1f}x highway-fast-v0)")
    for preset, rate in streets.items():
        print(f"pharos-street-v0 {preset + ':':<15}{rate:8.0f} steps/s  ({rate / highway:.1f}x highway-fast-v0)")
    for preset, rate in streets_v1.items():
        print(f"pharos-street-v1 {preset + ':':<24}{rate:8.0f} steps/s  ({rate / highway:.1f}x highway-fast-v0)")
    print(f"highway-fast-v0:     {highway:8.0f} steps/s")
    print(f"ratio accel / highway-fast: {pharos / highway:.1f}x")


if __name__ == "__main__":
    main()
