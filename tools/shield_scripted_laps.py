"""What the safety shield prevents for a driver that always asks for +20 ft/s^2 (docs/subsumption.md,
"Safety shield"): laps completed, violations (of them at stop signs), collisions (of them with cross
vehicles) and refusals on
pharos-street-v0's intersections preset and pharos-street-v1's intersections and
intersection_no_traffic presets, seeds 0-7.

    python -m tools.shield_scripted_laps
"""

from __future__ import annotations

import gymnasium as gym

import envs  # noqa: F401  (registers the ids)
from envs.command_filter import SHIELD_REASONS

LAPS = 8
FULL_THROTTLE = 6  # the index of +20 ft/s^2 in Discrete(7)
TASKS = (
    ("pharos-street-v0", "intersections"),
    ("pharos-street-v1", "intersections"),
    ("pharos-street-v1", "intersection_no_traffic"),
)
FILTERS = (
    {"shield": False},
    {"shield": True},
    {"shield": True, "shield_leader_braking_ftps2": 19.7},
    {"shield": True, "shield_stop_signs": True},
    {"shield": True, "shield_leader_braking_ftps2": 19.7, "shield_stop_signs": True},
)


def scripted_laps(env_id: str, preset: str, filter_section: dict) -> dict[str, float]:
    env = gym.make(env_id, config={"road": {"preset": preset}, "filter": filter_section})
    totals = {"laps": 0, "violations": 0.0, "stop_sign": 0, "collisions": 0, "cross": 0, "refusals": 0}
    for seed in range(LAPS):
        env.reset(seed=seed)
        done = False
        while not done:
            _, _, terminated, truncated, info = env.step(FULL_THROTTLE)
            totals["refusals"] += sum(reason in SHIELD_REASONS for reason in info["filtered"])
            totals["collisions"] += int(info["crashed"])
            totals["violations"] += info["rewards"].get("violation", 0.0)
            done = terminated or truncated
        totals["laps"] += int(env.unwrapped.lap_completed(info))
        totals["stop_sign"] += sum(event["kind"] == "stop_sign" for event in info["violation_events"])
        cross = getattr(env.unwrapped.road, "cross", None)  # v1's cross vehicles; a crash ends the lap at once
        totals["cross"] += int(cross is not None and any(v.crashed for v in cross.vehicles()))
    return totals


def main() -> None:
    for env_id, preset in TASKS:
        for filter_section in FILTERS:
            totals = scripted_laps(env_id, preset, filter_section)
            print(f"{env_id} {preset}, filter {filter_section}: {LAPS} laps, {totals}")


if __name__ == "__main__":
    main()
