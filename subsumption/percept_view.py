"""A module's view of the environment: its percept subset and its command channel's actions.

``Icarus(env, ...)`` reads ``observation_space``, ``action_space`` and ``env.unwrapped.percept_names``
from the env it is given. A module's learner is given a :class:`PerceptView` instead: a gymnasium
env whose observations are the module's percepts (cut out of the full observation, in the order
the module lists them) and whose actions are its channel's commands (``Discrete(7)`` accelerations
or ``Discrete(3)`` lane changes). The stack drives the learner through ``predict``/``observe``;
the view itself cannot be stepped.
"""

from __future__ import annotations

from collections.abc import Sequence

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from envs.commands import ACCELERATIONS_FTPS2, LANE_CHANGES
from envs.percepts import PERCEPT_DESCRIPTIONS
from envs.street.config import STREET_PERCEPT_DESCRIPTIONS
from envs.street.config_v1 import V1_OPT_IN_PERCEPT_DESCRIPTIONS, V1_PERCEPT_DESCRIPTIONS

#: command channel -> the commands of that channel, in action-index order
CHANNEL_COMMANDS: dict[str, tuple] = {"longitudinal": ACCELERATIONS_FTPS2, "lateral": LANE_CHANGES}
CHANNELS: tuple[str, ...] = tuple(CHANNEL_COMMANDS)
KNOWN_PERCEPTS: tuple[str, ...] = (
    *PERCEPT_DESCRIPTIONS,
    *STREET_PERCEPT_DESCRIPTIONS,
    *V1_PERCEPT_DESCRIPTIONS,
    *V1_OPT_IN_PERCEPT_DESCRIPTIONS,
)


def check_percept_name(name: str) -> None:
    """ValueError unless ``name`` is one of the Pharos/R percepts (``envs.percepts``)."""
    if name not in KNOWN_PERCEPTS:
        raise ValueError(f"unknown percept {name!r}; choose from {', '.join(KNOWN_PERCEPTS)}")


class PerceptView(gym.Env):
    """Observation/action spaces of one module, cut from a full env's spaces.

    :param observation_space: the full env's 1-D ``Box`` of percepts
    :param percept_names: the full env's percept names, in observation order
    :param percepts: the module's percepts (a subset, any order)
    :param channel: ``"longitudinal"`` or ``"lateral"``
    """

    metadata = {"render_modes": []}

    def __init__(
        self, observation_space: spaces.Box, percept_names: Sequence[str], percepts: Sequence[str], channel: str
    ) -> None:
        names = list(percept_names)
        missing = [p for p in percepts if p not in names]
        if missing:
            raise ValueError(
                f"percept {missing[0]!r} is not in the environment's observation; its percepts are: " + ", ".join(names)
            )
        if channel not in CHANNEL_COMMANDS:
            raise ValueError(f"channel must be one of {', '.join(CHANNELS)}, got {channel!r}")
        self.indices = np.array([names.index(p) for p in percepts], dtype=np.intp)
        self._index_list = self.indices.tolist()
        self._names = tuple(percepts)
        self.channel = channel
        self.observation_space = spaces.Box(
            low=observation_space.low[self.indices],
            high=observation_space.high[self.indices],
            dtype=observation_space.dtype,
        )
        self.action_space = spaces.Discrete(len(CHANNEL_COMMANDS[channel]))

    @property
    def percept_names(self) -> tuple[str, ...]:
        return self._names

    def select(self, observation) -> np.ndarray:
        """The module's percepts out of one full observation (or a batch, last axis)."""
        return np.asarray(observation)[..., self.indices]

    def step(self, action):
        raise RuntimeError("a PerceptView is a module's spaces only; the subsumption stack steps the real env")

    def reset(self, *, seed=None, options=None):
        raise RuntimeError("a PerceptView is a module's spaces only; the subsumption stack resets the real env")
