"""The rule-based expert's figures on every ``pharos-street-v1`` preset (docs/environment.md).

``python -m tools.street_expert_laps [STREETS]`` (default 100) drives reset seeds 0 .. STREETS - 1 of
each preset and prints, per preset, the laps, violations (crossings), violations committed,
collisions, unfinished laps and the mean lap time.
"""

from __future__ import annotations

import statistics
import sys

import gymnasium as gym

import envs  # noqa: F401  (registers pharos-street-v1)
from baselines.rule_based import RuleBasedDriver
from envs.street.config_v1 import STREET_V1_PRESETS


def expert_lap(env, driver, seed: int) -> dict:
    """The last info of one lap the expert drives from reset seed ``seed``."""
    env.reset(seed=seed)
    while True:
        _, _, terminated, truncated, info = env.step(driver.action_for(env))
        if terminated or truncated:
            return info


def preset_figures(preset: str, streets: int) -> dict:
    env = gym.make("pharos-street-v1", config={"road": {"preset": preset}})
    driver = RuleBasedDriver(env)
    laps = [expert_lap(env, driver, seed) for seed in range(streets)]
    env.close()
    return {
        "laps": len(laps),
        "violations": sum(i["violations"] for i in laps),
        "committed": sum(i["violations_committed"] for i in laps),
        "collisions": sum(i["crashed"] for i in laps),
        "unfinished": sum(i["position_ft"] < env.unwrapped.segment_length_ft for i in laps),
        "mean_lap_s": statistics.fmean(i["lap_time_s"] for i in laps),
    }


def main(argv: list[str] | None = None) -> None:
    args = sys.argv[1:] if argv is None else argv
    streets = int(args[0]) if args else 100
    print("preset                   laps  violations  committed  collisions  unfinished  mean lap (s)")
    for preset in STREET_V1_PRESETS:
        f = preset_figures(preset, streets)
        print(
            f"{preset:<24}{f['laps']:5d}{f['violations']:12d}{f['committed']:11d}{f['collisions']:12d}"
            f"{f['unfinished']:12d}{f['mean_lap_s']:14.1f}"
        )


if __name__ == "__main__":
    main()
