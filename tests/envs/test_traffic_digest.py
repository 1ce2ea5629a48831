"""Bit-for-bit trajectories: SHA-256 digests of fixed rollouts, hard-coded from the code they protect.

Each case runs a few seeds x a few hundred steps of one seeded action sequence (mostly keeping the
lane, so laps last and zombies wrap) and hashes, after every reset and step, every vehicle's
position, speed and heading (float64 bytes), the observation (float32 bytes), the reward, the
episode flags and ``info``. The known answers were computed on the code before the issue 12 speed-up
(commit fbbff7b), so any change of a single bit in any trajectory of these ids fails here: committed
results were made on them (docs/CONTRACTS.md: versions as gymnasium does).
"""

from __future__ import annotations

import hashlib
import json

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401

SEEDS = (0, 1, 2)
STEPS = 400


def _hash_state(h, env, obs) -> None:
    h.update(np.asarray(obs, dtype=np.float32).tobytes())
    for v in env.unwrapped.road.vehicles:
        h.update(np.asarray(v.position, dtype=np.float64).tobytes())
        h.update(np.array([v.speed, v.heading], dtype=np.float64).tobytes())
        h.update(str(v.lane_index[2]).encode())


def _actions(n_actions: int, seed: int) -> np.ndarray:
    """Accelerations uniform; lane "keep" 90 % of the time when the action space has lane changes."""
    rng = np.random.default_rng(1000 + seed)
    accelerations = rng.integers(0, min(n_actions, 7), size=STEPS)
    if n_actions <= 7:
        return accelerations
    lane_change = rng.choice(3, size=STEPS, p=[0.9, 0.05, 0.05])
    return lane_change * 7 + accelerations


def rollout_digest(env_id: str, config: dict | None) -> str:
    h = hashlib.sha256()
    env = gym.make(env_id, config=config) if config is not None else gym.make(env_id)
    for seed in SEEDS:
        obs, info = env.reset(seed=seed)
        _hash_state(h, env, obs)
        h.update(json.dumps(info, sort_keys=True).encode())
        for a in _actions(env.action_space.n, seed):
            obs, reward, terminated, truncated, info = env.step(int(a))
            _hash_state(h, env, obs)
            h.update(np.float64(reward).tobytes())
            h.update(bytes([terminated, truncated]))
            h.update(json.dumps(info, sort_keys=True).encode())
            if terminated or truncated:
                obs, info = env.reset()
                _hash_state(h, env, obs)
                h.update(json.dumps(info, sort_keys=True).encode())
    env.close()
    return h.hexdigest()


CASES = {
    "accel-v0": ("pharos-accel-v0", None),
    "accel-v1": ("pharos-accel-v1", None),
    "multilane-v0": ("pharos-multilane-v0", None),
    "multilane-v0-lane-changes": ("pharos-multilane-v0", {"zombies": {"lane_changes": True}}),
    "multilane-v1-light": ("pharos-multilane-v1", {"traffic": {"preset": "light"}}),
    "multilane-v1-medium": ("pharos-multilane-v1", {"traffic": {"preset": "medium"}}),
    "multilane-v1-heavy": ("pharos-multilane-v1", {"traffic": {"preset": "heavy"}}),
    "multilane-v1-light-lane-changes": (
        "pharos-multilane-v1",
        {"traffic": {"preset": "light", "lane_changes": True, "politeness": [0.0, 0.5]}},
    ),
    "multilane-v1-heavy-lane-changes": (
        "pharos-multilane-v1",
        {"traffic": {"preset": "heavy", "lane_changes": True, "politeness": [0.0, 0.5]}},
    ),
    "multilane-v1-heavy-headways": (
        "pharos-multilane-v1",
        {"traffic": {"preset": "heavy", "time_headway_s": [1.0, 2.0]}},
    ),
    "street-v0-mixed": ("pharos-street-v0", {"road": {"preset": "mixed"}}),
    "multilane-active-v0": ("pharos-multilane-active-v0", None),
}

KNOWN = {
    "accel-v0": "1fee613ec3ce62f8773c8b9cb830028478eeede656e63ce3062591fa5e364a4d",
    "accel-v1": "9b5119fb324e518b3cf72f58056793f97b73f7a7acb6ae64ef926783fa4cae54",
    "multilane-active-v0": "df9de8a3a88d1defddfaa7539a144021ab78fea9d7927d6523c8bf3877e12f11",
    "multilane-v0": "2d4f6cac96ddcd23a581981a96d5e44bf7c137b9d6dd2c3e611b5d0ff819fb47",
    "multilane-v0-lane-changes": "bb627552c8380487376573964c3881d18687df609405f0e10f89338d317fdfe4",
    "multilane-v1-heavy": "a18604bd556db0b637b6529773eeff1f7062e964fff89dbfc1f71bb5cd5436a8",
    "multilane-v1-heavy-headways": "a456b928dca493ca4b8e4d9d6649653b09bcc5918ec0347206192abfa3321bd1",
    "multilane-v1-heavy-lane-changes": "bce1d2c35b63d19b91abbd0b138660f278dc87e49e617f5265af6fa0344a34a1",
    "multilane-v1-light": "b7c99e875bc64cc2f92b156ed6c9c0268a71aa9a0674dd1a58f149cb43ec738f",
    "multilane-v1-light-lane-changes": "4442784a5342a59b3cf48f70d6628489cd165e40c35171f28a3f0c429f58f048",
    "multilane-v1-medium": "352224e1336e2c1f32a844bb420a3739d0091bbcbe90a68e7f0e663fcfaf1579",
    "street-v0-mixed": "735898d3e5cb46a6dcf0d513d7a26638924930d0f111a4836cfdf8a779558b4a",
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_trajectories_are_bit_for_bit_the_committed_ones(case):
    env_id, config = CASES[case]
    assert rollout_digest(env_id, config) == KNOWN[case]
