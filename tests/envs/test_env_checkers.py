"""Both env checkers pass, with every warning turned into an error."""

import warnings

import gymnasium as gym
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import envs  # noqa: F401


@pytest.mark.parametrize("env_id", ["pharos-accel-v0", "pharos-multilane-v0", "pharos-accel-v1", "pharos-multilane-v1"])
def test_gymnasium_env_checker(env_id):
    env = gym.make(env_id, render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gym_check_env(env.unwrapped, skip_render_check=False)


@pytest.mark.parametrize("env_id", ["pharos-accel-v0", "pharos-multilane-v0", "pharos-accel-v1", "pharos-multilane-v1"])
def test_stable_baselines3_env_checker(env_id):
    env = gym.make(env_id)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_check_env(env.unwrapped, warn=True)


def test_observation_space_is_float32_and_named():
    env = gym.make("pharos-multilane-v0")
    obs, _ = env.reset(seed=0)
    assert obs.dtype == "float32" and env.observation_space.dtype == "float32"
    assert env.observation_space.shape == (len(env.unwrapped.percept_names),)
    assert env.unwrapped.percept_names[:2] == ("speed", "gap_ahead")
    assert env.observation_space.high[0] == 120.0 and env.observation_space.high[1] == 500.0
