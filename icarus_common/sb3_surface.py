"""The Stable-Baselines3 algorithm surface, for agents that are not SB3 algorithms.

Icarus, the rule-based driver and the subsumption stack act and learn differently, but each is
used as an SB3 algorithm is: it takes a gymnasium env or a ``VecEnv`` (a plain env is wrapped in
``Monitor`` and ``DummyVecEnv``, as ``BaseAlgorithm._wrap_env`` does), ``get_env()`` returns that
``VecEnv``, ``learn`` accepts SB3 callbacks, ``verbose``, ``tensorboard_log``, ``tb_log_name`` and
``log_interval`` and records through SB3's logger. :class:`SB3Surface` holds all of that once and
runs the one step loop (:meth:`SB3Surface.learn`, a template method like SB3's
``collect_rollouts`` -> ``_on_step``); an agent fills in three hooks:

* ``_actions(observations) -> actions`` for every sub-env (and remembers what it needs),
* ``_learn_transition(index, obs, action, reward, next_obs, terminated, truncated, info)`` for
  every sub-env's real step, in sub-env order (``next_obs`` is the step's own observation, also
  at an episode's end: the ``VecEnv``'s ``terminal_observation``),
* ``_start_episode(index)`` when sub-env ``index`` starts an episode,

and optionally ``_check_env(vec_env)`` and ``_record_training(logger)``.

``rollout/lap_time_mean`` is recorded for envs that say when a lap is finished: an env (unwrapped)
with a ``lap_completed(info) -> bool`` method, as the Pharos/R envs have (``envs.laps``).

Stable-Baselines3 (and torch, which it imports) is imported only when an agent is given an env, a
logger or callbacks, never by ``import icarus``.
"""

from __future__ import annotations

import sys
import time
from collections import deque
from collections.abc import Callable
from typing import Any

import numpy as np

#: episodes in the rolling means of ``rollout/*`` (SB3's ``stats_window_size`` default)
STATS_WINDOW = 100


def check_total_timesteps(total_timesteps: Any) -> int:
    if isinstance(total_timesteps, bool) or not isinstance(total_timesteps, (int, np.integer)) or total_timesteps < 0:
        raise ValueError(f"total_timesteps must be an integer >= 0, got {total_timesteps!r}")
    return int(total_timesteps)


def is_vec_env(env: Any) -> bool:
    from stable_baselines3.common.vec_env import VecEnv

    return isinstance(env, VecEnv)


def wrap_env(env: Any, verbose: int = 0):
    """A ``VecEnv`` for ``env``: itself if it is one, else ``DummyVecEnv([Monitor(env)])`` (SB3's rule)."""
    from stable_baselines3.common.env_util import is_wrapped
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv

    if isinstance(env, VecEnv):
        return env
    if not is_wrapped(env, Monitor):
        if verbose >= 1:
            print("Wrapping the env with a `Monitor` wrapper")
        env = Monitor(env)
    if verbose >= 1:
        print("Wrapping the env in a DummyVecEnv.")
    return DummyVecEnv([lambda: env])


def env_attribute(env: Any, name: str, default: Any = None) -> Any:
    """An attribute of the (first) underlying env of ``env`` (a gymnasium env, wrapper or VecEnv)."""
    try:
        if hasattr(env, "get_attr") and hasattr(env, "num_envs"):
            return env.get_attr(name, indices=[0])[0]
        if hasattr(env, "get_wrapper_attr"):
            return env.get_wrapper_attr(name)
        return getattr(getattr(env, "unwrapped", env), name)
    except AttributeError:
        return default


class SB3Surface:
    """What SB3's ``BaseAlgorithm`` gives its algorithms, for the agents here (module docstring).

    A subclass calls :meth:`_init_surface` from its constructor and fills in the hooks.
    """

    #: SB3's default ``tb_log_name`` is the algorithm's name
    tb_log_name = "run"

    def _init_surface(self, env: Any, *, seed: int | None, verbose: int, tensorboard_log: str | None) -> None:
        if isinstance(verbose, bool) or not isinstance(verbose, (int, np.integer)) or verbose < 0:
            raise ValueError(f"verbose must be an integer >= 0 (0 silent, 1 info, 2 debug), got {verbose!r}")
        self.seed = seed
        self.verbose = int(verbose)
        self.tensorboard_log = None if tensorboard_log is None else str(tensorboard_log)
        #: real environment steps taken by learn() (summed over sub-envs, as SB3 counts them)
        self.num_timesteps = 0
        self._episode_num = 0
        self._total_timesteps = 0
        self._num_timesteps_at_start = 0
        self.start_time = 0
        self.ep_info_buffer: deque | None = None
        self.lap_time_buffer: deque | None = None
        self._logger = None
        self._custom_logger = False
        self.env = None
        self.n_envs = 1
        self._lap_completed: Callable[[dict], bool] | None = None
        self._last_obs: np.ndarray | None = None
        self._env_seeded = False
        if env is not None:
            self.set_env(env)

    # Environment ------------------------------------------------------------------------------
    def get_env(self):
        """The ``VecEnv`` learn() runs on (None when there is none)."""
        return self.env

    def get_vec_normalize_env(self):
        """The ``VecNormalize`` wrapper of the env, if any (SB3's ``EvalCallback`` syncs it)."""
        if self.env is None:
            return None
        from stable_baselines3.common.vec_env import unwrap_vec_normalize

        return unwrap_vec_normalize(self.env)

    def set_env(self, env, force_reset: bool = True) -> None:
        """Run on ``env`` (a gymnasium env or a VecEnv with the same spaces) from now on.

        ``force_reset`` (SB3's default) starts new episodes at the next ``learn``.
        """
        if env is None:
            raise ValueError(f"{type(self).__name__}.set_env needs an environment")
        vec_env = wrap_env(env, self.verbose)
        self._check_env(vec_env)
        self.env = vec_env
        self.n_envs = int(vec_env.num_envs)
        self._lap_completed = env_attribute(vec_env, "lap_completed")
        if force_reset:
            self._last_obs = None

    def _check_env(self, env) -> None:
        """Raise ``ValueError`` if ``env`` (a VecEnv) does not fit the agent (spaces, kind, count)."""

    # Logging ----------------------------------------------------------------------------------
    @property
    def logger(self):
        """SB3's logger: the one ``set_logger`` gave, else the one ``learn`` configured (silent before)."""
        if self._logger is None:
            from stable_baselines3.common.logger import Logger

            self._logger = Logger(folder=None, output_formats=[])
        return self._logger

    def set_logger(self, logger) -> None:
        """Use ``logger`` (e.g. ``stable_baselines3.common.logger.configure(dir, ["csv"])``) from now on."""
        self._logger = logger
        self._custom_logger = True

    def dump_logs(self) -> None:
        """Record and write what SB3's off-policy algorithms do, plus the lap time and the agent's own."""
        from stable_baselines3.common.utils import safe_mean

        logger = self.logger
        time_elapsed = max((time.time_ns() - self.start_time) / 1e9, sys.float_info.epsilon)
        fps = int((self.num_timesteps - self._num_timesteps_at_start) / time_elapsed)
        logger.record("time/episodes", self._episode_num, exclude="tensorboard")
        if self.ep_info_buffer:
            logger.record("rollout/ep_rew_mean", safe_mean([ep["r"] for ep in self.ep_info_buffer]))
            logger.record("rollout/ep_len_mean", safe_mean([ep["l"] for ep in self.ep_info_buffer]))
        if self.lap_time_buffer:
            logger.record("rollout/lap_time_mean", safe_mean(list(self.lap_time_buffer)))
        logger.record("time/fps", fps)
        logger.record("time/time_elapsed", int(time_elapsed), exclude="tensorboard")
        logger.record("time/total_timesteps", self.num_timesteps, exclude="tensorboard")
        self._record_training(logger)
        logger.dump(step=self.num_timesteps)

    def _record_training(self, logger) -> None:
        """Record the agent's own ``train/*`` values (nothing for an agent that does not learn)."""

    def _update_info_buffer(self, infos: list[dict], dones: np.ndarray) -> None:
        for info, done in zip(infos, dones):
            episode = info.get("episode")
            if episode is not None:
                self.ep_info_buffer.append(episode)
            if done and "lap_time_s" in info and self._lap_completed is not None and self._lap_completed(info):
                self.lap_time_buffer.append(float(info["lap_time_s"]))

    # The step loop ----------------------------------------------------------------------------
    def learn(
        self,
        total_timesteps: int,
        callback=None,
        log_interval: int | None = 4,
        tb_log_name: str | None = None,
        reset_num_timesteps: bool = True,
        progress_bar: bool = False,
    ):
        """Act in and learn from the env for ``total_timesteps`` real steps; returns self.

        As SB3's off-policy ``learn``: each step the agent picks an action for every sub-env, the
        VecEnv steps (resetting finished episodes itself), the agent learns from each sub-env's
        transition in order, then the callbacks see the step (``locals`` hold ``actions``,
        ``new_obs``, ``rewards``, ``dones``, ``infos``; ``on_step() == False`` stops). Logs are
        dumped every ``log_interval`` episodes (None: never). ``reset_num_timesteps=False``
        continues the step count and the episodes, so ``learn(n)`` then ``learn(m, False)`` is
        ``learn(n + m)``; what was learned always carries over.
        """
        total_timesteps, callback = self._setup_learn(
            total_timesteps, callback, reset_num_timesteps, tb_log_name or self.tb_log_name, progress_bar
        )
        callback.on_training_start(locals(), globals())
        env = self.env
        while self.num_timesteps < total_timesteps:
            obs = self._last_obs
            actions = self._actions(obs)
            new_obs, rewards, dones, infos = env.step(actions)
            self.num_timesteps += env.num_envs
            for i, info in enumerate(infos):
                done = bool(dones[i])
                truncated = done and bool(info.get("TimeLimit.truncated", False))
                next_obs = info["terminal_observation"] if done else new_obs[i]
                self._learn_transition(
                    i, obs[i], actions[i], float(rewards[i]), next_obs, done and not truncated, truncated, info
                )
            self._last_obs = new_obs
            finished = np.flatnonzero(dones).tolist()
            for i in finished:
                self._start_episode(i)
            callback.update_locals(locals())
            if not callback.on_step():
                break
            self._update_info_buffer(infos, dones)
            for _ in finished:
                self._episode_num += 1
                if log_interval is not None and self._episode_num % log_interval == 0:
                    self.dump_logs()
        callback.on_training_end()
        return self

    def _setup_learn(self, total_timesteps, callback, reset_num_timesteps, tb_log_name, progress_bar):
        """As SB3's ``BaseAlgorithm._setup_learn``: counters, episode buffers, first reset, logger, callback."""
        if self.env is None:
            name = type(self).__name__
            raise ValueError(f"no environment to learn on: pass env to {name}.load(path, env) or call set_env(env)")
        total_timesteps = check_total_timesteps(total_timesteps)
        self.start_time = time.time_ns()
        if self.ep_info_buffer is None or reset_num_timesteps:
            self.ep_info_buffer = deque(maxlen=STATS_WINDOW)
            self.lap_time_buffer = deque(maxlen=STATS_WINDOW)
        if reset_num_timesteps:
            self.num_timesteps = 0
            self._episode_num = 0
        else:
            total_timesteps += self.num_timesteps
        self._total_timesteps = total_timesteps
        self._num_timesteps_at_start = self.num_timesteps
        if reset_num_timesteps or self._last_obs is None:
            self._reset_env()
        if not self._custom_logger:
            from stable_baselines3.common.utils import configure_logger

            self._logger = configure_logger(self.verbose, self.tensorboard_log, tb_log_name, reset_num_timesteps)
        return total_timesteps, self._init_callback(callback, progress_bar)

    def _init_callback(self, callback, progress_bar: bool):
        """As SB3's ``_init_callback``: a list, a callable or None becomes one callback; a progress bar
        is SB3's own ``ProgressBarCallback``."""
        from stable_baselines3.common.callbacks import BaseCallback, CallbackList, ConvertCallback, ProgressBarCallback

        if callback is None:
            callback = CallbackList([])
        elif isinstance(callback, list):
            callback = CallbackList(callback)
        elif not isinstance(callback, BaseCallback):
            callback = ConvertCallback(callback)
        if progress_bar:
            callback = CallbackList([callback, ProgressBarCallback()])
        callback.init_callback(self)
        return callback

    def _reset_env(self) -> None:
        """Reset every sub-env; the first reset this agent makes is seeded with its seed (SB3 seeds
        ``env.seed(seed)`` once: sub-env i gets ``seed + i``), later ones go on with the envs' own
        generators. The flag is saved with the agent, so a loaded agent does not re-seed."""
        if not self._env_seeded:
            if self.seed is not None:
                self.env.seed(self.seed)
            self._env_seeded = True
        self._last_obs = self.env.reset()
        for i in range(self.n_envs):
            self._start_episode(i)

    # Hooks --------------------------------------------------------------------------------------
    def _actions(self, observations: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def _learn_transition(
        self, index: int, obs, action, reward: float, next_obs, terminated: bool, truncated: bool, info: dict
    ) -> None:
        """Learn from sub-env ``index``'s real step (nothing, for an agent that does not learn)."""

    def _start_episode(self, index: int) -> None:
        """Sub-env ``index`` starts an episode: forget what belonged to the previous one."""
