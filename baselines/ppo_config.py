"""The ``agent`` section of a PPO experiment: SB3's own ``PPO`` keyword names, typed and checked.

PPO is the second Stable-Baselines3 family of the comparison (issue 14): on-policy, where DQN is
off-policy, and it handles the Discrete action sets of every Pharos/R task. Defaults start from
highway-env's published PPO script for highway-fast-v0 (``scripts/sb3_highway_ppo.py``:
``PPO('MlpPolicy', env, policy_kwargs=dict(net_arch=[dict(pi=[256, 256], vf=[256, 256])]),
n_steps=batch_size * 12 // n_cpu, batch_size=64, n_epochs=10, learning_rate=5e-4, gamma=0.8)``
with ``n_cpu=6``, so ``n_steps=128``); where they differ, the reason is given. Every value is
validated here (unknown key, wrong type, out of range -> ``ConfigError`` naming ``agent.<key>``).
"""

from __future__ import annotations

from typing import Any

from pydantic import Field, model_validator

from baselines.dqn_config import MAX_BUFFER_SIZE, MAX_GRAD_NORM, MAX_LEARNING_RATE, MAX_THREADS, PolicyKwargs
from icarus_common.errors import Integer, Real, StrictModel


class PpoConfig(StrictModel):
    """SB3 ``PPO`` keywords (same names, same meaning); see the module docstring for the sources."""

    learning_rate: Real = Field(
        5e-4, gt=0, le=MAX_LEARNING_RATE, description="Adam step size (highway-env's published 5e-4)"
    )
    n_steps: Integer = Field(
        128,
        ge=2,
        le=MAX_BUFFER_SIZE,
        description="steps per rollout before each update (highway-env's 64 * 12 // 6 = 128, one env)",
    )
    batch_size: Integer = Field(
        64, ge=2, le=MAX_BUFFER_SIZE, description="minibatch size (highway-env's 64; SB3's default)"
    )
    n_epochs: Integer = Field(
        10, ge=1, le=1000, description="passes over each rollout (highway-env's 10; SB3's default)"
    )
    gamma: Real = Field(
        0.99,
        ge=0,
        le=1,
        description="discount; 0.99 as for DQN (baselines/dqn_config.py): a lap is ~110 decisions, "
        "highway-env's 0.8 looks only ~5 ahead",
    )
    gae_lambda: Real = Field(0.95, ge=0, le=1, description="GAE lambda (SB3's default 0.95)")
    clip_range: Real = Field(
        0.2, gt=0, le=1, description="policy clipping (SB3's default 0.2; a ratio clipped beyond 1 +- 1 clips nothing)"
    )
    ent_coef: Real = Field(
        0.0, ge=0, le=100, description="entropy bonus (SB3's default 0.0; at most 100: the policy loss is order 1)"
    )
    vf_coef: Real = Field(
        0.5, ge=0, le=100, description="value loss weight (SB3's default 0.5; at most 100, as ent_coef)"
    )
    max_grad_norm: Real = Field(0.5, gt=0, le=MAX_GRAD_NORM, description="gradient clipping norm (SB3's default 0.5)")
    policy_kwargs: PolicyKwargs = Field(
        default_factory=PolicyKwargs,
        description="network shape: net_arch [256, 256] gives pi and vf each [256, 256], highway-env's",
    )
    torch_num_threads: Integer | None = Field(
        1,
        ge=1,
        le=MAX_THREADS,
        description="torch.set_num_threads for this process, as DqnConfig's (one thread is fastest here)",
    )

    @model_validator(mode="after")
    def _batch_fits_rollout(self) -> PpoConfig:
        if self.batch_size > self.n_steps:
            raise ValueError(f"batch_size ({self.batch_size}) is larger than a rollout (n_steps {self.n_steps})")
        return self

    def sb3_kwargs(self) -> dict[str, Any]:
        """The keyword arguments for ``stable_baselines3.PPO`` (besides policy, env and seed)."""
        data = self.model_dump(exclude={"torch_num_threads"})
        data["policy_kwargs"] = self.policy_kwargs.to_sb3()
        return data
