"""The rule-based expert (``algorithm: rule_based``), the role of the paper's Ulysses (section 2).

No learning: it drives with highway-env's IDM and MOBIL (:mod:`baselines.expert_driver`) and is
the reference for what good driving scores on each task. It offers the SB3 agent surface of
docs/CONTRACTS.md so the ordinary training runner fills its run folder: ``learn`` drives the env
for the budget and calls the callbacks exactly like SB3's off-policy loop.

It perceives through the simulator (``env.unwrapped``: the robot, its leader, the adjacent lanes),
not only through the observation, so it needs a local Pharos/R env: ``pharos-remote-v0`` does not
expose the simulator. ``predict(obs)`` answers for the env it was last pointed at with
:meth:`RuleBasedDriver.perceive_through` (``lab.measure.evaluation.run_episode`` does that before every
episode; give it the eval env before SB3's ``EvalCallback`` or ``evaluate_policy``), by default the
env it was built or loaded with, and checks that ``obs`` is that env's current observation.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from baselines.expert_driver import ExpertDriver
from baselines.rule_based_config import RuleBasedConfig
from icarus.config import check_seed
from icarus_common import model_files
from icarus_common.atomic import atomic_write_text
from icarus_common.errors import UserError, validate_model
from icarus_common.sb3_surface import SB3Surface

FILE_FORMAT = "icarus-rule-based"
FILE_VERSION = 1


def pharos_env(env):
    """The local Pharos/R env behind ``env`` (a gymnasium env or a one-env ``DummyVecEnv``), or a
    UserError saying why it must be one."""
    from envs.pharos_env import PharosEnv

    envs = getattr(env, "envs", None)  # a DummyVecEnv holds its envs in this process
    if envs is not None:
        if len(envs) != 1:
            raise UserError(f"the rule_based driver reads one simulator: give it one env, not {len(envs)}")
        env = envs[0]
    base = getattr(env, "unwrapped", env)
    if not isinstance(base, PharosEnv):
        raise UserError(
            f"the rule_based driver reads the simulator's state through env.unwrapped (like Ulysses' "
            f"perceptual requests to Pharos), so it needs a local Pharos/R env (pharos-accel-v0, "
            f"pharos-multilane-v0) or a DummyVecEnv of one; got {type(base).__name__}"
        )
    return base


class RuleBasedDriver(SB3Surface):
    """IDM/MOBIL expert with the SB3 surface: learn (drive only), predict, save, load.

    :param env: the env to drive (a local Pharos/R env, or a ``DummyVecEnv`` of one)
    :param config: IDM and MOBIL parameters (:class:`baselines.rule_based_config.RuleBasedConfig`)
    :param seed: seed of the env's first reset (the driver itself has no randomness)
    :param verbose: SB3's verbosity
    :param tensorboard_log: folder for TensorBoard event files
    """

    tb_log_name = "RuleBased"

    def __init__(
        self,
        env=None,
        config: RuleBasedConfig | None = None,
        seed: int | None = None,
        *,
        verbose: int = 0,
        tensorboard_log: str | None = None,
    ) -> None:
        self.config = config or RuleBasedConfig()
        self.driver = ExpertDriver(self.config)
        self._perception_env = None
        self._init_surface(env, seed=check_seed(seed), verbose=verbose, tensorboard_log=tensorboard_log)

    # SB3 surface ----------------------------------------------------------------------------
    def _check_env(self, env) -> None:
        pharos_env(env)

    def set_env(self, env, force_reset: bool = True) -> None:
        super().set_env(env, force_reset)
        self._perception_env = self.env

    def perceive_through(self, env) -> None:
        """Answer ``predict`` for ``env`` from now on (an evaluation env, say); ``learn`` keeps its own."""
        pharos_env(env)
        self._perception_env = env

    def action_for(self, env) -> int:
        """The env action for ``env``'s current state."""
        base = pharos_env(env)
        acceleration, lane_change = self.driver.command(base)
        return base.encode_command(acceleration, lane_change)

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = False):
        """``(action, None)`` for the current state of the env the driver perceives through.

        ``deterministic`` changes nothing (the driver has no randomness). One observation, or a
        batch of one (SB3's ``evaluate_policy``): the driver reads one simulator.
        """
        env = self._perception_env
        if env is None:
            raise ValueError(
                "the rule_based driver has no env to perceive through: pass env to load() or call set_env(env)"
            )
        base = pharos_env(env)
        obs = np.asarray(observation, dtype=np.float32)
        space = base.observation_space
        batch = obs.shape == (1, *space.shape)
        if batch:
            obs = obs[0]
        if obs.shape != space.shape:
            raise ValueError(
                f"the rule_based driver takes one observation of shape {space.shape} (it reads one simulator), "
                f"got shape {np.shape(observation)}"
            )
        if base.road is None:
            raise ValueError("the env the rule_based driver perceives through has not been reset")
        current = base.observation_type.observe()
        if not np.allclose(obs, current, rtol=1e-5, atol=1e-4):
            raise ValueError(
                f"observation {obs.tolist()} is not the current observation {current.tolist()} of the env the "
                f"rule_based driver perceives through; call perceive_through(env) for the env being driven"
            )
        action = np.int64(self.action_for(env))
        return (np.array([action]) if batch else action), None

    def _actions(self, observations) -> np.ndarray:
        return np.array([self.action_for(self.env)], dtype=np.int64)

    # Persistence ----------------------------------------------------------------------------
    def save(self, path: str | os.PathLike) -> None:
        """A small JSON file (parameters, step count, seed), written atomically."""
        payload = {
            "format": FILE_FORMAT,
            "version": FILE_VERSION,
            "config": self.config.model_dump(mode="json"),
            "num_timesteps": int(self.num_timesteps),
            "seed": self.seed,
            "env_seeded": self._env_seeded,
        }
        atomic_write_text(path, json.dumps(payload, indent=2) + "\n")

    @classmethod
    def load(cls, path: str | os.PathLike, env=None) -> RuleBasedDriver:
        name = os.fspath(path)
        try:
            model_files.check_regular_file(name)
            if os.path.getsize(name) > model_files.MAX_HEADER_BYTES:
                raise ValueError(f"{os.path.getsize(name):,} bytes, more than a driver file holds")
            payload: Any = model_files.parse_json(Path(path).read_bytes(), what="the file")
        except (OSError, ValueError) as error:
            raise UserError(f"{name}: not a rule_based driver file: {error}") from None
        if not isinstance(payload, dict) or payload.get("format") != FILE_FORMAT:
            raise UserError(f'{name}: not a rule_based driver file (no "format": "{FILE_FORMAT}")')
        if payload.get("version") != FILE_VERSION:
            raise UserError(
                f"{name}: rule_based file version {payload.get('version')!r}, this code reads {FILE_VERSION}"
            )
        config = validate_model(RuleBasedConfig, payload.get("config", {}), source=name, prefix="config")
        try:
            agent = cls(env, config, payload["seed"])
            agent.num_timesteps = int(payload["num_timesteps"])
            agent._env_seeded = bool(payload["env_seeded"])
        except UserError:
            raise
        except (KeyError, TypeError, ValueError) as error:
            raise UserError(f"{name}: incomplete rule_based driver file: {error!r}") from None
        return agent
