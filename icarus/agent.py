"""``Icarus``: the paper's Dyna agent as a Stable-Baselines3-style algorithm.

It assembles the four components of the paper's Figure 2: the reinforcement learner
(:mod:`icarus.prioritized_sweeping`, or :mod:`icarus.dyna` for the comparison learners), the policy
function (:mod:`icarus.policy`), the interface with the external environment
(:mod:`icarus.interface`) and the internal world model (:mod:`icarus.world_model`), over one
Q-table (:mod:`icarus.q_table`); the SB3 surface (VecEnv, callbacks, logger) is
:mod:`icarus_common.sb3_surface`.

Randomness: ``np.random.SeedSequence(seed).spawn(3)`` gives one generator per component:
``policy`` (actions taken while learning, :meth:`Icarus.act`), ``planning`` (Dyna's sampled pairs)
and ``predict`` (:meth:`Icarus.predict` with ``deterministic=False``), so predicting, e.g. in an
evaluation callback, never changes what learning does. The env is seeded with ``seed`` before the
first reset the agent makes (``VecEnv.seed``, as SB3 does); later resets continue the env's own
generator. Same seed and same env give the same Q-table after the same number of steps.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from typing import Any

import gymnasium as gym
import numpy as np

from icarus.config import DEFAULTS, IcarusConfig, check_arguments, check_seed
from icarus.dyna import DynaQ, OneStepQLearning
from icarus.interface import BinSpec, EnvironmentInterface
from icarus.policy import EpsilonGreedyPolicy
from icarus.prioritized_sweeping import PrioritizedSweeping
from icarus.q_table import QTable
from icarus.save_file import check_arrays, read_agent_file, rebuilding, save_path, write_agent_file
from icarus.version import __version__
from icarus.world_model import make_world_model
from icarus_common.errors import short_repr, validate_model
from icarus_common.sb3_surface import SB3Surface

#: Names of the generators spawned from the seed, in spawn order.
RNG_STREAMS = ("policy", "planning", "predict")
#: Icarus' one policy, by the name SB3's first argument takes: the Q-table with epsilon-greedy choice
TABULAR_POLICY = "TabularPolicy"
#: SB3's network policies, refused with a pointer to TABULAR_POLICY
DEEP_POLICIES = ("MlpPolicy", "CnnPolicy", "MultiInputPolicy")


def make_env(env_id: str, verbose: Any = 0):
    """``gym.make(env_id)`` as SB3 makes an env given by name; one-line ``ValueError`` if unregistered
    (Icarus imports no env package: the registering is the caller's, as with any gymnasium id)."""
    if env_id not in gym.registry:
        raise ValueError(
            f"no gymnasium environment {env_id!r} is registered; for the Pharos/R ids (pharos-accel-v0, ...) "
            "run `import envs` first"
        )
    if isinstance(verbose, int) and verbose >= 1:  # (a bad verbose is refused by the surface afterwards)
        print(f"Creating environment from the given name '{env_id}'")
    return gym.make(env_id)


def parameter_group(name: str) -> str:
    """The arrays set together with parameter ``name``: ``q``, ``model``, ``queue`` or a subclass's (``more``)."""
    group = name.split(".", 1)[0]
    return group if group in ("q", "model", "queue") else "more"


def unknown_policy_or_env(value: str, name: str, could_be_env: bool) -> str:
    """The error for a first argument that is neither a policy name nor (when it may be) an env id."""
    if could_be_env:
        return (
            f"{value!r} is neither a policy ({TABULAR_POLICY!r}) nor a registered gymnasium id; "
            "for the Pharos/R ids (pharos-accel-v0, ...) run `import envs` first"
        )
    return f"unknown policy {value!r}: {name} takes {TABULAR_POLICY!r}"


class Icarus(SB3Surface):
    """Tabular Watkins Q-learning with planning by prioritized sweeping (the paper's Figure 1).

    Each hyperparameter's default and its source are in :class:`icarus.config.IcarusConfig`,
    which validates them (one set of bounds for direct calls and experiment files).

    :param policy: SB3's first argument: ``"TabularPolicy"`` (Icarus' only policy, the table), or
        left out: ``Icarus(env)``, ``Icarus(env=env)`` and ``Icarus("TabularPolicy", env)`` are
        the same agent. A string that is no policy name but a registered gymnasium id, with no
        ``env``, is the env id (``Icarus("pharos-accel-v0")``)
    :param env: a gymnasium env or SB3 ``VecEnv`` with a ``Discrete`` action space and ``Discrete``
        or 1-D ``Box`` observations (the latter need ``discretizer`` unless the env has a
        ``default_discretizer`` or is a Pharos/R env: Icarus has default bins for those,
        ``icarus.default_bins``), or a registered gymnasium id, made with ``gym.make`` as SB3 does
        (``import envs`` registers the Pharos/R ids)
    :param alpha: learning rate of every Q update, in (0, 1]
    :param gamma: discount factor, in [0, 1]
    :param epsilon: probability of a uniformly random action (the paper's 10%)
    :param planning: ``"prioritized_sweeping"`` (the paper's), ``"dyna"`` or ``"none"``
    :param planning_limit: most updates after each real step (Figure 1 step 3.7)
    :param delta: queueing threshold of Figure 1 step 3.6
    :param model: ``"deterministic"`` (the paper's) or ``"counts"`` world model
    :param bias_from_past_experience: section 4's bias in states where nothing is known
    :param initial_q: the value every Q(x, a) starts at (Figure 1 step 1: 0)
    :param untried_actions: ``"value"`` (never-tried actions compete with their Q, the paper's) or
        ``"avoid"`` (a greedy tie between tried and never-tried actions goes to the tried ones)
    :param pessimism: the greedy choice maximises Q(x, a) - pessimism / sqrt(n), n the real tries of
        (x, a) (at least 1); 0, the paper's plain argmax
    :param learning_rate_schedule: ``"constant"`` (alpha, the paper's) or ``"one_over_n"``
        (max(alpha, 1/n), n the pair's real tries)
    :param discretizer: percept name -> bin edges or ``{low, high, bins}``, for ``Box`` observations;
        None: the env's ``default_discretizer``, or Icarus' default bins for a Pharos/R env (``icarus.default_bins``)
    :param seed: seed of the agent's generators and of the env's first reset; None: fresh entropy
    :param verbose: SB3's verbosity (0 silent, 1 the logger's table on stdout)
    :param tensorboard_log: folder for TensorBoard event files (SB3's; needs the tensorboard package)
    """

    tb_log_name = "Icarus"
    #: the hyperparameters' model (a subclass with more hyperparameters names its own)
    config_model = IcarusConfig
    #: a subclass's own constructor keywords, set before it calls ``Icarus.__init__`` (which
    #: validates them with the rest in :attr:`config_model`)
    _more_hyperparameters: dict[str, Any] = {}

    def __init__(
        self,
        policy: Any = None,
        env: Any = None,
        *,
        alpha: float = DEFAULTS.alpha,
        gamma: float = DEFAULTS.gamma,
        epsilon: float = DEFAULTS.epsilon,
        planning: str = DEFAULTS.planning,
        planning_limit: int = DEFAULTS.planning_limit,
        delta: float = DEFAULTS.delta,
        model: str = DEFAULTS.model,
        bias_from_past_experience: bool = DEFAULTS.bias_from_past_experience,
        initial_q: float = DEFAULTS.initial_q,
        untried_actions: str = DEFAULTS.untried_actions,
        pessimism: float = DEFAULTS.pessimism,
        learning_rate_schedule: str = DEFAULTS.learning_rate_schedule,
        discretizer: Mapping[str, BinSpec] | None = DEFAULTS.discretizer,
        seed: int | None = None,
        verbose: int = 0,
        tensorboard_log: str | None = None,
    ) -> None:
        settings = check_arguments(
            self.config_model,
            dict(
                alpha=alpha,
                gamma=gamma,
                epsilon=epsilon,
                planning=planning,
                planning_limit=planning_limit,
                delta=delta,
                model=model,
                bias_from_past_experience=bias_from_past_experience,
                initial_q=initial_q,
                untried_actions=untried_actions,
                pessimism=pessimism,
                learning_rate_schedule=learning_rate_schedule,
                discretizer=discretizer,
                **self._more_hyperparameters,
            ),
        )
        env = self._resolve_env(policy, env, verbose)
        self._build(env, settings, seed, verbose=verbose, tensorboard_log=tensorboard_log)

    def _resolve_env(self, policy: Any, env: Any, verbose: Any) -> Any:
        """The env of SB3's ``(policy, env)`` calling styles (see the class docstring), made from
        its id if it is a string; one-line ``ValueError`` for a policy Icarus does not have."""
        name = type(self).__name__
        if isinstance(policy, str):
            if policy in DEEP_POLICIES:
                raise ValueError(
                    f"{name} is tabular and has no {policy!r}: pass {TABULAR_POLICY!r} (or only the env), "
                    f"e.g. {name}({TABULAR_POLICY!r}, env)"
                )
            if policy != TABULAR_POLICY:
                if env is not None or policy not in gym.registry:
                    raise ValueError(unknown_policy_or_env(policy, name, env is None))
                env = policy  # an env id in the policy's place
        elif policy is not None:
            if env is not None:
                raise ValueError(f"policy must be {TABULAR_POLICY!r}, got {short_repr(policy)}")
            env = policy  # Icarus(env)
        if env is None:
            raise ValueError(f"{name} needs an environment; to use a saved agent without one, call {name}.load(path)")
        if isinstance(env, str):
            env = make_env(env, verbose)
        return env

    def _build(
        self, env, settings: IcarusConfig, seed: int | None, *, verbose: int, tensorboard_log: str | None
    ) -> None:
        """The constructor's work once the hyperparameters are validated (a subclass's constructor calls it)."""
        interface = EnvironmentInterface.from_env(env, settings.agent_kwargs()["discretizer"])
        self._read_env(env)
        self._setup(interface, settings, check_seed(seed))
        self._init_surface(env, seed=self.seed, verbose=verbose, tensorboard_log=tensorboard_log)

    @classmethod
    def from_spaces(
        cls,
        observation_space,
        action_space,
        *,
        percept_names=None,
        default_discretizer: Mapping[str, BinSpec] | None = None,
        seed: int | None = None,
        **hyperparameters,
    ) -> Icarus:
        """An agent with no env, driven from outside through :meth:`act` and :meth:`observe` (a
        subsumption module); ``set_env`` gives it one to ``learn`` on. ``default_discretizer`` (an
        env's, ``icarus.interface.default_discretizer_of``) serves when ``discretizer`` is not given."""
        settings = check_arguments(cls.config_model, hyperparameters)
        interface = EnvironmentInterface(
            observation_space,
            action_space,
            percept_names=percept_names,
            discretizer=settings.agent_kwargs()["discretizer"] or default_discretizer,
        )
        agent = cls.__new__(cls)
        agent._setup(interface, settings, check_seed(seed))
        agent._init_surface(None, seed=agent.seed, verbose=0, tensorboard_log=None)
        return agent

    @classmethod
    def from_config(
        cls,
        config: Mapping[str, Any] | None,
        env,
        *,
        seed: int | None = None,
        source: str | None = None,
        prefix: str = "agent",
    ) -> Icarus:
        """An agent from a config mapping (the ``agent`` section of an experiment file).

        A bad value raises :class:`icarus_common.errors.ConfigError` naming ``source`` and the key path
        under ``prefix``. ``seed`` is not part of the section.
        """
        settings = validate_model(cls.config_model, dict(config or {}), source=source, prefix=prefix)
        return cls.from_settings(env, settings, seed=seed)

    @classmethod
    def from_settings(cls, env, settings: IcarusConfig, *, seed: int | None = None) -> Icarus:
        """An agent from already validated hyperparameters (an experiment's typed ``agent`` section):
        the keyword constructor's work without validating them again."""
        if not isinstance(settings, cls.config_model):
            raise TypeError(f"settings must be a {cls.config_model.__name__}, got {type(settings).__name__}")
        agent = cls.__new__(cls)
        agent._build(env, settings, seed, verbose=0, tensorboard_log=None)
        return agent

    # Construction ---------------------------------------------------------------------------
    def _setup(self, interface: EnvironmentInterface, settings: IcarusConfig, seed: int | None) -> None:
        self.settings = settings
        self.alpha = settings.alpha
        self.gamma = settings.gamma
        self.epsilon = settings.epsilon
        self.planning = settings.planning
        self.planning_limit = settings.planning_limit
        self.delta = settings.delta
        self.model = settings.model
        self.bias_from_past_experience = settings.bias_from_past_experience
        self.initial_q = settings.initial_q
        self.untried_actions = settings.untried_actions
        self.pessimism = settings.pessimism
        self.learning_rate_schedule = settings.learning_rate_schedule
        self.seed = seed

        self.interface = interface
        self.discretizer = interface.discretizer
        self.observation_space = interface.observation_space
        self.action_space = interface.action_space
        self.q_table = QTable(interface.n_states, interface.n_actions, self.initial_q)
        self.world_model = make_world_model(self.model, interface.n_states, interface.n_actions, self.gamma)
        self.rngs: dict[str, np.random.Generator] = dict(
            zip(RNG_STREAMS, (np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(len(RNG_STREAMS))))
        )
        one_over_n = self.learning_rate_schedule == "one_over_n"
        if self.planning == "prioritized_sweeping":
            self.learner = PrioritizedSweeping(
                self.q_table,
                self.world_model,
                alpha=self.alpha,
                delta=self.delta,
                planning_limit=self.planning_limit,
                one_over_n=one_over_n,
            )
        elif self.planning == "dyna":
            self.learner = DynaQ(
                self.q_table,
                self.world_model,
                alpha=self.alpha,
                gamma=self.gamma,
                planning_limit=self.planning_limit,
                rng=self.rngs["planning"],
                one_over_n=one_over_n,
            )
        else:
            self.learner = OneStepQLearning(
                self.q_table, self.world_model, alpha=self.alpha, gamma=self.gamma, one_over_n=one_over_n
            )
        self.policy = EpsilonGreedyPolicy(
            self.q_table,
            self.world_model,
            epsilon=self.epsilon,
            bias_from_past_experience=self.bias_from_past_experience,
            avoid_untried=self.untried_actions == "avoid",
            pessimism=self.pessimism,
        )
        #: Q updates made, direct and planning
        self.num_updates = 0
        # Per sub-env: the state of the last observation and the one before it in the same episode
        # (the bias rule's previous state; None at an episode's start).
        self._states: list[int | None] = []
        self._previous_states: list[int | None] = []

    # Hooks for subclasses (icarus.active_agent) ------------------------------------------------
    def allowed_actions(self, observation, state: int) -> Sequence[int] | None:
        """The action indices (table columns) the policy may choose for ``observation``, whose table
        row is ``state``; None: all of them (Icarus). Read by :meth:`act` and :meth:`predict`
        alike, for the greedy choice and for exploration; a non-empty list when not None."""
        return None

    def _read_env(self, env) -> None:
        """Read what the agent needs of ``env`` beyond its spaces (nothing, for Icarus)."""

    def _save_more(self, header: dict[str, Any]) -> None:
        """Add a subclass's own settings to a save file's header (nothing, for Icarus)."""

    def _load_more(self, header: dict[str, Any]) -> None:
        """Restore what :meth:`_save_more` added (nothing, for Icarus)."""

    def _more_parameters(self) -> dict[str, np.ndarray]:
        """A subclass's own learned arrays, for :meth:`get_parameters` and the save file (none, for Icarus)."""
        return {}

    def _set_more_parameters(self, arrays: dict[str, np.ndarray]) -> None:
        """Restore what :meth:`_more_parameters` gave, when ``arrays`` holds it (nothing, for Icarus)."""

    # Acting and learning --------------------------------------------------------------------
    def act(self, observation, previous_state: int | None = None) -> tuple[int, int]:
        """The action :meth:`learn` would take for ``observation``: ``(env action, its table row)``.

        ``previous_state`` is the table row of the previous real step of the same episode (None at
        an episode's start), for bias from past experience. Draws from the ``policy`` generator,
        so an outside loop (the subsumption stack) drives the agent exactly as ``learn`` does.
        """
        state = self.interface.state(observation)
        action = self.policy.act(
            state, previous_state, self.rngs["policy"], False, self.allowed_actions(observation, state)
        )
        return self.interface.env_action(action), state

    def observe(self, obs, action, reward: float, next_obs, terminated: bool, truncated: bool) -> int:
        """Learn from one real step: the exact update :meth:`learn` makes for each of its steps.

        ``action`` is the environment's action (as :meth:`predict` returns it). The world model
        records ``(x, a, y, r, terminated)``, then the learner updates Q (for prioritized
        sweeping: queue the pair if surprising, then sweep up to ``planning_limit`` updates). A
        terminated step does not bootstrap from ``next_obs``; a truncated one does (``truncated``
        changes nothing else). The caller must not pass a transition across a reset; each call
        counts one step in ``num_timesteps``. Returns the number of Q updates made.
        """
        self.num_timesteps += 1
        return self._update(obs, action, reward, next_obs, terminated)

    def _update(self, obs, action, reward: float, next_obs, terminated: bool) -> int:
        interface = self.interface
        x = interface.state(obs)
        a = interface.action_index(action)
        y = interface.state(next_obs)
        r = float(reward)
        if not math.isfinite(r):
            raise ValueError(f"reward must be a finite number, got {reward!r}")
        key = x * interface.n_actions + a
        terminal = bool(terminated)
        self.world_model.record(key, y, r, terminal)
        updates = self.learner.learn(key, y, r, terminal)
        self.num_updates += updates
        return updates

    # SB3 surface hooks ------------------------------------------------------------------------
    def _check_env(self, env) -> None:
        self.interface.check_env(env)

    def _actions(self, observations) -> np.ndarray:
        actions = np.empty(self.n_envs, dtype=np.int64)
        for i in range(self.n_envs):
            actions[i], self._states[i] = self.act(observations[i], self._previous_states[i])
        return actions

    def _learn_transition(self, index, obs, action, reward, next_obs, terminated, truncated, info) -> None:
        self._update(obs, action, reward, next_obs, terminated)  # learn() counts the step itself
        self._previous_states[index] = self._states[index]

    def _start_episode(self, index: int) -> None:
        if len(self._previous_states) != self.n_envs:
            self._states = [None] * self.n_envs
            self._previous_states = [None] * self.n_envs
        self._states[index] = None
        self._previous_states[index] = None

    def _record_training(self, logger) -> None:
        logger.record("train/epsilon", self.epsilon)
        logger.record("train/num_updates", self.num_updates)
        queue = getattr(self.learner, "queue", None)
        if queue is not None:
            logger.record("train/queue_length", len(queue))
        logger.record("train/known_states", int(sum(self.world_model.known)))

    def predict(
        self,
        observation,
        state: np.ndarray | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, np.ndarray | None]:
        """The action for ``observation`` (one, or a batch with a leading dimension), SB3-style.

        Returns ``(action, state)``: ``action`` is an ``np.int64`` for one observation, an int64
        array for a batch, in the environment's action numbering. With
        ``bias_from_past_experience`` the returned ``state`` is an int64 array holding each
        observation's table row, and passing it back as ``state`` on the next call makes it the
        *previous state* of the bias rule (like SB3's recurrent policies); ``episode_start=True``
        (per observation) discards it, and ``state=None`` means no previous state. Without bias,
        ``state`` is ignored and None is returned. ``deterministic=True`` is greedy with ties to
        the lowest action index and draws no random numbers; otherwise epsilon-greedy with the
        ``predict`` generator (never the one ``learn`` uses). Either way only the observation's
        :meth:`allowed_actions` are candidates, as in :meth:`act`.
        """
        interface = self.interface
        rng = self.rngs["predict"]
        batch = interface.is_batch(observation)
        if not batch and (state is None or not self.bias_from_past_experience):
            # The common case (one observation, no previous state), without the batch bookkeeping.
            s = interface.state(observation)
            allowed = self.allowed_actions(observation, s)
            action = np.int64(interface.env_action(self.policy.act(s, None, rng, deterministic, allowed)))
            return action, (np.array([s], dtype=np.int64) if self.bias_from_past_experience else None)
        observations = list(observation) if batch else [observation]
        states = [interface.state(o) for o in observations]
        previous: list[int | None] = [None] * len(states)
        if self.bias_from_past_experience and state is not None:
            prior = np.asarray(state, dtype=np.int64).reshape(-1)
            if prior.shape[0] != len(states):
                raise ValueError(f"state holds {prior.shape[0]} entries for {len(states)} observations")
            starts = (
                np.zeros(len(states), dtype=bool)
                if episode_start is None
                else np.broadcast_to(np.asarray(episode_start, dtype=bool).reshape(-1), (len(states),))
            )
            for i, (p, start) in enumerate(zip(prior.tolist(), starts.tolist())):
                if not start and p >= 0:
                    if p >= interface.n_states:
                        raise ValueError(f"state entry {p} is not a table row (0..{interface.n_states - 1})")
                    previous[i] = p
        policy, allowed_actions = self.policy, self.allowed_actions
        actions = [
            interface.env_action(policy.act(s, p, rng, deterministic, allowed_actions(o, s)))
            for o, s, p in zip(observations, states, previous)
        ]
        out_state = np.array(states, dtype=np.int64) if self.bias_from_past_experience else None
        if batch:
            return np.array(actions, dtype=np.int64), out_state
        return np.int64(actions[0]), out_state

    # Persistence ----------------------------------------------------------------------------
    def hyperparameters(self) -> dict[str, Any]:
        """The constructor's keyword arguments that made this agent (JSON-able)."""
        return {**self.settings.model_dump(mode="json"), "seed": self.seed}

    def save(self, path: str | os.PathLike) -> None:
        """Write everything to one file atomically (:mod:`icarus.save_file`); ``.npz`` is appended
        to a path without a suffix (as SB3 appends ``.zip``).

        The file holds the Q-table, world model, priority queue, discretiser, hyperparameters,
        counters, generator states and learn()'s position in the episodes, so that ``load`` with
        ``force_reset=False`` on the same environment continues exactly as if never saved.
        """
        hyper = self.hyperparameters()
        hyper.pop("discretizer")
        running = self._last_obs is not None
        header = {
            "icarus_version": __version__,
            "hyperparameters": hyper,
            "interface": self.interface.describe(),
            "num_timesteps": self.num_timesteps,
            "num_updates": self.num_updates,
            "rng_states": {name: rng.bit_generator.state for name, rng in self.rngs.items()},
            "previous_states": list(self._previous_states) if running else None,
            "env_seeded": self._env_seeded,
        }
        arrays = self.get_parameters()
        if running:
            arrays["last_obs"] = np.asarray(self._last_obs)
        self._save_more(header)
        write_agent_file(save_path(path), header, arrays)

    def get_parameters(self) -> dict[str, np.ndarray]:
        """What the agent has learned, as arrays (SB3's ``get_parameters``, with tables for tensors).

        ``"q"``: the Q-table, shape (n_states, n_actions); ``"model.*"``: the world model
        (``model.pairs``, the tried pairs' keys ``state * n_actions + action``, and per pair its
        outcome: ``model.next_state``/``reward``/``terminal`` for the deterministic model,
        ``model.reward`` (mean), ``model.outcome_*`` for the counts model; ``model.count``, the
        tries; ``model.pred_*``, the predecessor links); ``"queue.keys"``/``"queue.priorities"``:
        prioritized sweeping's pending updates; a subclass adds its own (ActiveIcarus: the
        suppressed states). These are the save file's arrays; copies, so changing them changes
        nothing until :meth:`set_parameters`.
        """
        arrays = {"q": self.q_table.to_array()}
        arrays.update({f"model.{name}": a for name, a in self.world_model.to_arrays().items()})
        if isinstance(self.learner, PrioritizedSweeping):
            items = self.learner.queue.items()
            arrays["queue.keys"] = np.array([k for k, _ in items], dtype=np.int64)
            arrays["queue.priorities"] = np.array([p for _, p in items], dtype=np.float64)
        arrays.update(self._more_parameters())
        return arrays

    def set_parameters(
        self, load_path_or_dict: str | os.PathLike | Mapping[str, Any], exact_match: bool = True
    ) -> None:
        """Replace what the agent has learned by :meth:`get_parameters`' arrays, or a save file's (SB3's).

        Hyperparameters, counters and generators stay. ``exact_match=True`` (SB3's default) needs
        every array; ``False`` replaces only the groups given (``q``, ``model.*``, ``queue.*``,
        a subclass's), each group whole. ``ValueError`` for an array this agent does not have, a
        missing one, or one that does not fit the table (shape, range, non-finite values).
        """
        if isinstance(load_path_or_dict, Mapping):
            arrays = {str(k): np.asarray(v) for k, v in load_path_or_dict.items()}
        else:
            arrays = read_agent_file(save_path(load_path_or_dict, reading=True))[1]
            arrays.pop("last_obs", None)
        names = set(self.get_parameters())
        unknown = sorted(set(arrays) - names)
        if unknown:
            raise ValueError(f"no parameter {unknown[0]!r} in this agent; its parameters: {', '.join(sorted(names))}")
        required = names - self._optional_parameters()
        missing = sorted(required - set(arrays))
        if exact_match and missing:
            raise ValueError(f"parameter {missing[0]!r} missing (exact_match=True needs all of them)")
        given_groups = {parameter_group(name) for name in arrays}
        partial = [name for name in missing if parameter_group(name) in given_groups]
        if partial:
            group = parameter_group(partial[0])
            label = type(self).__name__ if group == "more" else group
            raise ValueError(f"parameter {partial[0]!r} missing: the {label} arrays go together")
        try:
            self._set_parameter_arrays(arrays)
        except (ValueError, KeyError, IndexError, TypeError) as error:
            raise ValueError(f"invalid parameters: {error}") from None

    def _optional_parameters(self) -> set[str]:
        """Parameters that may be left out even with ``exact_match`` (older files lack them)."""
        return {f"model.{name}" for name in self.world_model.optional_arrays}

    def _set_parameter_arrays(self, arrays: dict[str, np.ndarray]) -> None:
        """Load the groups of :meth:`get_parameters` present in ``arrays``, all checked before any is
        changed."""
        n_states, n_actions = self.interface.n_states, self.interface.n_actions
        check_arrays(arrays, n_states=n_states, n_actions=n_actions)
        q = arrays.get("q")
        if q is not None:
            if q.shape != (n_states, n_actions):
                raise ValueError(f"its Q-table has shape {q.shape}, expected {(n_states, n_actions)}")
            if not np.all(np.isfinite(q)):
                raise ValueError("its Q-table holds values that are not finite numbers")
        model = {k.removeprefix("model."): a for k, a in arrays.items() if k.startswith("model.")}
        loaded = None
        if model:
            loaded = make_world_model(self.model, n_states, n_actions, self.gamma)
            loaded.load_arrays(model)
        if q is not None:
            self.q_table.load_array(q)
        if loaded is not None:
            self.world_model.adopt(loaded)
        if "queue.keys" in arrays:
            self.learner.queue.restore(list(zip(arrays["queue.keys"].tolist(), arrays["queue.priorities"].tolist())))
        self._set_more_parameters(arrays)

    @classmethod
    def load(
        cls,
        path: str | os.PathLike,
        env=None,
        *,
        force_reset: bool = True,
        verbose: int = 0,
        tensorboard_log: str | None = None,
    ) -> Icarus:
        """The agent saved at ``path`` (or ``path.npz``, as SB3 tries ``.zip``); ``ValueError``
        naming the file if it is not a valid save.

        With ``env`` (checked to have the saved spaces) the agent can ``learn``; without, only
        ``predict``. ``force_reset=True`` (SB3's default) starts new episodes at the next
        ``learn``; ``False`` continues the saved ones, which is right only when ``env`` is the
        very environment the agent was running on, in the state it had at ``save``.
        """
        path = save_path(path, reading=True)
        header, arrays = read_agent_file(path)
        with rebuilding(os.fspath(path), "Icarus save file"):
            agent = cls.__new__(cls)
            interface = EnvironmentInterface.from_description(header["interface"])
            hyper = dict(header["hyperparameters"])
            seed = check_seed(hyper.pop("seed"))
            settings = check_arguments(cls.config_model, {**hyper, "discretizer": interface.discretizer_spec()})
            agent._setup(interface, settings, seed)
            agent._load_more(header)
            required = set(agent.get_parameters()) - agent._optional_parameters()
            missing = sorted(required - set(arrays))
            if missing:
                raise KeyError(missing[0])
            agent._set_parameter_arrays(arrays)
            for stream, state in header["rng_states"].items():
                agent.rngs[stream].bit_generator.state = state
            agent._init_surface(None, seed=seed, verbose=verbose, tensorboard_log=tensorboard_log)
            agent.num_timesteps = int(header["num_timesteps"])
            agent.num_updates = int(header["num_updates"])
            agent._env_seeded = bool(header["env_seeded"])
            running = "last_obs" in arrays and not force_reset
            previous = header.get("previous_states")
            last_obs = arrays.get("last_obs")
            if header["version"] == 1 and last_obs is not None:  # one episode position, not one per sub-env
                previous, last_obs = [header["previous_state"]], last_obs[None]
            if running:
                agent._last_obs = last_obs
                agent.n_envs = len(previous)
                agent._previous_states = [None if p is None else int(p) for p in previous]
                agent._states = [None] * agent.n_envs
        if env is not None:
            agent.set_env(env, force_reset=not running)
        return agent
