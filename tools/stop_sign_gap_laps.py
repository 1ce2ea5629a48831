"""How dangerous is entering a stop sign's junction without the cross gap? A scripted driver on
pharos-street-v1 stops at every stop sign, then either goes at +20 ft/s^2 at once (``--rule
ignore``) or only when ``cross_gap_enough`` says 2 (``--rule enough``); per junction entry, the
value of ``cross_gap_enough`` when it went and whether a collision followed before the robot's rear
left the junction (``stopped_at_sign`` 3 or 4). Elsewhere it holds the limit, stops for yellow and
red it can stop for and brakes behind a leader closer than 60 ft, with ``filter.shield`` against
rear-ends (``shield_stop_signs`` off: entering is the driver's own choice here).

    python -m tools.stop_sign_gap_laps --rule ignore --laps 60
"""

from __future__ import annotations

import argparse

import gymnasium as gym

import envs  # noqa: F401  (registers the ids)
from envs.commands import ACCELERATIONS_FTPS2

PERCEPTS = [
    "speed",
    "gap_ahead",
    "closing_speed",
    "distance_to_stop_line",
    "stop_line_kind",
    "light_state",
    "stopping_margin_ft",
    "cross_gap_enough",
    "stopped_at_sign",
]
FIRST_SEED = 1000
"""Reset seeds of the scripted laps."""


def command(p: dict, rule: str) -> float:
    """The scripted driver's acceleration (ft/s^2) for percepts ``p``."""
    if p["stop_line_kind"] == 2 and p["stopped_at_sign"] == 1 and p["distance_to_stop_line"] < 150:
        v, d = p["speed"], p["distance_to_stop_line"]
        need = v * v / (2 * max(d - 5, 0.1))  # braking that stops 5 ft before the line
        return -20.0 if need > 12 else -10.0 if need > 6 else -5.0 if v > 2 else 5.0 if d > 12 else -5.0
    if p["stopped_at_sign"] == 2:
        return 20.0 if rule == "ignore" or p["cross_gap_enough"] == 2 else -5.0
    if p["light_state"] in (2, 3) and p["stopping_margin_ft"] >= 0 and p["distance_to_stop_line"] < 150:
        return -20.0 if p["stopping_margin_ft"] < 20 else 0.0
    if p["gap_ahead"] < 60 and p["closing_speed"] > 0:
        return -10.0
    return 0.0 if p["speed"] >= 42 else 20.0


def measure(rule: str, laps: int) -> dict[int, list[int]]:
    """{cross_gap_enough when it entered: [entries, collisions before its rear left the junction]}."""
    env = gym.make(
        "pharos-street-v1",
        config={
            "road": {"preset": "intersections"},
            "percepts": PERCEPTS,
            "filter": {"shield": True, "shield_leader_braking_ftps2": 19.7},
        },
    )
    counts = {1: [0, 0], 2: [0, 0]}
    for lap in range(laps):
        observation, _ = env.reset(seed=FIRST_SEED + lap)
        entered = None
        while True:
            p = dict(zip(PERCEPTS, observation.tolist()))
            gap = int(p["cross_gap_enough"])
            observation, _, terminated, truncated, _ = env.step(ACCELERATIONS_FTPS2.index(command(p, rule)))
            after = dict(zip(PERCEPTS, observation.tolist()))
            if p["stopped_at_sign"] == 2 and after["stopped_at_sign"] in (3, 4):
                entered = gap
                counts[gap][0] += 1
            if entered is not None and terminated and env.unwrapped.vehicle.crashed:
                counts[entered][1] += 1
            if after["stopped_at_sign"] not in (3, 4):
                entered = None
            if terminated or truncated:
                break
    return counts


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rule", choices=("ignore", "enough"), default="ignore")
    parser.add_argument("--laps", type=int, default=60)
    args = parser.parse_args()
    counts = measure(args.rule, args.laps)
    print(f"rule {args.rule}, {args.laps} laps (reset seeds {FIRST_SEED}..):")
    for gap, (entries, collisions) in counts.items():
        print(f"  entered with cross_gap_enough = {gap}: {entries} entries, {collisions} collisions in the junction")


if __name__ == "__main__":
    main()
