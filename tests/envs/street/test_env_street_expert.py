"""The rule-based expert drives every street preset with zero violations and no collisions."""

from __future__ import annotations

import gymnasium as gym
import pytest

import envs  # noqa: F401
from baselines.rule_based import RuleBasedDriver
from envs.street.config import STREET_PRESETS


def expert_lap(env, driver, seed: int) -> tuple[dict, list[float]]:
    env.reset(seed=seed)
    speeds = []
    while True:
        _, _, terminated, truncated, info = env.step(driver.action_for(env))
        speeds.append(info["speed_ftps"])
        if terminated or truncated:
            return info, speeds


def check_laps(preset: str, seeds) -> None:
    env = gym.make("pharos-street-v0", config={"road": {"preset": preset}})
    driver = RuleBasedDriver(env)
    for seed in seeds:
        info, speeds = expert_lap(env, driver, seed)
        assert info["violations"] == 0 and not info["crashed"], (preset, seed, info["violation_events"])
        assert info["position_ft"] >= 3500, (preset, seed, info["lap_time_s"])  # finished, not stuck
        assert max(speeds) <= 44.0 + 1e-6


@pytest.mark.parametrize("preset", list(STREET_PRESETS))
def test_expert_drives_each_preset_cleanly(preset):
    check_laps(preset, seeds=(0, 1))


@pytest.mark.slow
@pytest.mark.parametrize("preset", list(STREET_PRESETS))
def test_expert_drives_each_preset_cleanly_on_many_streets(preset):
    check_laps(preset, seeds=range(2, 22))


def test_expert_stops_at_a_stop_sign_and_waits_at_red():
    env = gym.make(
        "pharos-street-v0",
        config={
            "road": {
                "segments": [
                    {"type": "straight", "length_ft": 300},
                    {"type": "stop_sign"},
                    {"type": "straight", "length_ft": 600},
                    {"type": "signal", "green_s": 10, "yellow_s": 4, "red_s": 40, "offset_s": 0},
                ]
            },
            "traffic": None,
            "zombies": {"count": 0},
        },
    )
    driver = RuleBasedDriver(env)
    env.reset(seed=0)
    stops = []
    while True:
        _, _, terminated, truncated, info = env.step(driver.action_for(env))
        if info["speed_ftps"] == 0.0 and info["position_ft"] > 10:
            stops.append((round(info["position_ft"]), info["lap_time_s"]))
        if terminated or truncated:
            break
    assert info["violations"] == 0
    stop_sign = [t for x, t in stops if 300 - 30 - 8.2 <= x < 300 - 8.2]
    red = [t for x, t in stops if 940 - 30 <= x + 8.2 <= 940]  # the light's line: 300 + 40 + 600 ft
    assert stop_sign and red  # stopped in the stop sign's zone, and waited at the light (red from 14 s)
    assert max(red) >= 53.0  # until the green at 54 s
