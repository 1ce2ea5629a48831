"""Delayed reward terms (paper section 2): computed after the simulation step, unweighted.

- ``progress``: feet advanced along the segment during the step (>= 0);
- ``speed_limit``: seconds of the step spent above the speed limit (0 .. decision interval);
- ``collision``: 1.0 if the robot has crashed, else 0.0;
- ``time``: seconds of the step (the decision interval), present only when ``time_reward`` is not 0
  (the v1 tasks; v0's info and arithmetic are unchanged).

The step reward is ``immediate_penalty + progress_reward x progress + speed_limit_reward x
speed_limit + collision_reward x collision [+ time_reward x time]``, the weights from the env's settings.
"""

from __future__ import annotations

from collections.abc import Mapping

from envs.env_config import PharosConfig

REWARD_TERMS = ("progress", "speed_limit", "collision")


def delayed_reward_terms(progress_ft: float, time_above_limit_s: float, crashed: bool) -> dict[str, float]:
    return {
        "progress": float(progress_ft),
        "speed_limit": float(time_above_limit_s),
        "collision": 1.0 if crashed else 0.0,
    }


def weighted_delayed_reward(terms: Mapping[str, float], settings: PharosConfig) -> float:
    # sum() of the three products in REWARD_TERMS order: exactly the arithmetic the v0 results were
    # made with (sum() of floats is not plain left-to-right addition on every Python version).
    total = float(
        sum(
            (
                settings.progress_reward * terms["progress"],
                settings.speed_limit_reward * terms["speed_limit"],
                settings.collision_reward * terms["collision"],
            )
        )
    )
    if "time" in terms:  # added after v0's sum, so v0's arithmetic is untouched
        total += settings.time_reward * terms["time"]
    return total
