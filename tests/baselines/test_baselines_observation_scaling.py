"""Observation scaling lives in the DQN policy: raw observations in, [-1, 1] features to the MLP."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import torch as th
from gymnasium import spaces

import envs  # noqa: F401
from baselines.observation_scaling import BoxScaling


def test_bounds_map_to_minus_one_and_one_constants_to_zero_and_infinite_pass_through():
    space = spaces.Box(
        low=np.array([0, -10, 3, -np.inf], dtype=np.float32), high=np.array([120, 10, 3, np.inf], dtype=np.float32)
    )
    scaling = BoxScaling(space)
    out = scaling(th.tensor([[0, -10, 3, 7.5], [120, 10, 3, -2], [30, 5, 3, 0]], dtype=th.float32))
    assert np.allclose(out.numpy(), [[-1, -1, 0, 7.5], [1, 1, 0, -2], [-0.5, 0.5, 0, 0]])
    assert scaling.features_dim == 4


def test_multilane_percepts_scale_into_the_unit_box():
    env = gym.make("pharos-multilane-v0")
    scaling = BoxScaling(env.observation_space)
    space = env.observation_space
    corners = th.tensor(np.stack([space.low, space.high]), dtype=th.float32)
    assert np.allclose(scaling(corners).numpy(), [[-1] * 8, [1] * 8])


def test_dqn_predicts_from_raw_observations_and_the_scaling_is_saved_with_the_model(tmp_path):
    from baselines.dqn import build, load
    from baselines.dqn_config import DqnConfig

    env = gym.make("pharos-accel-v0")
    model = build(DqnConfig(policy_kwargs={"net_arch": [16]}), env, seed=1)
    raw = np.array([[0, 500], [65, 500], [40, 60], [120, 0]], dtype=np.float32)
    scaled = th.tensor(raw / np.array([60, 250]) - 1, dtype=th.float32)  # speed in [0, 120], gap in [0, 500]
    with th.no_grad():
        by_hand = model.q_net.q_net(scaled).argmax(dim=1).numpy()
    actions, _ = model.predict(raw, deterministic=True)
    assert actions.tolist() == by_hand.tolist()
    model.save(tmp_path / "m.zip")
    loaded = load(tmp_path / "m.zip", env)
    assert isinstance(loaded.q_net.features_extractor, BoxScaling)
    assert loaded.predict(raw, deterministic=True)[0].tolist() == actions.tolist()
    assert np.allclose(loaded.q_net.features_extractor.scale.numpy(), [1 / 60, 1 / 250])
