"""Delayed reward terms (progress, speed_limit, collision): sign, size, weights from config."""

import gymnasium as gym
import pytest

import envs  # noqa: F401


def make(**config):
    env = gym.make("pharos-accel-v0", config={"zombies": {"count": 0}, **config})
    env.reset(seed=0)
    return env


def drive(env, *accelerations):
    for a in accelerations:
        result = env.step(env.unwrapped.encode_command(a))
    return result


def test_progress_is_feet_travelled_in_the_step():
    env = make()
    _, reward, _, _, info = drive(env, 10)  # 10/2 * 0.5^2 = 1.25 ft
    assert info["rewards"] == {"progress": pytest.approx(1.25), "speed_limit": 0.0, "collision": 0.0}
    assert reward == pytest.approx(0.0125)  # default progress_reward 0.01 per ft
    assert info["immediate_penalty"] == 0.0


def test_speed_limit_term_is_seconds_above_the_limit():
    env = make()
    drive(env, 20, 20, 20, 20, 20, 20, 10)  # 65 ft/s
    _, reward, _, _, info = drive(env, 5)  # 65 -> 67.5 ft/s; above 66 from t = 0.2 s: 0.3 s
    assert info["speed_ftps"] == pytest.approx(67.5)
    assert info["rewards"]["speed_limit"] == pytest.approx(0.3)
    assert info["rewards"]["progress"] == pytest.approx(33.125)  # 65 * 0.5 + 5/2 * 0.25
    assert reward == pytest.approx(0.01 * 33.125 - 2.0 * 0.3)  # default speed_limit_reward -2 per s
    _, _, _, _, info = drive(env, 0)  # a whole step above the limit
    assert info["rewards"]["speed_limit"] == pytest.approx(0.5)
    _, _, _, _, info = drive(env, -10)  # 67.5 -> 62.5, above for 0.15 s
    assert info["rewards"]["speed_limit"] == pytest.approx(0.15)


def test_driving_exactly_at_the_limit_is_not_penalised():
    env = make(speed_limit_ftps=60.0)
    drive(env, 20, 20, 20, 20, 20, 20)  # exactly 60 ft/s
    _, _, _, _, info = drive(env, 0)
    assert info["speed_ftps"] == pytest.approx(60.0)
    assert info["rewards"]["speed_limit"] == 0.0


def test_cruising_just_below_the_limit_earns_more_than_any_speed_above_it():
    # Reward per decision when cruising (0 ft/s^2) at the speeds the coarse control reaches around
    # the limit, and at top speed: the default weights make 65 ft/s best.
    def cruise_reward(*ramp):
        env = make()
        drive(env, *ramp)
        return drive(env, 0)[1]

    r65 = cruise_reward(20, 20, 20, 20, 20, 20, 10)
    r67 = cruise_reward(20, 20, 20, 20, 20, 20, 10, 5)
    r120 = cruise_reward(*[20] * 12)
    assert r65 == pytest.approx(0.325)
    assert r67 == pytest.approx(0.3375 - 1.0)
    assert r120 == pytest.approx(0.6 - 1.0)
    assert r65 > 0 > r120 > r67  # above the limit is a net loss even at top speed


def test_weights_come_from_config():
    env = make(progress_reward=1.0, speed_limit_reward=-2.0)
    _, reward, _, _, info = drive(env, 10)
    assert reward == pytest.approx(1.25)
    drive(env, 20, 20, 20, 20, 20, 20, 20)  # 5 + 70 = 75 ft/s
    _, reward, _, _, info = drive(env, 0)
    assert info["speed_ftps"] == pytest.approx(75.0)
    assert reward == pytest.approx(1.0 * 37.5 - 2.0 * 0.5)


def test_collision_weight_from_config():
    env = gym.make(
        "pharos-accel-v0",
        config={
            "collision_reward": -3.0,
            "progress_reward": 0.0,
            "speed_limit_reward": 0.0,
            "zombies": {"count": 1, "first_position_ft": 40.0, "desired_speeds_ftps": [1.0]},
        },
    )
    env.reset(seed=0)
    for _ in range(20):
        _, reward, terminated, _, info = env.step(env.unwrapped.encode_command(20))
        if terminated:
            break
    assert terminated and reward == pytest.approx(-3.0)
    assert info["rewards"]["collision"] == 1.0


def test_info_values_are_plain_json_types():
    import json

    env = gym.make("pharos-multilane-v0")
    _, info = env.reset(seed=0)
    _, _, _, _, step_info = env.step(env.unwrapped.encode_command(-20, "right"))
    for i in (info, step_info):
        assert set(i) == {
            "rewards",
            "filtered",
            "immediate_penalty",
            "filter_penalties",
            "position_ft",
            "speed_ftps",
            "lane",
            "lap_time_s",
            "crashed",
            "acceleration_ftps2",
            "lane_change",
            "speed_limit_ftps",
        }
        assert json.loads(json.dumps(i)) == i  # tuples or numpy values would not survive this
        assert type(i["lane"]) is int and type(i["crashed"]) is bool and type(i["filtered"]) is list
        assert all(type(v) is float for v in i["rewards"].values())
        assert all(
            type(i[k]) is float
            for k in (
                "immediate_penalty",
                "position_ft",
                "speed_ftps",
                "lap_time_s",
                "acceleration_ftps2",
                "speed_limit_ftps",
            )
        )
