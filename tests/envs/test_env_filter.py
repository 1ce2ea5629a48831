"""Command filtering (paper section 2): inappropriate requests never raise, their harmful part is
dropped, and they earn an immediate penalty."""

import re

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401
from envs.command_filter import FILTER_REASONS


def accel_env(**config):
    env = gym.make("pharos-accel-v0", config={"zombies": {"count": 0}, **config})
    env.reset(seed=0)
    return env


def multilane_env(**config):
    env = gym.make("pharos-multilane-v0", config={"zombies": {"count": 0}, **config})
    env.reset(seed=0)
    return env


def command(env, acceleration, lane_change="keep"):
    return env.step(env.unwrapped.encode_command(acceleration, lane_change))


@pytest.mark.parametrize("acceleration", [-20, -10, -5])
def test_brake_at_standstill_executes_zero_acceleration_with_a_penalty(acceleration):
    env = accel_env()
    _, reward, terminated, truncated, info = command(env, acceleration)
    assert info["filtered"] == ["brake_at_standstill"]
    assert info["acceleration_ftps2"] == 0.0
    assert info["immediate_penalty"] == -1.0
    assert info["filter_penalties"] == {"longitudinal": -1.0, "lateral": 0.0}
    assert info["speed_ftps"] == 0.0 and info["position_ft"] == 0.0
    assert reward == -1.0  # no progress, nothing else
    assert not terminated and not truncated


def test_accepted_commands_report_no_filtering():
    env = accel_env()
    _, _, _, _, info = command(env, 0)
    assert info["filtered"] == [] and info["immediate_penalty"] == 0.0
    assert info["filter_penalties"] == {"longitudinal": 0.0, "lateral": 0.0}
    _, _, _, _, info = command(env, 5)
    _, _, _, _, info = command(env, -5)  # braking while moving is fine
    assert info["filtered"] == [] and info["acceleration_ftps2"] == -5.0


def test_filter_penalty_size_is_configurable():
    env = accel_env(longitudinal_filter_reward=-0.25)
    _, reward, _, _, info = command(env, -20)
    assert info["immediate_penalty"] == -0.25 and reward == -0.25


def test_left_from_leftmost_lane_keeps_the_lane_but_executes_the_acceleration():
    env = multilane_env(initial_lane=0)
    _, reward, _, _, info = command(env, 5, "left")
    assert info["filtered"] == ["left_from_leftmost_lane"]
    assert info["lane_change"] == "keep" and info["lane"] == 0
    assert info["acceleration_ftps2"] == 5.0 and info["speed_ftps"] == pytest.approx(2.5)
    assert info["filter_penalties"] == {"longitudinal": 0.0, "lateral": -1.0}
    assert reward == pytest.approx(-1.0 + 0.01 * 0.625)
    assert env.unwrapped.vehicle.target_lane_index[2] == 0


def test_right_from_rightmost_lane_is_filtered():
    env = multilane_env()  # starts in the rightmost lane, 2
    _, _, _, _, info = command(env, 10, "right")
    assert info["filtered"] == ["right_from_rightmost_lane"]
    assert info["lane"] == 2 and info["lane_change"] == "keep" and info["acceleration_ftps2"] == 10.0


def test_lane_change_while_one_is_under_way_is_filtered():
    env = multilane_env(lanes_count=4, initial_lane=2)
    for _ in range(4):
        command(env, 10)  # 20 ft/s
    _, _, _, _, info = command(env, 0, "left")
    assert info["filtered"] == [] and info["lane_change"] == "left"
    _, _, _, _, info = command(env, 0, "right")
    assert info["filtered"] == ["lane_change_in_progress"]
    assert info["lane_change"] == "keep" and info["immediate_penalty"] == -1.0
    assert env.unwrapped.vehicle.target_lane_index[2] == 1  # still heading left
    _, _, _, _, info = command(env, 0, "left")
    assert info["filtered"] == ["lane_change_in_progress"]


def test_both_parts_filtered_at_once():
    env = multilane_env(lateral_filter_reward=-0.5)
    _, reward, _, _, info = command(env, -20, "right")
    assert info["filtered"] == ["brake_at_standstill", "right_from_rightmost_lane"]
    assert info["filter_penalties"] == {"longitudinal": -1.0, "lateral": -0.5}
    assert info["immediate_penalty"] == -1.5 and reward == -1.5


def test_no_command_ever_raises_and_reasons_are_the_documented_ones():
    env = gym.make("pharos-multilane-v0")
    env.reset(seed=1)
    env.action_space.seed(1)
    seen = set()
    for _ in range(300):
        _, _reward, terminated, truncated, info = env.step(env.action_space.sample())
        assert set(info["filtered"]) <= set(FILTER_REASONS)
        assert info["immediate_penalty"] <= 0.0
        seen.update(info["filtered"])
        if terminated or truncated:
            env.reset()
    assert seen == set(FILTER_REASONS)


def test_available_actions_are_the_unfiltered_ones():
    env = multilane_env()  # standstill, rightmost lane: no braking, no right change
    available = env.unwrapped.get_available_actions()
    decoded = [env.unwrapped.decode_command(a) for a in available]
    assert sorted(decoded) == sorted((a, lc) for a in (0.0, 5.0, 10.0, 20.0) for lc in ("keep", "left"))


def test_an_index_outside_the_action_space_is_a_caller_error():
    env = multilane_env()
    with pytest.raises(ValueError, match=r"^action must be an integer in \[0, 20\], got 21$"):
        env.step(21)
    accel = accel_env()
    with pytest.raises(ValueError, match=r"^action must be an integer in \[0, 6\], got 7$"):
        accel.step(7)


@pytest.mark.parametrize(
    "action, shown",
    [
        (float("inf"), "inf"),
        (float("-inf"), "-inf"),
        (float("nan"), "nan"),
        (np.float64("inf"), "np.float64(inf)"),
        (np.array([np.inf]), "array([inf])"),
        (10**5000, "<an integer of 16610 bits>"),
    ],
    ids=["inf", "-inf", "nan", "np.inf", "array_inf", "5001_digits"],
)
def test_an_infinite_or_huge_action_is_the_same_caller_error(action, shown):
    env = accel_env()  # int(inf) raised OverflowError, not the ValueError of any other bad action
    with pytest.raises(ValueError, match=rf"^action must be an integer in \[0, 6\], got {re.escape(shown)}$"):
        env.step(action)
    env.step(3)  # nothing was lost: the lap goes on
