"""Random-policy steps of one env, for counting instructions (load-independent, unlike steps/s).

Run it under valgrind twice, with --steps N and --steps 0, and divide the difference of the
"Collected" counts by N: the instructions of one step (resets included, creation and imports not).

    valgrind --tool=callgrind --callgrind-out-file=/dev/null \\
        python benchmarks/env_instructions.py pharos-multilane-v1 --preset heavy --steps 1000
    valgrind --tool=callgrind --callgrind-out-file=/dev/null \\
        python benchmarks/env_instructions.py highway-fast-v0 --steps 60

Same policy and seeding as benchmarks/env_speed.py.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import gymnasium as gym
import highway_env  # noqa: F401  (registers highway-fast-v0)

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # this checkout's envs, not the installed one

import envs  # noqa: F401  (registers pharos-*)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("env_id")
    parser.add_argument("--preset", default=None, help="traffic preset (pharos-multilane-v1)")
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    config = {"traffic": {"preset": args.preset}} if args.preset else None
    env = gym.make(args.env_id, config=config) if config is not None else gym.make(args.env_id)
    env.reset(seed=args.seed)
    env.action_space.seed(args.seed)
    for _ in range(args.steps):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()
    env.close()


if __name__ == "__main__":
    main()
