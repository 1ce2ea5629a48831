"""pharos-multilane-active-v0: requests as actions on pharos-multilane-v1's road, traffic and dynamics."""

import json
import re
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import envs  # noqa: F401
from envs.active_perception import N_COMMANDS, TOO_MANY_REQUESTS
from envs.sensors import NONE_READING

ENV_ID = "pharos-multilane-active-v0"


def make(**config):
    return gym.make(ENV_ID, config=config)


def test_flat_action_space_commands_first_then_one_request_per_sensor():
    env = make()
    u = env.unwrapped
    assert env.action_space == gym.spaces.Discrete(21 + 5)
    assert u.sensor_names == ("ahead_own_lane", "ahead_left", "behind_left", "ahead_right", "behind_right")
    assert u.request_action("ahead_own_lane") == 21 and u.request_action("behind_right") == 25
    assert u.perceptual_actions == (21, 22, 23, 24, 25)
    assert u.encode_command(10, "left") == 12  # as pharos-multilane-v1
    with pytest.raises(ValueError, match="no sensor 'next_light' here"):
        u.request_action("next_light")


def test_first_observation_is_proprioception_only_and_a_request_fills_its_percepts():
    env = make()
    obs, info = env.reset(seed=0)
    u = env.unwrapped
    names = u.percept_names
    assert names[:2] == ("speed", "gap_ahead") and names[-1] == "requests_made"
    seen = dict(zip(names, obs.tolist()))
    assert seen["speed"] == 0.0 and seen["lane_index"] == 2.0 and seen["requests_made"] == 0.0
    assert seen["gap_ahead"] == seen["gap_ahead_left"] == seen["closing_speed"] == NONE_READING
    obs, reward, _, _, info = env.step(u.request_action("ahead_right"))
    seen = dict(zip(names, obs.tolist()))
    # the robot is in the rightmost lane: no lane to the right reads 0 ("blocked"), as in v1
    assert seen["gap_ahead_right"] == 0.0 and seen["gap_behind_right"] == NONE_READING
    assert seen["requests_made"] == 1.0 and reward == pytest.approx(-0.01)
    assert info["request"] == "ahead_right" and info["requests"] == ["ahead_right"]
    assert info["rewards"]["request"] == 1.0 and info["lap_time_s"] == 0.0  # instantaneous by default
    obs, *_rest, info = env.step(u.encode_command(5, "keep"))
    seen = dict(zip(names, obs.tolist()))
    assert seen["gap_ahead_right"] == NONE_READING and seen["requests_made"] == 0.0  # the command cleared it
    assert info["requests"] == ["ahead_right"] and info["decision_requests"] == 1 and info["request"] is None
    json.dumps(info)


def test_commands_drive_exactly_as_pharos_multilane_v1():
    passive, active = gym.make("pharos-multilane-v1"), make()
    passive.reset(seed=3)
    active.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(40):
        a = int(rng.integers(N_COMMANDS))
        active.step(21)
        active.step(22)
        p = passive.step(a)
        q = active.step(a)
        assert p[1] == q[1] and p[2:4] == q[2:4]
        assert p[4]["position_ft"] == q[4]["position_ft"] and p[4]["lane"] == q[4]["lane"]
        if p[2] or p[3]:
            break


def test_a_request_beyond_max_requests_is_filtered_and_the_robot_holds_for_the_decision():
    env = make(active_perception={"max_requests": 1, "excess_request_reward": -2.0})
    env.reset(seed=0)
    env.step(env.unwrapped.encode_command(20, "keep"))  # 10 ft/s after 0.5 s
    env.step(21)
    obs, reward, _, _, info = env.step(21)
    assert info["filtered"] == [TOO_MANY_REQUESTS] and info["immediate_penalty"] == -2.0
    assert info["acceleration_ftps2"] == 0.0 and info["lane_change"] == "keep" and info["lap_time_s"] == 1.0
    assert info["requests"] == ["ahead_own_lane"] and obs[-1] == 0.0
    # reward = penalty + progress 0.01 x 5 ft + time -0.02 x 0.5 s
    assert reward == pytest.approx(-2.0 + 0.01 * 5.0 - 0.01)


def test_a_sensor_the_road_does_not_have_reads_none_and_never_raises():
    env = make(active_perception={"sensors": ["ahead_own_lane", "next_light", "next_bend"]})
    obs, _ = env.reset(seed=0)
    u = env.unwrapped
    obs, reward, *_ = env.step(u.request_action("next_light"))
    seen = dict(zip(u.percept_names, obs.tolist()))
    assert seen["light_distance"] == seen["light_red"] == NONE_READING and reward == pytest.approx(-0.01)
    obs, *_ = env.step(u.request_action("next_bend"))
    assert dict(zip(u.percept_names, obs.tolist()))["bend_radius"] == NONE_READING


def test_request_time_moves_the_traffic_and_counts_in_the_lap():
    env = make(active_perception={"request_time_s": 0.1})
    env.reset(seed=0)
    env.step(env.unwrapped.encode_command(20, "keep"))
    _, reward, _, _, info = env.step(21)
    assert info["lap_time_s"] == pytest.approx(0.6)
    # 10 ft/s for 0.1 s (plus 20 ft/s^2 held): progress 1.1 ft; cost -0.01; time -0.02 x 0.1
    assert info["rewards"]["progress"] == pytest.approx(1.1)
    assert reward == pytest.approx(-0.01 + 0.011 - 0.002)


@pytest.mark.parametrize(
    "config, message",
    [
        (
            {"active_perception": {"max_requests": -1}},
            re.escape("active_perception.max_requests must be an integer in [0, 32], got -1"),
        ),
        (
            {"active_perception": {"request_reward": 0.5}},
            re.escape("active_perception.request_reward must be in [-1000000, 0], got 0.5"),
        ),
        (
            {"active_perception": {"sensors": ["radar"]}},
            "active_perception.sensors has an unknown sensor 'radar'; choose from",
        ),
        ({"active_perception": {"sensors": ["ahead_left", "ahead_left"]}}, "lists a sensor twice"),
        (
            {"active_perception": {"sensors": []}},
            re.escape("active_perception.sensors must be a non-empty list of names, got []"),
        ),
        ({"active_perception": {"request_time_s": 0.05}}, "must be a whole number of physics frames"),
        ({"active_perception": {"colour": 1}}, "active_perception.colour"),
        ({"percepts": ["speed", "gap_ahead"]}, "percepts is not used by pharos-multilane-active-v0"),
    ],
)
def test_bad_config_is_one_line_naming_the_key(config, message):
    with pytest.raises(ValueError, match=message) as error:
        make(**config)
    assert "\n" not in str(error.value)


def test_out_of_space_action_raises():
    env = make()
    env.reset(seed=0)
    for bad in (26, -1, 1.5):
        with pytest.raises(ValueError, match=rf"^action must be an integer in \[0, 25\], got {bad}$"):
            env.step(bad)


def test_env_checkers_pass():
    env = gym.make(ENV_ID, render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gym_check_env(env.unwrapped, skip_render_check=False)
        sb3_check_env(gym.make(ENV_ID).unwrapped, warn=True)


def test_same_seed_same_lap():
    def run():
        env = make()
        obs, _ = env.reset(seed=7)
        out = [obs]
        for a in (21, 22, 10, 21, 24, 3, 25):
            out.append(env.step(a)[0])
        return np.array(out)

    assert np.array_equal(run(), run())
