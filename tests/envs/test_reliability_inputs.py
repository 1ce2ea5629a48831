"""Env inputs that used to be accepted, crash mid-run or cost unbounded work: each a one-line
ValueError naming the key (or the argument) now, before any reset."""

from __future__ import annotations

import re

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.error import ClosedEnvironmentError

import envs  # noqa: F401 - registers the ids

STRAIGHT = {"type": "straight", "length_ft": 100}


def error(env_id: str, config: dict) -> str:
    with pytest.raises(ValueError) as caught:
        gym.make(env_id, config=config)
    message = str(caught.value)
    assert "\n" not in message
    return message


def street(*segments, **config) -> dict:
    return {"traffic": None, "road": {"segments": list(segments)}, **config}


def test_a_generated_street_has_a_bounded_number_of_blocks():
    # 1e9 blocks of a 1 ft straight and a speed sign took 10 s to make and 14 s per reset at 1e5 ft
    config = {
        "segment_length_ft": 100_000,
        "traffic": None,
        "road": {"generate": {"probabilities": {"speed_sign": 1.0}, "blocks": [0, 1_000_000_000]}},
    }
    assert error("pharos-street-v0", config) == "road.generate.blocks.1 must be an integer in [0, 1000], got 1000000000"


def test_a_fixed_street_has_a_bounded_number_of_segments():
    pairs = [STRAIGHT, {"type": "speed_sign", "speed_limit_ftps": 30}] * 1001
    assert error("pharos-street-v0", street(*pairs)) == (
        "road.segments must be at most 2001 segments (MAX_SEGMENTS), got 2002"
    )


@pytest.mark.parametrize(
    ("probabilities", "message"),
    [
        ({"stop": 1}, "road.generate.probabilities.stop is an unknown key; did you mean 'stop_sign'?"),
        ([1], "road.generate.probabilities must be a mapping, got [1]"),
        ("signal", "road.generate.probabilities must be a mapping, got 'signal'"),
        (None, "road.generate.probabilities must be a mapping, got None"),
        ({"signal": True}, "road.generate.probabilities.signal must be a finite number in [0, 1000000], got True"),
        (
            {1: 1.0},
            "road.generate.probabilities.1 is an unknown key; allowed keys: bend, signal, stop_sign, speed_sign",
        ),
        ({"bend": -1, "signal": 1}, "road.generate.probabilities.bend must be in [0, 1000000], got -1"),
        ({"bend": 1e308, "signal": 1e308}, "road.generate.probabilities.bend must be in [0, 1000000], got 1e+308"),
    ],
)
def test_wrong_block_weights_name_the_key(probabilities, message):
    # an AssertionError ("no message wording for config annotation"), "must be , got -1", numpy's error
    assert error("pharos-street-v0", {"road": {"generate": {"probabilities": probabilities}}}) == message


@pytest.mark.parametrize("jitter", [1e5, 1e200, 1e308])
def test_the_speed_jitter_is_bounded_by_the_top_speed(jitter):
    # 1e5 drove a zombie at 638 m/s; 1e200 overflowed in envs/segment_road.py mid-training
    assert error("pharos-accel-v0", {"zombies": {"speed_jitter_ftps": jitter}}) == (
        f"zombies.speed_jitter_ftps must be in [0, 131.234], got {jitter!r}"
    )


@pytest.mark.parametrize(
    ("key", "value", "bounds"),
    [
        ("progress_reward", 1e308, "[0, 1000000]"),
        ("collision_reward", -1e308, "[-1000000, 0]"),
        ("time_reward", -1e7, "[-1000000, 0]"),
        ("speed_limit_reward", -1e300, "[-1000000, 0]"),
    ],
)
def test_every_reward_weight_is_bounded_so_no_step_overflows(key, value, bounds):
    # progress_reward=1e308 made the reward inf, then "reward must be a finite number" mid-run
    assert error("pharos-accel-v0", {key: value}) == f"{key} must be in {bounds}, got {value!r}"


def test_the_largest_reward_weights_give_a_finite_reward():
    env = gym.make("pharos-accel-v0", config={"progress_reward": 1e6, "speed_limit_reward": -1e6})
    env.reset(seed=0)
    rewards = [env.step(6)[1] for _ in range(20)]  # full throttle: progress, then speeding
    assert all(np.isfinite(rewards)) and max(abs(r) for r in rewards) > 1e6


@pytest.mark.parametrize(
    ("config", "message"),
    [
        (street({"type": "straight", "length_ft": 1e-300}), "road.segments.0.length_ft must be in [1, 100000], got 1e-300"),
        (street(STRAIGHT, {"type": "signal", "width_ft": 1e-300}), "road.segments.1.width_ft must be in [10, 200], got 1e-300"),
        (
            street(STRAIGHT, {"type": "signal"}, {"type": "straight", "length_ft": 1e-12}, {"type": "signal"}),
            "road.segments.2.length_ft must be in [1, 100000], got 1e-12",
        ),
        (
            street(STRAIGHT, {"type": "speed_sign", "speed_limit_ftps": 1e-300}),
            "road.segments.1.speed_limit_ftps must be in [7.33333, 131.234], got 1e-300",
        ),
        (
            street(STRAIGHT, {"type": "speed_sign", "speed_limit_ftps": 125}),
            "road.segments.1.speed_limit_ftps (125) must be below top_speed_ftps (120)",
        ),
        (
            {"road": {"generate": {"speed_limit_ftps": [30, 125]}}},
            "road.generate.speed_limit_ftps (125) must be below top_speed_ftps (120)",
        ),
        ({"speed_limit_ftps": 1e-300}, "speed_limit_ftps must be in [7.33333, 131.2], got 1e-300"),
    ],
)  # fmt: skip
def test_lengths_and_speed_limits_have_physical_minimums(config, message):
    # 1e-300 ft passed validation, then rendering raised "cannot convert float NaN to integer"
    assert error("pharos-street-v0", config) == message


ENV_IDS = ["pharos-accel-v0", "pharos-multilane-v1", "pharos-multilane-active-v0", "pharos-street-active-v0"]


@pytest.mark.parametrize("env_id", ENV_IDS)
@pytest.mark.parametrize("action", [np.float32(1.0), np.array([1]), 1.0, True, np.bool_(True)], ids=repr)
def test_an_action_outside_the_discrete_space_is_a_value_error(env_id, action):
    # the passive envs stepped np.float32(1.0) and np.array([1]); the active ones raised TypeError
    env = gym.make(env_id)
    env.reset(seed=0)
    if not isinstance(action, bool | np.bool_):  # Discrete holds True (a bool is an int); the envs refuse it
        assert action not in env.action_space
    n = env.action_space.n
    with pytest.raises(
        ValueError, match=rf"^action must be an integer in \[0, {n - 1}\], got {re.escape(repr(action))}$"
    ):
        env.step(action)
    for fine in (1, np.int64(1), np.array(1)):  # what Discrete contains, as SB3 passes it
        assert fine in env.action_space
        env.step(fine)


@pytest.mark.parametrize("env_id", ENV_IDS)
@pytest.mark.parametrize(
    ("options", "message"),
    [
        ([1], "options must be a dict or None, got [1]"),
        ("str", "options must be a dict or None, got 'str'"),
        ({"confg": {}}, "options has an unknown key 'confg'; the one option is 'config'"),
    ],
)
def test_reset_options_are_a_dict_of_known_keys(env_id, options, message):
    env = gym.make(env_id)
    with pytest.raises(ValueError, match=f"^{re.escape(message)}$"):
        env.reset(seed=0, options=options)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_a_closed_env_does_not_step(env_id):
    env = gym.make(env_id)
    env.reset(seed=0)
    env.close()
    with pytest.raises(ClosedEnvironmentError):
        env.step(0)
