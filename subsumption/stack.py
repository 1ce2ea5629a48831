"""``SubsumptionStack``: modules in priority layers behind the SB3 agent surface (issue #6).

Paper section 5 proposes decomposing the driving task into subtasks, each learned by its own
module, in a subsumption architecture after Mahadevan & Connell (1991). Here each layer is a
:class:`~subsumption.module.Module` (by default an Icarus learner on a subset of the percepts,
driving one command channel, with its own reward and applicability condition); the
:class:`~subsumption.arbiter.Arbiter` composes one ``pharos-multilane-v0`` command per step.

**Learning.** Each step the arbiter picks a winner per channel; the env executes the composed
command; each *winning learning* module then learns from the transition (its percepts before and
after, the index of its own command, its own reward from ``info``, the env's terminated /
truncated). A module that was suppressed, inapplicable, or not needed (its channel went to a
higher module) learns **nothing** on that step: no world-model record, no Q update, no planning
sweep, no step counted (its ``num_timesteps`` counts exactly the steps it drove). Its experience
is thus a sequence of one-step transitions with gaps (options, docs/subsumption.md: ``learning:
all_applicable`` lets every applicable module of the channel learn from the command that ran;
``arbitration: most_cautious`` executes the lowest applicable acceleration; a layer's
``terminal_on_exit`` ends its episode where it stops applying); where it was not in control its Q-values are
never updated (they stay 0), so with the default stack's rewards leaving its situations behaves
like reaching a terminal state of its subtask. A command the filter refused still counts as the
module's: it was executed as far as the filter allowed, and the module learns the filter penalty.

**Randomness.** ``np.random.SeedSequence(seed).spawn(len(layers))`` gives layer i its own seed
(``generate_state(1)[0]``), from which its Icarus spawns its three generators; the env is reset
with ``seed`` on the first reset the stack makes. Same seed, same env: same trajectory.

**Bias from past experience** (when a module enables it): a module's *previous state* is its state
on the previous step of the episode if it drove that step, otherwise none.

Saves are one zip file (:mod:`subsumption.stack_file`).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

import numpy as np
from gymnasium import spaces

from icarus import __version__
from icarus.config import check_seed
from icarus.interface import percept_names_of
from icarus.save_file import rebuilding
from icarus_common.errors import ConfigError, validate_model
from icarus_common.sb3_surface import SB3Surface
from subsumption.applicability import compile_condition
from subsumption.arbiter import Arbiter, Decision
from subsumption.layers import MODULE_TYPES
from subsumption.module import NO_STATE, Module
from subsumption.module_rewards import ModuleReward
from subsumption.percept_view import CHANNEL_COMMANDS, PerceptView
from subsumption.stack_config import StackConfig
from subsumption.stack_file import read_stack_file, write_stack_file

N_ACCELERATIONS = len(CHANNEL_COMMANDS["longitudinal"])


def _spaces_of(env) -> tuple[spaces.Box, tuple[str, ...], int]:
    obs_space, act_space = env.observation_space, env.action_space
    if not isinstance(obs_space, spaces.Box) or len(obs_space.shape) != 1:
        raise ConfigError(f"a subsumption stack needs a 1-D Box of named percepts, got {obs_space}", key="env")
    names = percept_names_of(env)
    if names is None:
        raise ConfigError(
            "a subsumption stack needs an env with named percepts (env.unwrapped.percept_names)", key="env"
        )
    n = getattr(act_space, "n", None)
    if (
        not isinstance(act_space, spaces.Discrete)
        or int(act_space.start) != 0
        or int(n) not in (N_ACCELERATIONS, N_ACCELERATIONS * len(CHANNEL_COMMANDS["lateral"]))
    ):
        raise ConfigError(
            f"a subsumption stack drives Discrete(7) or Discrete(21) Pharos/R commands, got {act_space}", key="env"
        )
    return obs_space, names, int(n)


class SubsumptionStack(SB3Surface):
    """A subsumption architecture of modules (see the module docstring).

    :param env: the env to learn on (``pharos-multilane-v0``, or ``pharos-accel-v0`` for a stack of
        longitudinal layers only)
    :param config: a :class:`StackConfig` or its mapping (validated; errors name ``agent.<key>``)
    :param seed: the one seed everything is spawned from; None draws fresh entropy
    :param verbose: SB3's verbosity
    :param tensorboard_log: folder for TensorBoard event files
    """

    tb_log_name = "Subsumption"

    def __init__(
        self,
        env,
        config: StackConfig | Mapping[str, Any] | None = None,
        *,
        seed: int | None = None,
        verbose: int = 0,
        tensorboard_log: str | None = None,
    ) -> None:
        if env is None:
            raise ValueError(
                "SubsumptionStack needs an environment; to use a saved stack without one, "
                "call SubsumptionStack.load(path)"
            )
        if not isinstance(config, StackConfig):
            config = validate_model(StackConfig, dict(config or {}), prefix="agent")
        seed = check_seed(seed)
        obs_space, names, n_actions = _spaces_of(env)
        self._setup(config, obs_space, names, n_actions, seed, learners=None)
        self._init_surface(env, seed=seed, verbose=verbose, tensorboard_log=tensorboard_log)

    # Construction ---------------------------------------------------------------------------
    def _setup(
        self,
        config: StackConfig,
        obs_space: spaces.Box,
        percept_names: tuple[str, ...],
        n_actions: int,
        seed: int | None,
        learners: list[Any] | None,
    ) -> None:
        self.config = config
        self.seed = seed
        self.observation_space = obs_space
        self.action_space = spaces.Discrete(n_actions)
        self.percept_names = tuple(percept_names)
        lateral = n_actions > N_ACCELERATIONS
        children = np.random.SeedSequence(seed).spawn(len(config.layers))
        self.module_seeds = [int(c.generate_state(1)[0]) for c in children]
        modules = []
        for i, layer in enumerate(config.layers):
            key = f"agent.layers.{i}"
            module_type = MODULE_TYPES[layer.type]
            try:
                view = PerceptView(obs_space, percept_names, layer.percepts, layer.channel)
            except ValueError as error:
                raise ConfigError(str(error), key=f"{key}.percepts") from None
            try:
                condition = compile_condition(layer.applicability, percept_names)
            except ValueError as error:
                raise ConfigError(str(error), key=f"{key}.applicability") from None
            if not lateral and layer.channel == "lateral":
                raise ConfigError(
                    "this env takes no lane changes (Discrete(7)): no lateral layer", key=f"{key}.channel"
                )
            if learners is not None:
                learner = learners[i]
            else:
                try:
                    learner = module_type.build(layer, view, self.module_seeds[i], config.bins_for(layer))
                except ValueError as error:
                    raise ConfigError(str(error), key=key) from None
            reward = ModuleReward(layer.reward) if module_type.learns else None
            exits = bool(getattr(layer, "terminal_on_exit", False))
            modules.append(Module(layer.name, layer.type, learner, view, condition, reward, module_type.learns, exits))
        self.modules = modules
        self.arbiter = Arbiter(modules, config.defaults.model_dump(), lateral=lateral, arbitration=config.arbitration)
        #: per module: steps it drove (its command executed), steps it applied but was suppressed
        self.wins = [0] * len(modules)
        self.suppressions = [0] * len(modules)
        self._carried = [NO_STATE] * len(modules)
        self._decision: Decision | None = None
        self._next_carried = self._carried

    def module(self, name: str) -> Module:
        for module in self.modules:
            if module.name == name:
                return module
        raise KeyError(f"no module named {name!r}; modules: {', '.join(m.name for m in self.modules)}")

    def decide(
        self, observation, carried: list[int] | None = None, *, learning: bool = False, deterministic: bool = False
    ) -> tuple[Decision, list[int]]:
        """The arbiter's decision for one full observation, and the states the winners carry on."""
        carried = carried if carried is not None else [NO_STATE] * len(self.modules)
        new = [NO_STATE] * len(self.modules)

        def choose(i: int, module: Module) -> int:
            index, new[i] = module.command(observation, carried[i], learning=learning, deterministic=deterministic)
            return index

        return self.arbiter.decide(observation, choose), new

    # SB3 surface hooks ------------------------------------------------------------------------
    def _actions(self, observations) -> np.ndarray:
        self._decision, self._next_carried = self.decide(observations[0], self._carried, learning=True)
        return np.array([self._decision.action], dtype=np.int64)

    def _learn_transition(self, index, obs, action, reward, next_obs, terminated, truncated, info) -> None:
        """Each *winning learning* module learns from the step, with its own reward (module docstring);
        with ``learning: all_applicable`` so does every suppressed one, with the command that ran."""
        decision, modules = self._decision, self.modules
        for channel, i in decision.winners.items():
            if i is None:
                continue
            self.wins[i] += 1
            module = modules[i]
            if module.learns:
                module.learn(obs, decision.indices[channel], info, next_obs, terminated, truncated)
        everyone = self.config.learning == "all_applicable"
        for i in decision.suppressed:
            self.suppressions[i] += 1
            module = modules[i]
            if everyone and module.learns:
                module.learn(obs, decision.indices[module.channel], info, next_obs, terminated, truncated)
        self._carried = self._next_carried

    def _start_episode(self, index: int) -> None:
        self._carried = [NO_STATE] * len(self.modules)

    def _record_training(self, logger) -> None:
        for module, n_wins, n_sup in zip(self.modules, self.wins, self.suppressions):
            logger.record(f"subsumption/{module.name}_drove_steps", n_wins)
            logger.record(f"subsumption/{module.name}_suppressed_steps", n_sup)

    def predict(
        self,
        observation,
        state: np.ndarray | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, np.ndarray]:
        """The joint action for one observation (or a batch), SB3-style.

        ``state`` (returned, and to be passed back) is an int64 array with one entry per module,
        the state it carries to the next step (-1: none); ``episode_start=True`` discards it.
        ``deterministic=True`` asks each winner for its greedy command.
        """
        obs = np.asarray(observation)
        batch = obs.ndim == 2
        if obs.ndim not in (1, 2) or obs.shape[-1] != len(self.percept_names):
            raise ValueError(
                f"observation has shape {obs.shape}; expected ({len(self.percept_names)},) or a batch of them"
            )
        rows = obs if batch else obs[None, :]
        n = len(self.modules)
        if state is None:
            carried = np.full((len(rows), n), NO_STATE, dtype=np.int64)
        else:
            carried = np.array(state, dtype=np.int64).reshape(len(rows), n)
        if episode_start is not None:
            starts = np.broadcast_to(np.asarray(episode_start, dtype=bool).reshape(-1), (len(rows),))
            carried[starts] = NO_STATE
        actions = []
        out = np.empty_like(carried)
        for k, row in enumerate(rows):
            decision, new = self.decide(row, carried[k].tolist(), deterministic=deterministic)
            actions.append(decision.action)
            out[k] = new
        if batch:
            return np.array(actions, dtype=np.int64), out
        return np.int64(actions[0]), out[0]

    # Persistence ----------------------------------------------------------------------------
    def _describe_spaces(self) -> dict[str, Any]:
        return {
            "percept_names": list(self.percept_names),
            "low": np.asarray(self.observation_space.low, dtype=np.float64).tolist(),
            "high": np.asarray(self.observation_space.high, dtype=np.float64).tolist(),
            "dtype": str(self.observation_space.dtype),
            "n_actions": int(self.action_space.n),
        }

    def _check_env(self, env) -> None:
        if getattr(env, "num_envs", 1) != 1:
            raise ValueError(f"a subsumption stack learns from one env (n_envs=1), got {env.num_envs}")
        obs_space, names, n = _spaces_of(env)
        theirs = {
            "percept_names": list(names),
            "low": np.asarray(obs_space.low, dtype=np.float64).tolist(),
            "high": np.asarray(obs_space.high, dtype=np.float64).tolist(),
            "dtype": str(obs_space.dtype),
            "n_actions": n,
        }
        mine = self._describe_spaces()
        if mine != theirs:
            different = sorted(k for k in mine if mine[k] != theirs[k])
            raise ValueError(
                "the environment does not match the one the stack was built for (different "
                + ", ".join(different)
                + ")"
            )

    def save(self, path: str | os.PathLike) -> None:
        """Write the whole stack to one zip file, atomically (:mod:`subsumption.stack_file`)."""
        header = {
            "icarus_version": __version__,
            "config": self.config.model_dump(mode="json"),
            "seed": self.seed,
            "spaces": self._describe_spaces(),
            "num_timesteps": self.num_timesteps,
            "wins": list(self.wins),
            "suppressions": list(self.suppressions),
            "env_seeded": self._env_seeded,
            "carried": list(self._carried) if self._last_obs is not None else None,
            "last_obs": None if self._last_obs is None else np.asarray(self._last_obs[0], dtype=np.float64).tolist(),
        }
        members = {}
        for module in self.modules:
            saver = MODULE_TYPES[module.kind].save
            if saver is not None:
                members[module.name] = saver(module.learner)
        write_stack_file(path, header, members)

    @classmethod
    def load(
        cls,
        path: str | os.PathLike,
        env=None,
        *,
        force_reset: bool = True,
        verbose: int = 0,
        tensorboard_log: str | None = None,
    ) -> SubsumptionStack:
        """The stack saved at ``path``; ``ValueError`` naming the file if it is not a valid save.

        ``force_reset=False`` continues the saved episode (only right on the very env object the
        stack was running on, in the state it had at ``save``), as ``Icarus.load``.
        """
        header, members = read_stack_file(path)
        with rebuilding(os.fspath(path), "subsumption stack file"):
            try:
                config = validate_model(StackConfig, header["config"], prefix="config")
            except ConfigError as error:
                raise ValueError(f"the saved stack config is invalid: {error}") from None
            described = header["spaces"]
            dtype = np.dtype(described["dtype"])
            obs_space = spaces.Box(
                low=np.array(described["low"], dtype=dtype), high=np.array(described["high"], dtype=dtype), dtype=dtype
            )
            names = tuple(described["percept_names"])
            stack = cls.__new__(cls)
            learners = []
            for layer in config.layers:
                module_type = MODULE_TYPES[layer.type]
                view = PerceptView(obs_space, names, layer.percepts, layer.channel)
                if module_type.save is None:
                    learners.append(module_type.build(layer, view, None, config.bins_for(layer)))
                    continue
                if layer.name not in members:
                    raise ValueError(f"no saved learner for layer {layer.name!r}")
                try:
                    learners.append(module_type.load(members[layer.name], layer, view))
                except ValueError as error:
                    raise ValueError(f"layer {layer.name!r}: {error}") from None
            seed = check_seed(header["seed"])
            stack._setup(config, obs_space, names, int(described["n_actions"]), seed, learners)
            stack._init_surface(None, seed=seed, verbose=verbose, tensorboard_log=tensorboard_log)
            stack.num_timesteps = int(header["num_timesteps"])
            stack.wins = [int(v) for v in header["wins"]]
            stack.suppressions = [int(v) for v in header["suppressions"]]
            stack._env_seeded = bool(header["env_seeded"])
            if len(stack.wins) != len(stack.modules) or len(stack.suppressions) != len(stack.modules):
                raise ValueError("per-module counters do not match the layers")
            running = header["last_obs"] is not None and not force_reset
            if running:
                stack._last_obs = np.array([header["last_obs"]], dtype=dtype)
                stack._carried = [int(v) for v in header["carried"]]
        if env is not None:
            stack.set_env(env, force_reset=not running)
        return stack
