"""Same seed and same actions give the same trajectory; the seed is the only source of randomness."""

import gymnasium as gym
import numpy as np

import envs  # noqa: F401

JITTERED = {"zombies": {"position_jitter_ft": 50.0, "speed_jitter_ftps": 10.0}}


def rollout(env_id, seed, actions):
    env = gym.make(env_id, config=JITTERED)
    obs, info = env.reset(seed=seed)
    trajectory = [(obs.tolist(), info)]
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(int(a))
        trajectory.append((obs.tolist(), reward, terminated, truncated, info))
        if terminated or truncated:
            obs, info = env.reset()
            trajectory.append((obs.tolist(), info))
    return trajectory


def test_same_seed_same_actions_same_trajectory():
    for env_id, n in (("pharos-accel-v0", 7), ("pharos-multilane-v0", 21)):
        actions = np.random.default_rng(3).integers(0, n, size=400)
        a = rollout(env_id, 42, actions)
        b = rollout(env_id, 42, actions)
        assert a == b
        c = rollout(env_id, 43, actions)
        assert a != c  # the jitter comes from the seed, so the test can fail


def test_reset_with_the_same_seed_restores_the_scene():
    env = gym.make("pharos-multilane-v0", config=JITTERED)
    first, _ = env.reset(seed=5)
    for _ in range(10):
        env.step(env.unwrapped.encode_command(10))
    again, _ = env.reset(seed=5)
    assert first.tolist() == again.tolist()
    grid_ft = [300.0 + 300.0 * i for i in range(6)]  # unjittered start positions
    starts_ft = [float(z.position[0]) / 0.3048 for z in env.unwrapped.road.vehicles[1:]]
    assert all(abs(s - g) <= 50.0 for s, g in zip(starts_ft, grid_ft))
    assert all(abs(s - g) > 1e-6 for s, g in zip(starts_ft, grid_ft))  # jitter was applied
