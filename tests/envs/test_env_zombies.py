"""Zombie traffic: IDM vehicles, wrap-around at the end of the segment, the slower-leader config."""

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401
from envs.acceleration_task import SLOWER_LEADER_CONFIG
from envs.zombie_vehicle import ZombieVehicle

FT = 0.3048
CAR_FT = 5.0 / FT


def test_default_accel_traffic_is_faster_than_the_limit():
    env = gym.make("pharos-accel-v0")
    env.reset(seed=0)
    zombies = env.unwrapped.road.vehicles[1:]
    assert [type(z) for z in zombies] == [ZombieVehicle, ZombieVehicle]
    assert [round(z.target_speed / FT, 6) for z in zombies] == [80.0, 90.0]
    assert [round(z.position[0] / FT, 6) for z in zombies] == [400.0, 1400.0]


def test_zero_zombies_allowed():
    env = gym.make("pharos-accel-v0", config={"zombies": {"count": 0}})
    obs, _ = env.reset(seed=0)
    assert env.unwrapped.road.vehicles == [env.unwrapped.vehicle]
    assert obs[1] == 500.0  # no car within the sensor range


def one_frame_per_decision(env_id, **config):
    env = gym.make(env_id, config={"simulation_frequency": 10, "policy_frequency": 10, **config})
    env.reset(seed=0)
    return env


def test_zombie_past_the_end_wraps_to_the_start():
    # Robot in lane 0, one zombie in lane 1 at 3400 ft, 80 ft/s: 8 ft per 0.1 s frame.
    env = one_frame_per_decision(
        "pharos-multilane-v0",
        lanes_count=2,
        initial_lane=0,
        zombies={"count": 1, "first_position_ft": 3400.0, "desired_speeds_ftps": [80.0]},
    )
    zombie = env.unwrapped.road.vehicles[1]
    stay = env.unwrapped.encode_command(0)
    for _ in range(12):
        env.step(stay)
    assert zombie.position[0] / FT == pytest.approx(3496.0)
    env.step(stay)  # 3504 ft: past the 3500 ft end
    assert zombie.position[0] / FT == pytest.approx(4.0)
    assert zombie.speed / FT == pytest.approx(80.0)
    env.step(stay)
    assert zombie.position[0] / FT == pytest.approx(12.0)


def test_wrapping_zombie_lands_behind_the_robot_with_room_to_stop():
    # Same, but in the robot's lane while the robot waits at the start: the zombie is placed its
    # stopping distance (v^2 / 2 ACC_MAX + jam distance + a car length) behind the robot.
    env = one_frame_per_decision(
        "pharos-accel-v0", zombies={"count": 1, "first_position_ft": 3400.0, "desired_speeds_ftps": [80.0]}
    )
    robot, zombie = env.unwrapped.road.vehicles
    for _ in range(13):
        _, _, terminated, _, _ = env.step(env.unwrapped.encode_command(0))
    v = 80.0 * FT
    clearance = v**2 / (2 * 6.0) + 10.0 + 5.0
    assert zombie.position[0] == pytest.approx(robot.position[0] - clearance)
    for _ in range(100):  # it brakes behind the stationary robot without hitting it
        _, _, terminated, _, _ = env.step(env.unwrapped.encode_command(0))
        assert not terminated
    assert zombie.speed < 0.1 and zombie.position[0] < robot.position[0]


def test_slower_leader_makes_the_gap_shrink_when_the_robot_drives_faster():
    env = gym.make("pharos-accel-v0", config=SLOWER_LEADER_CONFIG)
    obs, _ = env.reset(seed=0)
    u = env.unwrapped
    assert u.road.vehicles[1].speed / FT == pytest.approx(40.0)
    assert obs[1] == pytest.approx(300.0 - CAR_FT, abs=1e-3)
    for _ in range(4):  # +20 for 2 s: robot 40 ft, leader 80 ft
        obs, *_ = env.step(u.encode_command(20))
    assert obs[1] == pytest.approx(300.0 - CAR_FT + 40.0, abs=1e-3)
    for _ in range(4):  # +20 for 2 more s: robot 40 -> 80 ft/s, 120 ft; leader 80 ft
        obs, *_ = env.step(u.encode_command(20))
    assert obs[1] == pytest.approx(300.0 - CAR_FT, abs=1e-3)
    gaps = []
    for _ in range(4):  # cruise at 80 ft/s, 40 ft/s faster than the leader: 20 ft closer per step
        obs, *_ = env.step(u.encode_command(0))
        gaps.append(float(obs[1]))
    assert gaps == pytest.approx([300.0 - CAR_FT - 20.0 * k for k in (1, 2, 3, 4)], abs=1e-3)


def test_closing_speed_percept():
    env = gym.make(
        "pharos-accel-v0", config={**SLOWER_LEADER_CONFIG, "percepts": ["speed", "gap_ahead", "closing_speed"]}
    )
    obs, _ = env.reset(seed=0)
    assert env.unwrapped.percept_names == ("speed", "gap_ahead", "closing_speed")
    assert obs[2] == pytest.approx(-40.0)  # standing robot, leader at 40 ft/s
    for _ in range(12):
        obs, *_ = env.step(env.unwrapped.encode_command(20))  # 120 ft/s
    assert obs[2] == pytest.approx(80.0, abs=1e-3)


@pytest.mark.parametrize("lane_changes", [True, False])
def test_mobil_lane_changes_only_when_enabled(lane_changes):
    # 2 lanes; zombie 0 (90 ft/s, right lane, 300 ft) comes up behind zombie 2 (40 ft/s, right lane,
    # 900 ft). With MOBIL it overtakes through the left lane; without, it follows at 40 ft/s.
    env = gym.make(
        "pharos-multilane-v0",
        config={
            "lanes_count": 2,
            "initial_lane": 0,
            "zombies": {"count": 3, "lane_changes": lane_changes, "desired_speeds_ftps": [90.0, 60.0, 40.0]},
        },
    )
    env.reset(seed=0)
    fast, _, slow = env.unwrapped.road.vehicles[1:]
    assert (fast.lane_index[2], slow.lane_index[2]) == (1, 1)
    lanes = set()
    for _ in range(60):  # 30 s
        env.step(env.unwrapped.encode_command(0))
        lanes.add(fast.lane_index[2])
    if lane_changes:
        assert 0 in lanes and fast.position[0] > slow.position[0]
    else:
        assert lanes == {1} and fast.speed / FT == pytest.approx(40.0, abs=0.5)


def test_wrapping_terminates_when_rounding_keeps_a_zombie_a_hair_too_close():
    # Regression: placed exactly `clearance` behind a car, `car.x - new_x` can round to a hair
    # below `clearance`, and the wrap loop used to push the zombie to the same place forever (found
    # when an `icarus compare` evaluation hung). Find such a car position, put a car there and wrap
    # a zombie onto it.
    import signal

    env = gym.make(
        "pharos-multilane-v0",
        config={"lanes_count": 2, "initial_lane": 0, "zombies": {"count": 2, "desired_speeds_ftps": [40.0]}},
    )
    env.reset(seed=0)
    road = env.unwrapped.road
    zombie, car = road.vehicles[1], road.vehicles[2]
    clearance = zombie.speed**2 / (2 * zombie.ACC_MAX) + zombie.DISTANCE_WANTED + zombie.LENGTH
    x = -50.0
    while x - (x - clearance) >= clearance:  # deterministic search for a rounding case
        x = float(np.nextafter(x, 0.0)) + 1e-3
    car.position[:] = [x, zombie.position[1]]
    zombie.position[0] = road.length + (x - clearance) + 1.0  # lands 1 m too close to the car

    def give_up(signum, frame):
        raise TimeoutError("the wrap loop did not end")

    previous = signal.signal(signal.SIGALRM, give_up)
    signal.alarm(5)
    try:
        road._wrap(zombie)
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    assert zombie.position[0] == pytest.approx(x - clearance)
    assert car.position[0] - zombie.position[0] == pytest.approx(clearance)
