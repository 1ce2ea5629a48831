"""Each module's own reward, computed from what the env reports in ``info`` (Mahadevan & Connell).

A module reward is a weighted sum over the env's unweighted delayed terms ``info["rewards"]``
(``progress`` ft, ``speed_limit`` s, ``collision`` 0/1; on pharos-street-v0 also ``violation`` and
``bend_speed``, which add nothing where the env does not report them), the env's immediate filter penalties per
channel ``info["filter_penalties"]`` (already weighted by the env: ``-1`` by default when that
channel's part of the command was filtered), plus a constant per step::

    r = progress * info["rewards"]["progress"] + speed_limit * info["rewards"]["speed_limit"]
      + collision * info["rewards"]["collision"]
      + longitudinal_filter * info["filter_penalties"]["longitudinal"]
      + lateral_filter * info["filter_penalties"]["lateral"] + constant
      [+ violation * info["rewards"]["violation"] + bend_speed * info["rewards"]["bend_speed"]]
      [+ violation_committed * info["rewards"]["violation_committed"]]   (pharos-street-v1)

Defaults are the env's own step reward (``docs/environment.md``: progress 0.01 per ft, -2 per second
above the limit, -10 for a collision, each filter penalty as charged), so a module with the default
reward learns from the task's reward. ``configs/multilane_subsumption.yaml`` gives the
acceleration module the longitudinal terms and the lane-change module the lateral ones.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from pydantic import Field

from envs.env_config import MAX_REWARD_WEIGHT, PharosConfig
from envs.street.config import StreetConfig
from envs.street.config_v1 import StreetV1Config
from icarus_common.errors import StrictModel

#: the env's default config, whose reward weights the module defaults are (not copies of them)
_ENV_DEFAULTS = PharosConfig()
_STREET_DEFAULTS = StreetConfig()
_STREET_V1_DEFAULTS = StreetV1Config()

#: weight field -> (info key, key inside it)
SOURCES: dict[str, tuple[str, str]] = {
    "progress": ("rewards", "progress"),
    "speed_limit": ("rewards", "speed_limit"),
    "collision": ("rewards", "collision"),
    "longitudinal_filter": ("filter_penalties", "longitudinal"),
    "lateral_filter": ("filter_penalties", "lateral"),
    "violation": ("rewards", "violation"),
    "bend_speed": ("rewards", "bend_speed"),
    "violation_committed": ("rewards", "violation_committed"),
}

#: terms only an env with traffic rules reports (pharos-street-v0): absent elsewhere, they add nothing
OPTIONAL_TERMS = frozenset({"violation", "bend_speed", "violation_committed"})


class ModuleRewardConfig(StrictModel):
    """Weights of one module's reward; defaults reproduce the env's default step reward. Each weight at
    most MAX_REWARD_WEIGHT in magnitude, as the env's own weights."""

    progress: float = Field(
        _ENV_DEFAULTS.progress_reward,
        ge=-MAX_REWARD_WEIGHT,
        le=MAX_REWARD_WEIGHT,
        description="per ft advanced (env default progress_reward 0.01)",
    )
    speed_limit: float = Field(
        _ENV_DEFAULTS.speed_limit_reward,
        ge=-MAX_REWARD_WEIGHT,
        le=MAX_REWARD_WEIGHT,
        description="per s above the limit (env default speed_limit_reward -2)",
    )
    collision: float = Field(
        _ENV_DEFAULTS.collision_reward,
        ge=-MAX_REWARD_WEIGHT,
        le=MAX_REWARD_WEIGHT,
        description="per collision (env default collision_reward -10)",
    )
    longitudinal_filter: float = Field(
        1.0,
        ge=-MAX_REWARD_WEIGHT,
        le=MAX_REWARD_WEIGHT,
        description="times the env's longitudinal filter penalty (1: as charged)",
    )
    lateral_filter: float = Field(
        1.0,
        ge=-MAX_REWARD_WEIGHT,
        le=MAX_REWARD_WEIGHT,
        description="times the env's lateral filter penalty (1: as charged)",
    )
    constant: float = Field(
        0.0, ge=-MAX_REWARD_WEIGHT, le=MAX_REWARD_WEIGHT, description="added every step the module learns from"
    )
    violation: float = Field(
        _STREET_DEFAULTS.violation_reward,
        ge=-MAX_REWARD_WEIGHT,
        le=MAX_REWARD_WEIGHT,
        description="per traffic-rule violation (pharos-street-v0's violation_reward -5; nothing on the highway tasks)",
    )
    bend_speed: float = Field(
        _STREET_DEFAULTS.bend_speed_reward,
        ge=-MAX_REWARD_WEIGHT,
        le=MAX_REWARD_WEIGHT,
        description="per s in a bend too fast (pharos-street-v0's bend_speed_reward -2; nothing on the highway tasks)",
    )
    violation_committed: float = Field(
        _STREET_V1_DEFAULTS.violation_committed_reward,
        ge=-MAX_REWARD_WEIGHT,
        le=MAX_REWARD_WEIGHT,
        description="per violation on the decision it became unavoidable (pharos-street-v1's "
        "violation_committed_reward -5; nothing where the env does not report it). On v1, whose "
        "violation_reward is 0, give violation: 0 so a crossing is not charged twice",
    )


class ModuleReward:
    """``reward(info) -> float`` for one module (see the module docstring)."""

    def __init__(self, config: ModuleRewardConfig | None = None) -> None:
        self.config = config or ModuleRewardConfig()
        self.terms = [
            (SOURCES[name], float(w), name in OPTIONAL_TERMS)
            for name, w in self.config.model_dump().items()
            if name in SOURCES and w != 0.0
        ]
        self.constant = float(self.config.constant)

    def __call__(self, info: Mapping[str, Any]) -> float:
        total = self.constant
        for (group, key), weight, optional in self.terms:
            try:
                value = info[group][key]
            except (KeyError, TypeError):
                if optional:
                    continue
                raise ValueError(
                    f"info[{group!r}][{key!r}] is missing: the module reward needs it "
                    "(a Pharos/R env reports it on every step, docs/CONTRACTS.md)"
                ) from None
            total += weight * float(value)
        return total
