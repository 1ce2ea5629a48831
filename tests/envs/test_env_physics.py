"""Robot physics on pharos-accel-v0: hand-computed speeds and distances (feet, seconds)."""

import gymnasium as gym
import pytest

import envs

NO_TRAFFIC = {"zombies": {"count": 0}}


def make(**config):
    env = gym.make("pharos-accel-v0", config={**NO_TRAFFIC, **config})
    env.reset(seed=0)
    return env


def act(env, acceleration_ftps2):
    return env.step(env.unwrapped.encode_command(acceleration_ftps2))


def test_ten_ftps2_for_two_seconds_from_rest_gives_20_ftps_and_20_ft():
    env = make()
    for _ in range(4):  # 4 decisions of 0.5 s
        _, _, terminated, truncated, info = act(env, 10)
    assert info["lap_time_s"] == pytest.approx(2.0)
    assert info["speed_ftps"] == pytest.approx(20.0, abs=0.5)
    assert info["position_ft"] == pytest.approx(20.0, abs=0.5)
    # Exact: the robot integrates constant acceleration exactly (v = a t, x = a t^2 / 2).
    assert info["speed_ftps"] == pytest.approx(20.0, abs=1e-9)
    assert info["position_ft"] == pytest.approx(20.0, abs=1e-9)
    assert not terminated and not truncated


def test_distance_does_not_depend_on_simulation_frequency():
    env = make(simulation_frequency=20)
    for _ in range(4):
        _, _, _, _, info = act(env, 10)
    assert info["position_ft"] == pytest.approx(20.0, abs=1e-9)


def test_command_holds_for_the_whole_decision_interval():
    # 1 decision per second, 10 frames: a speed controller re-run by Road.act() each frame would
    # change the acceleration; the robot keeps +10 ft/s^2 for the full second.
    env = make(policy_frequency=1)
    _, _, _, _, info = act(env, 10)
    assert info["speed_ftps"] == pytest.approx(10.0, abs=1e-9)
    assert info["position_ft"] == pytest.approx(5.0, abs=1e-9)
    # Zero acceleration then holds the speed exactly (no controller pulling to a target speed).
    for _ in range(3):
        _, _, _, _, info = act(env, 0)
    assert info["speed_ftps"] == pytest.approx(10.0, abs=1e-9)
    assert info["position_ft"] == pytest.approx(35.0, abs=1e-9)


def test_braking_never_makes_speed_negative():
    env = make()
    _, _, _, _, info = act(env, 5)  # 2.5 ft/s after 0.5 s, 0.625 ft
    assert info["speed_ftps"] == pytest.approx(2.5)
    _, _, _, _, info = act(env, -20)  # stops after 0.125 s, 2.5^2 / 40 = 0.15625 ft further
    assert info["speed_ftps"] == 0.0
    assert info["position_ft"] == pytest.approx(0.78125, abs=1e-9)
    assert info["filtered"] == []  # it was moving when it braked: not filtered
    for _ in range(3):
        obs, _, _, _, info = act(env, -20)
        assert info["speed_ftps"] == 0.0 and obs[0] == 0.0
    assert info["position_ft"] == pytest.approx(0.78125, abs=1e-9)


def test_robot_exceeds_the_limit_up_to_the_configured_top_speed():
    env = make(top_speed_ftps=100.0)
    speeds = []
    for _ in range(8):  # +20 ft/s^2: 10 ft/s per decision, capped at 100
        _, _, _, _, info = act(env, 20)
        speeds.append(info["speed_ftps"])
    assert speeds == pytest.approx([10, 20, 30, 40, 50, 60, 70, 80])
    for _ in range(4):
        _, _, _, _, info = act(env, 20)
    assert info["speed_ftps"] == pytest.approx(100.0)
    assert info["speed_ftps"] > info["speed_limit_ftps"] == 66.0


def test_accelerations_constant_matches_the_paper():
    assert envs.ACCELERATIONS_FTPS2 == (-20, -10, -5, 0, 5, 10, 20)
    assert isinstance(envs.ACCELERATIONS_FTPS2, tuple)
    env = make()
    assert env.action_space.n == 7
    assert [env.unwrapped.decode_command(i)[0] for i in range(7)] == list(envs.ACCELERATIONS_FTPS2)
