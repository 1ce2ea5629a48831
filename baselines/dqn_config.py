"""The ``agent`` section of a DQN experiment: SB3's own ``DQN`` keyword names, typed and checked.

Every value is validated here (unknown key, wrong type, out of range -> ``ConfigError`` naming
``agent.<key>``), so nothing reaches SB3 that it would reject with a traceback. Defaults start from
highway-env's published DQN settings for highway-fast-v0 (highway-env README / scripts:
``DQN('MlpPolicy', env, policy_kwargs=dict(net_arch=[256, 256]), learning_rate=5e-4,
buffer_size=15000, learning_starts=200, batch_size=32, gamma=0.8, train_freq=1, gradient_steps=1,
target_update_interval=50)``); where they differ, the reason is given.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import Field, field_validator, model_validator

from icarus_common.errors import Integer, Real, StrictModel

ACTIVATIONS = ("relu", "tanh", "elu", "leaky_relu")
"""``policy_kwargs.activation_fn`` names -> torch.nn classes (see :func:`PolicyKwargs.to_sb3`)."""


#: Upper bounds with a reason, so no value can overflow or exhaust memory (1e308 or a 30-digit integer
#: was accepted and failed inside SB3 or torch):
MAX_LEARNING_RATE = 1.0
"""Adam steps beyond 1 diverge for any of these networks (rl-zoo3 searches 1e-5..1)."""
MAX_STEPS = 10**9
"""Any step count: a billion steps is weeks of training at the ~410 env steps/s measured here."""
MAX_BUFFER_SIZE = 10_000_000
"""Replay transitions: SB3 allocates the buffer up front; 1e7 transitions of a 21-percept float32
observation are ~1.7 GB."""
MAX_LAYER_SIZE = 4096
"""Width of one hidden layer: 4096 x 4096 weights (16.8 M) is far beyond what 2-21 percepts need."""
MAX_GRAD_NORM = 1e6
"""Gradient clipping norm: above 1e6 it clips nothing a float32 gradient can hold usefully."""
MAX_THREADS = 1024


class PolicyKwargs(StrictModel):
    """The part of SB3's ``policy_kwargs`` an experiment file may set.

    The features extractor is not settable: it is always :class:`baselines.observation_scaling.BoxScaling`
    (observation scaling inside the policy, docs/baselines.md).
    """

    net_arch: list[Annotated[Integer, Field(ge=1, le=MAX_LAYER_SIZE)]] = Field(
        [256, 256],
        min_length=1,
        max_length=16,
        description="hidden layer sizes of the Q-network (highway-env's published [256, 256])",
    )
    activation_fn: Literal[ACTIVATIONS] = Field(
        "relu", description="hidden-layer activation (SB3's DQNPolicy default, nn.ReLU)"
    )

    @field_validator("net_arch")
    @classmethod
    def _positive_layers(cls, value: list[int]) -> list[int]:
        if any(size < 1 for size in value):
            raise ValueError(f"every layer size must be at least 1, got {value}")
        return value

    def to_sb3(self) -> dict[str, Any]:
        from torch import nn

        from baselines.observation_scaling import BoxScaling

        activation = {"relu": nn.ReLU, "tanh": nn.Tanh, "elu": nn.ELU, "leaky_relu": nn.LeakyReLU}
        return {
            "net_arch": list(self.net_arch),
            "activation_fn": activation[self.activation_fn],
            "features_extractor_class": BoxScaling,
        }


class DqnConfig(StrictModel):
    """SB3 ``DQN`` keywords (same names, same meaning); see the module docstring for the sources."""

    learning_rate: Real = Field(
        5e-4, gt=0, le=MAX_LEARNING_RATE, description="Adam step size (highway-env's published 5e-4)"
    )
    buffer_size: Integer = Field(
        15_000, gt=0, le=MAX_BUFFER_SIZE, description="replay buffer transitions (highway-env's 15000; ~135 laps)"
    )
    learning_starts: Integer = Field(
        200, ge=0, le=MAX_STEPS, description="random steps before the first update (highway-env's 200)"
    )
    batch_size: Integer = Field(
        32, gt=0, le=MAX_BUFFER_SIZE, description="transitions per gradient step (highway-env's 32; SB3's default)"
    )
    tau: Real = Field(
        1.0, gt=0, le=1, description="target-network soft-update coefficient (SB3's default 1.0: hard copy)"
    )
    gamma: Real = Field(
        0.99,
        ge=0,
        le=1,
        description=(
            "discount; chosen here because a lap is ~110 decisions: 0.99 looks ~100 steps ahead "
            "(highway-env's 0.8 only ~5, too short to value reaching the limit or a lane change)"
        ),
    )
    train_freq: int | tuple[int, str] = Field(
        1, description="update every N steps, or [N, 'step'|'episode'] (highway-env's 1)"
    )
    gradient_steps: Integer = Field(
        1, ge=-1, le=MAX_STEPS, description="gradient steps per update, -1 = as many as env steps (highway-env's 1)"
    )
    n_steps: Integer = Field(1, ge=1, le=1000, description="n-step returns (SB3's default 1: plain one-step DQN)")
    target_update_interval: Integer = Field(
        50, ge=1, le=MAX_STEPS, description="env steps between target-network updates (highway-env's 50)"
    )
    exploration_fraction: Real = Field(
        0.3,
        gt=0,
        le=1,
        description=(
            "fraction of the budget over which epsilon decays (chosen here: SB3's 0.1 of a "
            "20k-step budget is ~10 laps, too few random laps to find the limit; 0.3, measured in docs/baselines.md)"
        ),
    )
    exploration_initial_eps: Real = Field(1.0, ge=0, le=1, description="epsilon at the start (SB3's default 1.0)")
    exploration_final_eps: Real = Field(0.05, ge=0, le=1, description="epsilon after the decay (SB3's default 0.05)")
    max_grad_norm: Real = Field(10.0, gt=0, le=MAX_GRAD_NORM, description="gradient clipping norm (SB3's default 10)")
    policy_kwargs: PolicyKwargs = Field(
        default_factory=PolicyKwargs, description="Q-network shape (SB3's policy_kwargs)"
    )
    torch_num_threads: Integer | None = Field(
        1,
        ge=1,
        le=MAX_THREADS,
        description=(
            "torch.set_num_threads for this process (not an SB3 keyword; rl-zoo3's --num-threads). "
            "Chosen here: one thread is fastest for these small MLPs; on the busy 2-core machine "
            "torch's default (2 threads) measured ~20 env steps/s against ~410 with 1. None: torch's default"
        ),
    )

    @field_validator("gradient_steps")
    @classmethod
    def _not_zero(cls, value: int) -> int:
        if value == 0:
            raise ValueError("must be at least 1, or -1 (as many as env steps); 0 would never train")
        return value

    @field_validator("train_freq", mode="plain")
    @classmethod
    def _train_frequency(cls, value):
        """SB3's forms: an int N (every N steps) or a pair [N, "step" | "episode"]."""
        if isinstance(value, (list, tuple)) and len(value) == 2 and value[1] in ("step", "episode"):
            count, unit = value
        elif not isinstance(value, (list, tuple)):
            count, unit = value, None
        else:
            raise ValueError(f"must be an integer N or a pair [N, 'step' | 'episode'], got {value!r}")
        if isinstance(count, bool) or not isinstance(count, int) or not 1 <= count <= MAX_STEPS:
            raise ValueError(f"the update frequency must be an integer in [1, {MAX_STEPS}], got {count!r}")
        return count if unit is None else (count, unit)

    @model_validator(mode="after")
    def _eps_decreases(self) -> DqnConfig:
        if self.exploration_final_eps > self.exploration_initial_eps:
            raise ValueError(
                f"exploration_final_eps ({self.exploration_final_eps}) is above "
                f"exploration_initial_eps ({self.exploration_initial_eps})"
            )
        return self

    def sb3_kwargs(self) -> dict[str, Any]:
        """The keyword arguments for ``stable_baselines3.DQN`` (besides policy, env and seed)."""
        data = self.model_dump(exclude={"torch_num_threads"})
        data["policy_kwargs"] = self.policy_kwargs.to_sb3()
        if isinstance(self.train_freq, tuple):
            data["train_freq"] = tuple(self.train_freq)
        return data
