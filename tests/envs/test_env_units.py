"""Feet/seconds at the interface, metres inside highway-env."""

import gymnasium as gym
import pytest

import envs  # noqa: F401
from envs.units import FT_PER_M, M_PER_FT, ft_to_m, m_to_ft


def test_conversion_constants():
    assert M_PER_FT == 0.3048
    assert ft_to_m(1.0) == 0.3048
    assert m_to_ft(0.3048) == pytest.approx(1.0)
    assert ft_to_m(3500.0) == pytest.approx(1066.8)
    assert m_to_ft(ft_to_m(66.0)) == pytest.approx(66.0)
    assert FT_PER_M == pytest.approx(3.280839895)


def test_highway_env_runs_in_metres_while_the_interface_reports_feet():
    env = gym.make("pharos-accel-v0", config={"zombies": {"count": 1, "first_position_ft": 400.0}})
    obs, info = env.reset(seed=0)
    road = env.unwrapped.road
    robot, zombie = road.vehicles
    assert road.length == pytest.approx(1066.8)  # 3500 ft
    assert zombie.position[0] == pytest.approx(121.92)  # 400 ft
    # bumper-to-bumper gap: 400 ft minus one highway-env car length (5 m = 16.404 ft)
    assert obs[1] == pytest.approx(400.0 - 5.0 / 0.3048, abs=1e-3)
    for _ in range(4):
        obs, _, _, _, info = env.step(env.unwrapped.encode_command(10))
    assert robot.speed == pytest.approx(6.096)  # 20 ft/s in m/s
    assert robot.position[0] == pytest.approx(6.096)  # 20 ft in m
    assert obs[0] == pytest.approx(20.0, abs=1e-4)
    assert info["speed_ftps"] == pytest.approx(20.0)
    assert robot.speed_limit == pytest.approx(20.1168)  # 66 ft/s in m/s
