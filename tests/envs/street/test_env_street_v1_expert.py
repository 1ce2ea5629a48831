"""The rule-based expert drives every pharos-street-v1 preset with no violation and no collision; the
same check catches an expert that runs reds or pulls out in front of a cross car."""

from __future__ import annotations

import gymnasium as gym
import pytest

import envs  # noqa: F401
from baselines.rule_based import RuleBasedDriver
from baselines.street_expert import StreetRules
from envs.street.config_v1 import STREET_V1_PRESETS
from envs.units import FT_PER_M
from tools.street_expert_laps import expert_lap


def check_laps(env, driver, seeds) -> None:
    for seed in seeds:
        info = expert_lap(env, driver, seed)
        assert info["violations"] == 0 and info["violations_committed"] == 0, (seed, info["violation_events"])
        assert not info["crashed"], (seed, info["position_ft"], info["lap_time_s"])
        assert info["position_ft"] >= env.unwrapped.segment_length_ft, (seed, info["lap_time_s"])  # not stuck


def preset_env(preset: str):
    return gym.make("pharos-street-v1", config={"road": {"preset": preset}})


@pytest.mark.parametrize("preset", list(STREET_V1_PRESETS))
def test_expert_drives_each_v1_preset_cleanly(preset):
    env = preset_env(preset)
    check_laps(env, RuleBasedDriver(env), seeds=(0, 1, 2))


@pytest.mark.slow
@pytest.mark.parametrize("preset", list(STREET_V1_PRESETS))
def test_expert_drives_each_v1_preset_cleanly_on_100_streets(preset):
    env = preset_env(preset)
    check_laps(env, RuleBasedDriver(env), seeds=range(100))


class PullsOut(StreetRules):
    """Broken: goes as soon as it has stopped at a stop sign, whatever the cross gap."""

    @staticmethod
    def gap_enough(env, line, front_ft, speed_ftps) -> bool:
        return True


class RunsReds(StreetRules):
    """Broken: ignores traffic lights."""

    def stop_acceleration(self, env, model):
        robot = env.vehicle
        line = env.street.next_stop_line((float(robot.position[0]) + robot.LENGTH / 2) * FT_PER_M)
        if line is not None and line.kind == "signal":
            return None
        return super().stop_acceleration(env, model)


STOP_SIGNS = [{"type": "straight", "length_ft": 400}, {"type": "stop_sign"}] * 5
BUSY_STOPS = {"road": {"segments": STOP_SIGNS}, "traffic": None, "cross_traffic": {"flow_vph": 300}}


def test_the_expert_waits_for_a_gap_at_busy_stop_signs():
    env = gym.make("pharos-street-v1", config=BUSY_STOPS)
    check_laps(env, RuleBasedDriver(env), seeds=range(3))


def test_the_check_catches_an_expert_that_pulls_out_into_cross_cars():
    env = gym.make("pharos-street-v1", config=BUSY_STOPS)
    driver = RuleBasedDriver(env)
    driver.driver.street_rules = PullsOut(driver.config.comfortable_deceleration_ftps2)
    with pytest.raises(AssertionError, match="assert not True"):
        check_laps(env, driver, seeds=range(3))  # seed 0 crashes into a cross car at the first stop sign


def test_the_check_catches_an_expert_that_runs_reds():
    env = preset_env("intersections")
    driver = RuleBasedDriver(env)
    driver.driver.street_rules = RunsReds(driver.config.comfortable_deceleration_ftps2)
    with pytest.raises(AssertionError, match="red_light"):
        check_laps(env, driver, seeds=range(3))
