"""PPO baseline: stable-baselines3's ``PPO`` itself, built from a :class:`PpoConfig`.

As for DQN (:mod:`baselines.dqn`), SB3's PPO already has the agent surface and calls the run-folder
callbacks from its rollout loop (``actions``, ``rewards``, ``dones``, ``infos`` locals), so the runner
needs nothing PPO-specific; observations are scaled inside the policy. Checkpoints are SB3 zips.
"""

from __future__ import annotations

import zipfile
from pathlib import Path

import gymnasium as gym

from baselines.dqn import _check_env, set_torch_threads
from baselines.ppo_config import PpoConfig
from icarus_common.errors import UserError


def build(config: PpoConfig, env: gym.Env, seed: int):
    """A fresh ``stable_baselines3.PPO`` on ``env``, seeded by SB3 (torch, its env and action space)."""
    from stable_baselines3 import PPO

    _check_env(env)
    set_torch_threads(config.torch_num_threads)
    return PPO("MlpPolicy", env, seed=seed, verbose=0, device="cpu", **config.sb3_kwargs())


def load(path: Path, env: gym.Env | None = None):
    """``PPO.load(path, env=env)``: networks, optimiser and step count as saved."""
    from stable_baselines3 import PPO

    if env is not None:
        _check_env(env)
    set_torch_threads(PpoConfig.model_fields["torch_num_threads"].default)
    try:
        return PPO.load(path, env=env, device="cpu")
    except (ValueError, KeyError, OSError, zipfile.BadZipFile) as error:
        raise UserError(f"{path}: cannot load as a PPO model: {error}") from None
