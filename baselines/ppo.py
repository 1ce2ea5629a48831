"""PPO baseline: stable-baselines3's ``PPO`` itself, built from a :class:`PpoConfig`.

As for DQN (:mod:`baselines.dqn`), SB3's PPO already has the agent surface and calls the run-folder
callbacks from its rollout loop (``actions``, ``rewards``, ``dones``, ``infos`` locals), so the runner
needs nothing PPO-specific; observations are scaled inside the policy. Checkpoints are SB3 zips.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym

from baselines import sb3_zip
from baselines.dqn import _check_env, set_torch_threads
from baselines.ppo_config import PpoConfig


def build(config: PpoConfig, env: gym.Env, seed: int):
    """A fresh ``stable_baselines3.PPO`` on ``env``, seeded by SB3 (torch, its env and action space)."""
    from stable_baselines3 import PPO

    _check_env(env)
    set_torch_threads(config.torch_num_threads)
    return PPO("MlpPolicy", env, seed=seed, verbose=0, device="cpu", **config.sb3_kwargs())


def serialized_entries(config: PpoConfig, env: gym.Env) -> dict[str, Any]:
    """The objects SB3 pickles into a PPO zip, as ``config`` and ``env`` build them (see :mod:`baselines.sb3_zip`)."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.buffers import RolloutBuffer
    from stable_baselines3.common.utils import FloatSchedule

    return {
        "policy_class": PPO.policy_aliases["MlpPolicy"],
        "policy_kwargs": config.policy_kwargs.to_sb3(),
        "observation_space": env.observation_space,
        "action_space": env.action_space,
        "rollout_buffer_class": RolloutBuffer,
        "clip_range": FloatSchedule(config.clip_range),
        "lr_schedule": FloatSchedule(config.learning_rate),
    }


def config_from_data(data: dict[str, Any]) -> PpoConfig:
    """The agent config a zip's entries show (network, learning rate, clipping), for a load without an experiment."""
    return PpoConfig(
        policy_kwargs=sb3_zip.policy_kwargs_from_data(data),
        clip_range=sb3_zip.schedule_value(data, "clip_range"),
        **({"learning_rate": data["learning_rate"]} if "learning_rate" in data else {}),
    )


def load(path: Path, env: gym.Env | None = None, config: PpoConfig | None = None):
    """``PPO.load(path, env=env)`` without unpickling: networks, optimiser and step count as saved.

    :param env: the env the model runs on; without one the spaces are rebuilt from the zip's descriptions
    :param config: the experiment's agent section; without one, the network and schedules the zip describes
    """
    from stable_baselines3 import PPO

    if env is not None:
        _check_env(env)
    set_torch_threads((config or PpoConfig()).torch_num_threads)
    return sb3_zip.load(PPO, path, env, lambda data, space_env: serialized_entries(
        config if config is not None else config_from_data(data), space_env))  # fmt: skip
