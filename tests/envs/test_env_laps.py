"""Laps end with truncated=True (the task goes on); reset returns the robot to 0 ft, 0 ft/s."""

import gymnasium as gym
import pytest

import envs  # noqa: F401


def make(**config):
    env = gym.make("pharos-accel-v0", config={"zombies": {"count": 0}, **config})
    env.reset(seed=0)
    return env


def test_reaching_the_end_of_the_segment_truncates_and_reset_restarts_the_lap():
    env = make()
    full = env.unwrapped.encode_command(20)
    # +20 ft/s^2 to the 120 ft/s top speed (6 s, 360 ft), then 120 ft/s: 3480 ft at 32 s, 3540 ft at 32.5 s.
    for step in range(1, 66):
        _, _, terminated, truncated, info = env.step(full)
        assert not terminated
        if step < 65:
            assert not truncated, step
    assert truncated
    assert info["position_ft"] == pytest.approx(3540.0)
    assert info["lap_time_s"] == pytest.approx(32.5)
    assert env.unwrapped.lap_completed(info)  # the lap rule, envs.laps
    obs, info = env.reset()
    assert info["position_ft"] == 0.0 and info["speed_ftps"] == 0.0 and info["lap_time_s"] == 0.0
    assert obs[0] == 0.0
    _, _, _, _, info = env.step(full)  # and the next lap drives as the first did
    assert info["position_ft"] == pytest.approx(2.5)


def test_a_robot_that_never_moves_is_truncated_at_the_lap_time_limit():
    env = make(max_lap_time_s=10.0)
    stay = env.unwrapped.encode_command(0)
    for step in range(1, 21):
        _, _, terminated, truncated, info = env.step(stay)
        assert not terminated
        assert truncated == (step == 20), step
    assert info["position_ft"] == 0.0
    assert info["lap_time_s"] == pytest.approx(10.0)
    assert not env.unwrapped.lap_completed(info)  # the time limit truncates but finishes no lap


def test_collision_terminates_and_is_not_a_truncation():
    # A nearly stopped zombie 60 ft ahead; full throttle hits it.
    env = gym.make(
        "pharos-accel-v0", config={"zombies": {"count": 1, "first_position_ft": 60.0, "desired_speeds_ftps": [1.0]}}
    )
    env.reset(seed=0)
    for _ in range(20):
        _, reward, terminated, truncated, info = env.step(env.unwrapped.encode_command(20))
        if terminated:
            break
    assert terminated and not truncated
    assert info["crashed"] is True
    assert info["rewards"]["collision"] == 1.0
    assert not env.unwrapped.lap_completed({**info, "position_ft": 4000.0})  # a crash never finishes a lap
    expected = 0.01 * info["rewards"]["progress"] - 1.0 * info["rewards"]["speed_limit"] - 10.0
    assert reward == pytest.approx(expected)


LAP_ENDED = r"^the lap has ended \(terminated or truncated\): call reset\(\) before step\(\)$"


@pytest.mark.parametrize("ending", ["truncated", "terminated"])
def test_a_step_after_the_lap_ended_needs_a_reset(ending):
    # Stepping on used to keep driving past the segment's end (249,420 ft on the 3500 ft road).
    if ending == "truncated":
        env = make(max_lap_time_s=1.0)  # two decisions
    else:
        env = gym.make(
            "pharos-accel-v0", config={"zombies": {"count": 1, "first_position_ft": 60.0, "desired_speeds_ftps": [1.0]}}
        )
        env.reset(seed=0)
    full = env.unwrapped.encode_command(20)
    for _ in range(20):
        _, _, terminated, truncated, _ = env.step(full)
        if terminated or truncated:
            break
    assert (terminated, truncated) == (ending == "terminated", ending == "truncated")
    with pytest.raises(gym.error.ResetNeeded, match=LAP_ENDED):
        env.step(full)
    with pytest.raises(gym.error.ResetNeeded, match=LAP_ENDED):  # and it stays refused
        env.step(full)
    _, info = env.reset()
    assert info["position_ft"] == 0.0
    _, _, terminated, truncated, info = env.step(full)
    assert not (terminated or truncated) and info["position_ft"] == pytest.approx(2.5)
