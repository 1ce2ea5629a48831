"""The small typed contracts other packages build on, instead of reaching into an agent.

* :class:`Agent`: what the experiment runner (``lab``) needs of any algorithm, SB3's or ours.
* :class:`ModuleLearner`: what a subsumption module needs of its learner (Icarus offers it).
* :class:`Planner`: what :class:`icarus.agent.Icarus` needs of a learner after each real step
  (prioritized sweeping, Dyna-Q, one-step Q-learning).
"""

from __future__ import annotations

import os
from typing import Any, Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class Agent(Protocol):
    """The Stable-Baselines3 algorithm surface (docs/CONTRACTS.md)."""

    num_timesteps: int

    def learn(
        self,
        total_timesteps: int,
        callback: Any = None,
        log_interval: int | None = ...,
        tb_log_name: str = ...,
        reset_num_timesteps: bool = True,
        progress_bar: bool = False,
    ) -> Any: ...

    def predict(
        self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = False
    ) -> tuple[np.ndarray, Any]: ...

    def save(self, path: str | os.PathLike) -> None: ...

    def get_env(self) -> Any: ...


@runtime_checkable
class ModuleLearner(Protocol):
    """A learner a subsumption module drives step by step, on the module's own spaces."""

    def act(self, observation: Any, previous_state: int | None = None) -> tuple[int, int]:
        """``(action, state)``: the action learning would take, and the state to carry to the next step."""

    def observe(self, obs: Any, action: Any, reward: float, next_obs: Any, terminated: bool, truncated: bool) -> int:
        """Learn from one real step; returns the number of updates made."""

    def predict(
        self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = False
    ) -> tuple[np.ndarray, Any]: ...


class Planner(Protocol):
    """Updates Q after the world model has recorded a real step (Figure 1, steps 3.5-3.7)."""

    def learn(self, key: int, next_state: int, reward: float, terminal: bool) -> int:
        """Returns the number of Q updates made."""
