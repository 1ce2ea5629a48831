"""DQN baseline: stable-baselines3's ``DQN`` itself, built from a :class:`DqnConfig`.

SB3's DQN already has the agent surface of docs/CONTRACTS.md and calls the run-folder callbacks
from its off-policy loop, so the experiment runner (``lab``) needs nothing DQN-specific. Observations are scaled
inside the policy (:mod:`baselines.observation_scaling`), so saved models take raw observations.

Checkpoints are SB3 zips without the replay buffer (``save_replay_buffer`` is not called): a
resumed run refills the buffer from fresh experience while the network, optimiser state, step count
and exploration schedule carry over. See docs/baselines.md.
"""

from __future__ import annotations

import zipfile
from pathlib import Path

import gymnasium as gym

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


def load(path: Path, env: gym.Env | None = None):
    """``DQN.load(path, env=env)``: network, optimiser, step count and schedules as saved."""
    from stable_baselines3 import DQN

    if env is not None:
        _check_env(env)
    # The zip does not hold the agent section: use DqnConfig's default thread count (resume, evaluate).
    set_torch_threads(DqnConfig.model_fields["torch_num_threads"].default)
    try:
        return DQN.load(path, env=env, device="cpu")
    except (ValueError, KeyError, OSError, zipfile.BadZipFile) as error:  # bad zip, spaces that do not match the env
        raise UserError(f"{path}: cannot load as a DQN model: {error}") from None
