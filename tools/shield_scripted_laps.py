"""What the safety shield prevents for a driver that always asks for +20 ft/s^2 (docs/subsumption.md,
"Safety shield"): laps, violations, collisions and refusals on pharos-street-v0's intersections preset.

    python -m tools.shield_scripted_laps
"""

from __future__ import annotations

import gymnasium as gym

import envs  # noqa: F401  (registers the ids)
from envs.command_filter import SHIELD_REASONS

LAPS = 8
FULL_THROTTLE = 6  # the index of +20 ft/s^2 in Discrete(7)
FILTERS = ({"shield": False}, {"shield": True}, {"shield": True, "shield_leader_braking_ftps2": 19.7})


def scripted_laps(filter_section: dict) -> dict[str, float]:
    env = gym.make("pharos-street-v0", config={"road": {"preset": "intersections"}, "filter": filter_section})
    totals = {"violations": 0.0, "collisions": 0, "refusals": 0}
    for seed in range(LAPS):
        env.reset(seed=seed)
        done = False
        while not done:
            _, _, terminated, truncated, info = env.step(FULL_THROTTLE)
            totals["refusals"] += sum(reason in SHIELD_REASONS for reason in info["filtered"])
            totals["collisions"] += int(info["crashed"])
            totals["violations"] += info["rewards"].get("violation", 0.0)
            done = terminated or truncated
    return totals


def main() -> None:
    for filter_section in FILTERS:
        print(f"filter {filter_section}: {LAPS} laps, {scripted_laps(filter_section)}")


if __name__ == "__main__":
    main()
