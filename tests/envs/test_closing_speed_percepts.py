"""Highway closing-speed percepts: to the leader and to the next car ahead in each side lane (opt-in),
and the fine near-gap bins behind ``fine_gap_bins`` (off on every released id)."""

from __future__ import annotations

import gymnasium as gym
import pytest

import envs  # noqa: F401
from icarus.interface import default_discretizer_of

PERCEPTS = ["speed", "gap_ahead", "closing_speed", "lane_index", "gap_ahead_left", "gap_ahead_right"]
CLOSING = ["closing_speed_left", "closing_speed_right"]
ZOMBIES = {"count": 3, "first_position_ft": 300, "spacing_ft": 100, "desired_speeds_ftps": [40, 50, 60]}


def test_side_closing_speeds_are_robot_speed_minus_the_next_car_ahead():
    # zombie i in lane 2 - i: 40 ft/s at 300 ft in the robot's lane 2, 50 ft/s at 400 ft in lane 1 (left);
    # no lane to the right of lane 2: 0
    env = gym.make("pharos-multilane-v0", config={"zombies": ZOMBIES, "percepts": PERCEPTS + CLOSING})
    obs, info = env.reset(seed=0)
    values = dict(zip(env.unwrapped.percept_names, obs.tolist()))
    assert info["lane"] == 2
    assert values["closing_speed"] == pytest.approx(-40.0, abs=1e-4)
    assert values["closing_speed_left"] == pytest.approx(-50.0, abs=1e-4)
    assert values["closing_speed_right"] == 0.0
    obs, *_ = env.step(env.unwrapped.encode_command(20.0))  # 0.5 s at +20 ft/s^2: the robot at 10 ft/s
    values = dict(zip(env.unwrapped.percept_names, obs.tolist()))
    assert values["closing_speed_left"] == pytest.approx(10.0 - 50.0, abs=1e-3)


def test_side_closing_speeds_are_multilane_only():
    with pytest.raises(ValueError, match="unknown percept 'closing_speed_left' \\(multi-lane only\\)"):
        gym.make("pharos-accel-v1", config={"percepts": ["speed", "gap_ahead", "closing_speed_left"]})


@pytest.mark.parametrize("env_id", ["pharos-accel-v1", "pharos-multilane-v1"])
def test_fine_gap_bins_are_off_by_default_and_fine_below_50_ft(env_id):
    config = {"percepts": ["speed", "gap_ahead", "closing_speed"]}
    coarse = gym.make(env_id, config=config)
    coarse.reset(seed=0)
    assert coarse.unwrapped.settings.fine_gap_bins is False
    assert default_discretizer_of(coarse)["gap_ahead"] == [0, 25, 50, 100, 200, 350, 499.9, 501]
    fine = gym.make(env_id, config={**config, "fine_gap_bins": True})
    fine.reset(seed=0)
    bins = default_discretizer_of(fine)
    assert bins["gap_ahead"] == [0, 5, 10, 15, 20, 25, 35, 50, 100, 200, 350, 499.9, 501]
    assert bins["closing_speed"] == [-100, -10, -2.5, 2.5, 5, 10, 20, 100]


def test_fine_side_gap_bins_split_1_ft_from_49_ft():
    env = gym.make("pharos-multilane-v1", config={"percepts": PERCEPTS, "fine_gap_bins": True})
    env.reset(seed=0)
    bins = default_discretizer_of(env)
    assert bins["gap_ahead_left"] == [0, 0.5, 10, 25, 50, 200, 501]
