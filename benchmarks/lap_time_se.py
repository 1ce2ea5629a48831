"""Standard error of the lap-time estimate over n held-out laps: the rule-based driver on the v1 tasks.

The laps differ (random traffic), so one lap says little; this measures how many laps a stable
estimate needs. Usage: python benchmarks/lap_time_se.py (from the repository root)
"""

import gymnasium as gym
import numpy as np

import envs  # noqa: F401
from baselines.rule_based import RuleBasedDriver
from baselines.rule_based_config import RuleBasedConfig
from lab.measure.evaluation import evaluate
from lab.run import seeding

for env_id in ("pharos-accel-v1", "pharos-multilane-v1"):
    env = gym.make(env_id)
    agent = RuleBasedDriver(env, RuleBasedConfig(), 0)
    laps = evaluate(agent, env, seeding.lap_seeds(0, "final_evaluation", 100))
    t = np.array([s.lap_time_s for s in laps if s.lap_time_s is not None])
    sd = t.std(ddof=1)
    print(
        env_id,
        f"completed {len(t)}/100, mean {t.mean():.2f} s, sd {sd:.2f} s, range {t.min():.1f}..{t.max():.1f}; "
        + ", ".join(f"SE(n={n}) {sd / np.sqrt(n):.2f} s" for n in (1, 3, 5, 10, 20, 50)),
    )
