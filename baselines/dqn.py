"""DQN baseline: stable-baselines3's ``DQN`` itself, built from a :class:`DqnConfig`.

SB3's DQN already has the agent surface of docs/CONTRACTS.md and calls the run-folder callbacks
from its off-policy loop, so the experiment runner (``lab``) needs nothing DQN-specific. Observations are scaled
inside the policy (:mod:`baselines.observation_scaling`), so saved models take raw observations.

Checkpoints are SB3 zips without the replay buffer (``save_replay_buffer`` is not called): a
resumed run refills the buffer from fresh experience while the network, optimiser state, step count
and exploration schedule carry over. See docs/baselines.md.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym

from baselines import sb3_zip
from baselines.dqn_config import DqnConfig
from icarus_common.errors import UserError


def _check_env(env: gym.Env) -> None:
    if not isinstance(env.action_space, gym.spaces.Discrete):
        raise UserError(f"DQN needs a Discrete action space, got {env.action_space}")
    space = env.observation_space
    if not isinstance(space, gym.spaces.Box) or len(space.shape) != 1:
        raise UserError(f"DQN here needs a 1-D Box observation space (a percept vector), got {space}")


def set_torch_threads(threads: int | None) -> None:
    """``torch.set_num_threads`` (process-wide), skipped for None; see ``DqnConfig.torch_num_threads``."""
    if threads is not None:
        import torch

        torch.set_num_threads(threads)


def build(config: DqnConfig, env: gym.Env, seed: int):
    """A fresh ``stable_baselines3.DQN`` on ``env``, seeded by SB3 (torch, its env and action space)."""
    from stable_baselines3 import DQN

    _check_env(env)
    set_torch_threads(config.torch_num_threads)
    # CPU: SB3 itself warns that small MLP policies run no faster on a GPU; also keeps runs reproducible.
    return DQN("MlpPolicy", env, seed=seed, verbose=0, device="cpu", **config.sb3_kwargs())


def serialized_entries(config: DqnConfig, env: gym.Env) -> dict[str, Any]:
    """The objects SB3 pickles into a DQN zip, as ``config`` and ``env`` build them (see :mod:`baselines.sb3_zip`)."""
    from stable_baselines3 import DQN
    from stable_baselines3.common.buffers import ReplayBuffer
    from stable_baselines3.common.type_aliases import TrainFreq, TrainFrequencyUnit
    from stable_baselines3.common.utils import FloatSchedule, LinearSchedule

    frequency = config.train_freq if isinstance(config.train_freq, tuple) else (config.train_freq, "step")
    return {
        "policy_class": DQN.policy_aliases["MlpPolicy"],
        "policy_kwargs": config.policy_kwargs.to_sb3(),
        "observation_space": env.observation_space,
        "action_space": env.action_space,
        "replay_buffer_class": ReplayBuffer,
        "train_freq": TrainFreq(frequency[0], TrainFrequencyUnit(frequency[1])),
        "lr_schedule": FloatSchedule(config.learning_rate),
        "exploration_schedule": LinearSchedule(
            config.exploration_initial_eps, config.exploration_final_eps, config.exploration_fraction
        ),
    }


def config_from_data(data: dict[str, Any]) -> DqnConfig:
    """The agent config a zip's entries show (network and schedules), for a load without the experiment file."""
    return DqnConfig(
        policy_kwargs=sb3_zip.policy_kwargs_from_data(data),
        **{key: data[key] for key in ("learning_rate", "exploration_fraction", "exploration_initial_eps",
                                      "exploration_final_eps") if key in data},
    )  # fmt: skip


def load(path: Path, env: gym.Env | None = None, config: DqnConfig | None = None):
    """``DQN.load(path, env=env)`` without unpickling: network, optimiser, step count and schedules as saved.

    :param env: the env the model runs on; without one the spaces are rebuilt from the zip's descriptions
    :param config: the experiment's agent section; a model trained with another architecture or
        schedule is refused. Without one, the network and schedules the zip describes (the train
        frequency, which SB3 does not describe, is DqnConfig's default)
    """
    from stable_baselines3 import DQN

    if env is not None:
        _check_env(env)
    set_torch_threads((config or DqnConfig()).torch_num_threads)
    return sb3_zip.load(DQN, path, env, lambda data, space_env: serialized_entries(
        config if config is not None else config_from_data(data), space_env))  # fmt: skip
