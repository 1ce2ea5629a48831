"""``IcarusConfig``: the hyperparameters of :class:`icarus.agent.Icarus`, validated once.

This model is the constructor's contract: ``Icarus(env, alpha=...)`` and the ``agent`` section of
an experiment file are both checked here, with one set of bounds, and each default below is the
only place that value is written (with where it comes from). Whichever door a value
comes in by, a bad one is a :class:`~icarus_common.errors.ConfigError` (a ``ValueError``) in one
wording: ``alpha must be in (0, 1], got 1.5`` from a keyword, ``exp.yaml: agent.alpha must be in
(0, 1], got 1.5`` from a file (:func:`icarus_common.errors.validate_model`).

Example (YAML)::

    agent:
      alpha: 0.5
      planning: prioritized_sweeping
      planning_limit: 10
      bias_from_past_experience: true
      discretizer:
        speed: {low: 0, high: 88, bins: 22}      # 22 equal bins of 4 ft/s
        gap_ahead: [0, 25, 50, 100, 200, 400]    # explicit edges, 5 bins
"""

from __future__ import annotations

import itertools
import math
import numbers
from typing import Annotated, Any, Literal

from pydantic import BaseModel, Discriminator, Field, Tag, field_validator, model_validator

from icarus.world_model import MODEL_KINDS
from icarus_common.errors import Integer, Real, StrictModel, validate_model

MAX_INITIAL_Q = 1e9
"""Largest initial Q-value magnitude: a return of rewards bounded by the envs' 1e6 a step (their largest
reward weight) reaches 1e9 only for gamma = 0.999, so no start needs more, and sums stay far from overflow."""

PLANNING_METHODS = ("prioritized_sweeping", "dyna", "none")
UNTRIED_ACTIONS = ("value", "avoid")
LEARNING_RATE_SCHEDULES = ("constant", "one_over_n")

MAX_PLANNING_LIMIT = 100_000
"""Most planning updates per real step: 100,000 sweeps at ~3 us each (benchmarks/planning_speed.py) is
0.3 s a step; a 30-digit limit made dyna plan forever."""

MAX_DELTA = 1e6
"""Largest queueing threshold: no prediction difference exceeds the largest env reward weight (1e6)."""

MAX_PERCEPT = 1e12
"""Largest magnitude of a uniform bin's end: percepts are feet, ft/s and seconds (1e12 ft is 7 AU);
with ends of 1e308, high - low overflowed to infinity."""


#: re-exported: the one pair of number types every config model uses (icarus_common.errors)
__all__ = ["BinSpecField", "IcarusConfig", "Integer", "Real", "UniformBins", "check_arguments", "check_seed"]


class UniformBins(StrictModel):
    """``{low, high, bins}``: ``bins`` equal-width bins between ``low`` and ``high``."""

    low: Real = Field(ge=-MAX_PERCEPT, le=MAX_PERCEPT)
    high: Real = Field(ge=-MAX_PERCEPT, le=MAX_PERCEPT)
    bins: Integer = Field(ge=1, le=100_000)

    @model_validator(mode="after")
    def _low_below_high(self) -> UniformBins:
        if not self.low < self.high:
            raise ValueError(f"low must be below high, got low={self.low}, high={self.high}")
        return self


def _bin_spec_kind(value: Any) -> str:
    return "uniform" if isinstance(value, dict | UniformBins) else "edges"


#: One percept's bins: a list of edges, or ``{low, high, bins}``. The tag picks the branch by
#: type, so an error names the branch meant (``discretizer.speed.uniform.bins``), not both.
BinSpecField = Annotated[
    Annotated[list[float], Tag("edges")] | Annotated[UniformBins, Tag("uniform")],
    Discriminator(_bin_spec_kind),
]


class IcarusConfig(StrictModel):
    """Hyperparameters of :class:`icarus.agent.Icarus` (every field is a constructor keyword)."""

    alpha: Real = Field(
        0.1,
        gt=0.0,
        le=1.0,
        description="learning rate of every Q update. 0.1: Sutton & Barto (2018), Example 8.1 (Dyna maze); "
        "the paper gives no value",
    )
    gamma: Real = Field(
        0.95,
        ge=0.0,
        le=1.0,
        description="discount factor. 0.95: Sutton & Barto (2018), Example 8.1; the paper gives no value",
    )
    epsilon: Real = Field(
        0.1,
        ge=0.0,
        le=1.0,
        description="probability of a uniformly random action. 0.1: the paper, section 3 "
        "(the 'best' move only 90% of the time)",
    )
    planning: Literal[PLANNING_METHODS] = Field(
        "prioritized_sweeping",
        description="prioritized_sweeping (the paper's Figure 1, after Moore & Atkeson 1993 and Peng & "
        "Williams 1993), dyna (Sutton's Dyna-Q: uniformly sampled remembered pairs) or none (one-step Q-learning)",
    )
    planning_limit: Integer = Field(
        10,
        ge=0,
        le=MAX_PLANNING_LIMIT,
        description="most updates after each real step ('limit' in Figure 1 step 3.7; for dyna exactly this "
        "many). 10: chosen here, the paper gives no value; 10 sweeps cost ~3 us each "
        "(benchmarks/planning_speed.py)",
    )
    delta: Real = Field(
        1e-4,
        ge=0.0,
        le=MAX_DELTA,
        description="queueing threshold of Figure 1 step 3.6: a pair is queued when its prediction difference "
        "exceeds it. 1e-4: chosen here (Moore & Atkeson ask for 'a small threshold'), well below the reward "
        "scale of Pharos/R (order 1) while skipping float noise",
    )
    model: Literal[MODEL_KINDS] = Field(
        "deterministic",
        description="world model: deterministic (last outcome of each pair, the paper's section 1.3) or counts "
        "(transition counts and mean rewards, expected backups, for stochastic traffic)",
    )
    bias_from_past_experience: bool = Field(
        False,
        description="section 4: in a state where no action was ever tried, take the best action of the previous "
        "state. False: the paper's Figure 4 runs are without it",
    )
    initial_q: Real = Field(
        0.0,
        ge=-MAX_INITIAL_Q,
        le=MAX_INITIAL_Q,
        description="the value every Q(x, a) starts at, so also V(x) of a state never tried. 0: the paper's "
        "Figure 1, step 1 (the paper never uses another); above the returns it is optimistic (Sutton & Barto "
        "2018, section 2.6)",
    )
    untried_actions: Literal[UNTRIED_ACTIONS] = Field(
        "value",
        description="how the greedy choice treats actions never tried in the real environment in the state whose "
        "values it compares: value (their Q as it is, initial_q unless planning changed it; the paper's) or avoid "
        "(when the best value is shared by tried and never-tried actions, only the tried ones are candidates; "
        "exploration still draws from all). value: the paper's Figure 1; avoid: chosen here",
    )
    pessimism: Real = Field(
        0.0,
        ge=0.0,
        le=MAX_INITIAL_Q,
        description="the greedy choice maximises Q(x, a) - pessimism / sqrt(n), n the real tries of (x, a) (at "
        "least 1), so a command tried once must beat a well-tried one by more than the penalty (a lower "
        "confidence bound, as pessimistic offline RL does: Jin, Yang & Wang 2021); planning's targets keep max Q. "
        "0: the paper's plain argmax; chosen here",
    )
    learning_rate_schedule: Literal[LEARNING_RATE_SCHEDULES] = Field(
        "constant",
        description="constant (alpha for every update; the paper's Figure 1) or one_over_n (max(alpha, 1/n) for "
        "every update of a pair tried n times in the real env: with one update per try Q is the mean of the "
        "targets, Sutton & Barto 2018, section 2.4; alpha is the floor, so values still follow a changing world; "
        "a tiny alpha gives exactly 1/n; chosen here). With the counts model the target is already a mean",
    )
    discretizer: dict[str, BinSpecField] | None = Field(
        None,
        description="Box observations: percept name -> bin edges [e0, e1, ...] or {low, high, bins}; unlisted "
        "percepts are ignored (icarus.interface)",
    )

    @field_validator("discretizer")
    @classmethod
    def _edges_increasing(cls, value: dict[str, Any] | None) -> dict[str, Any] | None:
        if value is None:
            return value
        if not value:
            raise ValueError("list at least one percept, or leave the discretizer out")
        for name, spec in value.items():
            if isinstance(spec, list):
                if len(spec) < 2:
                    raise ValueError(f"percept {name!r}: need at least 2 bin edges, got {spec}")
                if any(b <= a for a, b in itertools.pairwise(spec)):
                    raise ValueError(f"percept {name!r}: bin edges must be strictly increasing, got {spec}")
                if not all(math.isfinite(e) for e in spec):
                    raise ValueError(f"percept {name!r}: bin edges must be finite, got {spec}")
        return value

    def agent_kwargs(self) -> dict[str, Any]:
        """Keyword arguments for ``Icarus(env, **kwargs)`` (bin specs as plain lists and dicts)."""
        return self.model_dump()


#: every default, for the constructor's signature (``alpha: float = DEFAULTS.alpha``)
DEFAULTS = IcarusConfig()


def check_arguments(model_cls: type[BaseModel], kwargs: dict[str, Any]) -> BaseModel:
    """``model_cls(**kwargs)``, or the first problem as a :class:`~icarus_common.errors.ConfigError`
    (a ``ValueError``) in the one wording of config errors: ``alpha must be in (0, 1], got 1.5``."""
    return validate_model(model_cls, kwargs)


def check_seed(seed: Any) -> int | None:
    """The seed as an int (None stays None: fresh entropy); ``ValueError`` saying what is allowed."""
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0):
        raise ValueError(f"seed must be None or an integer >= 0, got {seed!r}")
    return None if seed is None else int(seed)
