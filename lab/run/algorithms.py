"""The agents an experiment file can name in ``agent.algorithm``: one table, here.

Each entry says how the runner builds, saves and loads that kind of agent; the agents themselves
(``icarus``, ``baselines``, ``subsumption``) know nothing of the runner. Their modules import
neither torch nor Stable-Baselines3 at import time (DQN's ``build``/``load`` import SB3 when
called), so looking an algorithm up costs nothing. A new algorithm is one more entry.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
from pydantic import BaseModel

from baselines import dqn, ppo, rule_based
from baselines.dqn_config import DqnConfig
from baselines.ppo_config import PpoConfig
from baselines.rule_based_config import RuleBasedConfig
from icarus import Icarus, IcarusConfig
from icarus.active_agent import ActiveIcarus, ActiveIcarusConfig
from icarus_common.errors import ConfigError
from subsumption.stack import SubsumptionStack
from subsumption.stack_config import StackConfig


@dataclass(frozen=True)
class Algorithm:
    """How the training and evaluation commands build, save and load one kind of agent.

    :param name: the value of ``agent.algorithm`` in an experiment file.
    :param config_model: pydantic model of the agent section (without ``algorithm``).
    :param build: ``(agent_config, env, seed) -> agent`` with the SB3 surface (:class:`icarus_common.protocols.Agent`).
    :param load: ``(path, env, agent_config) -> agent``, the inverse of ``agent.save(path)`` (SB3 models need
        the experiment's agent config: their pickled entries are built from it, never unpickled).
    :param file_suffix: suffix of saved models (``.zip`` for SB3, Icarus' own for Icarus).
    :param needs_timestep_budget: True for agents whose schedules are fractions of the step budget
        (SB3 DQN's exploration): a ``budget.laps`` experiment is refused for them.
    :param built_at_load: build the agent once when the experiment file is loaded, so that a mistake
        only the agent can see (a discretiser percept the env lacks, a Q-table too large) is a
        config error before any run folder exists. False for DQN (its build imports torch; its
        config is checked by its pydantic model).
    """

    name: str
    config_model: type[BaseModel]
    build: Callable[[BaseModel, gym.Env, int], Any]
    load: Callable[[Path, gym.Env | None, BaseModel | None], Any]
    file_suffix: str
    needs_timestep_budget: bool = False
    built_at_load: bool = True


REGISTRY: dict[str, Algorithm] = {
    algorithm.name: algorithm
    for algorithm in (
        Algorithm(
            "icarus",
            IcarusConfig,
            build=lambda config, env, seed: Icarus.from_settings(env, config, seed=seed),
            load=lambda path, env, config: Icarus.load(path, env=env),
            file_suffix=".npz",
        ),
        Algorithm(
            "active_icarus",
            ActiveIcarusConfig,
            build=lambda config, env, seed: ActiveIcarus(env, **config.agent_kwargs(), seed=seed),
            load=lambda path, env, config: ActiveIcarus.load(path, env=env),
            file_suffix=".npz",
        ),
        Algorithm(
            "dqn",
            DqnConfig,
            build=dqn.build,
            load=dqn.load,
            file_suffix=".zip",
            needs_timestep_budget=True,
            built_at_load=False,
        ),
        # On-policy, no step-fraction schedule: a lap budget is fine.
        Algorithm("ppo", PpoConfig, build=ppo.build, load=ppo.load, file_suffix=".zip", built_at_load=False),
        Algorithm(
            "rule_based",
            RuleBasedConfig,
            build=lambda config, env, seed: rule_based.RuleBasedDriver(env, config, seed),
            load=lambda path, env, config: rule_based.RuleBasedDriver.load(path, env),
            file_suffix=".json",
        ),
        Algorithm(
            "subsumption",
            StackConfig,
            build=lambda config, env, seed: SubsumptionStack(env, config, seed=seed),
            load=lambda path, env, config: SubsumptionStack.load(path, env=env),
            file_suffix=".zip",
        ),
    )
}


def get_algorithm(name: str, *, source: str | None = None) -> Algorithm:
    algorithm = REGISTRY.get(name)
    if algorithm is None:
        raise ConfigError(
            f"unknown algorithm {name!r}; allowed: {', '.join(sorted(REGISTRY))}",
            key="agent.algorithm",
            source=source,
        )
    return algorithm
