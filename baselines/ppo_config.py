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

from baselines.dqn_config import PolicyKwargs, _Strict


class PpoConfig(_Strict):
    """SB3 ``PPO`` keywords (same names, same meaning); see the module docstring for the sources."""

    learning_rate: float = Field(5e-4, gt=0, description="Adam step size (highway-env's published 5e-4)")
    n_steps: int = Field(
        128, ge=2, description="steps per rollout before each update (highway-env's 64 * 12 // 6 = 128, one env)"
    )
    batch_size: int = Field(64, ge=2, description="minibatch size (highway-env's 64; SB3's default)")
    n_epochs: int = Field(10, ge=1, description="passes over each rollout (highway-env's 10; SB3's default)")
    gamma: float = Field(
        0.99,
        ge=0,
        le=1,
        description="discount; 0.99 as for DQN (baselines/dqn_config.py): a lap is ~110 decisions, "
        "highway-env's 0.8 looks only ~5 ahead",
    )
    gae_lambda: float = Field(0.95, ge=0, le=1, description="GAE lambda (SB3's default 0.95)")
    clip_range: float = Field(0.2, gt=0, description="policy clipping (SB3's default 0.2)")
    ent_coef: float = Field(0.0, ge=0, description="entropy bonus (SB3's default 0.0)")
    vf_coef: float = Field(0.5, ge=0, description="value loss weight (SB3's default 0.5)")
    max_grad_norm: float = Field(0.5, gt=0, description="gradient clipping norm (SB3's default 0.5)")
    policy_kwargs: PolicyKwargs = Field(
        default_factory=PolicyKwargs,
        description="network shape: net_arch [256, 256] gives pi and vf each [256, 256], highway-env's",
    )
    torch_num_threads: int | None = Field(
        1, ge=1, description="torch.set_num_threads for this process, as DqnConfig's (one thread is fastest here)"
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
