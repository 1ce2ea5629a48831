"""pharos-multilane-v0: command encoding, lane changes, adjacent-lane percepts."""

import gymnasium as gym
import pytest

import envs


def make(**config):
    env = gym.make("pharos-multilane-v0", config={"zombies": {"count": 0}, **config})
    env.reset(seed=0)
    return env


def test_command_encoding():
    env = make()
    u = env.unwrapped
    assert env.action_space.n == 21
    assert envs.LANE_CHANGES == ("keep", "left", "right")
    assert u.encode_command(10, "left") == 12
    assert u.encode_command(-20, "keep") == 0 and u.encode_command(20, "right") == 20
    assert u.decode_command(12) == (10.0, "left")
    assert [u.encode_command(*u.decode_command(a)) for a in range(21)] == list(range(21))
    with pytest.raises(
        ValueError,
        match=r"^acceleration_ftps2 must be one of \[-20.0, -10.0, -5.0, 0.0, "
        r"5.0, 10.0, 20.0\], got 7$",
    ):
        u.encode_command(7, "keep")
    with pytest.raises(ValueError, match=r"^lane_change must be one of \['keep', 'left', 'right'\], got 'up'$"):
        u.encode_command(5, "up")
    accel = gym.make("pharos-accel-v0").unwrapped
    with pytest.raises(ValueError, match="this task has one lane: lane_change must be 'keep', got 'left'"):
        accel.encode_command(5, "left")


def test_lane_change_moves_the_robot_to_the_adjacent_lane():
    env = make()  # rightmost lane, 2
    u = env.unwrapped
    for _ in range(4):
        env.step(u.encode_command(20))  # 40 ft/s
    obs, _, _, _, info = env.step(u.encode_command(0, "left"))
    assert info["lane_change"] == "left"
    names = u.percept_names
    assert obs[names.index("lane_change_active")] == 1.0
    for _ in range(6):
        obs, _, terminated, _, info = env.step(u.encode_command(0))
    assert not terminated
    assert info["lane"] == 1 and obs[names.index("lane_index")] == 1.0
    assert obs[names.index("lane_change_active")] == 0.0
    robot = u.vehicle
    assert robot.position[1] == pytest.approx(u.road.lane_centres[1], abs=0.3048)  # within 1 ft, y = 4 m
    assert info["speed_ftps"] == pytest.approx(40.0)  # the lane change did not touch the speed


def test_adjacent_lane_gaps_read_zero_for_missing_lanes_and_range_for_empty_ones():
    env = gym.make("pharos-multilane-v0")  # default traffic
    obs, _ = env.reset(seed=0)
    values = dict(zip(env.unwrapped.percept_names, obs.tolist()))
    car = 5.0 / 0.3048
    # zombies: 300 ft lane 2 (robot's lane), 600 ft lane 1, 900 ft lane 0, ...
    assert values["speed"] == 0.0 and values["lane_index"] == 2.0
    assert values["gap_ahead"] == pytest.approx(300.0 - car, abs=1e-3)
    assert values["gap_ahead_left"] == 500.0  # 600 ft - one car = 583.6 ft: beyond the 500 ft sensor
    assert values["gap_behind_left"] == 500.0  # nobody behind
    assert values["gap_ahead_right"] == 0.0 and values["gap_behind_right"] == 0.0  # no lane 3
    assert values["lane_change_active"] == 0.0
    env2 = gym.make("pharos-multilane-v0", config={"sensor_range_ft": 1000.0})
    obs2, _ = env2.reset(seed=0)
    values2 = dict(zip(env2.unwrapped.percept_names, obs2.tolist()))
    assert values2["gap_ahead_left"] == pytest.approx(600.0 - car, abs=1e-3)


def test_default_multilane_traffic_is_slower_than_the_limit():
    env = gym.make("pharos-multilane-v0")
    env.reset(seed=0)
    zombies = env.unwrapped.road.vehicles[1:]
    assert len(zombies) == 6
    assert {z.lane_index[2] for z in zombies} == {0, 1, 2}
    assert max(z.target_speed for z in zombies) / 0.3048 == pytest.approx(50.0)
