"""The v1 tasks' return ranks driving: among clean laps a faster lap returns strictly more (issue 11).

v0 keeps its reward bit for bit: every clean lap earns the same progress whatever its speed, and the
time term is there by config (``time_reward``).
"""

import gymnasium as gym
import pytest

import envs  # noqa: F401

EMPTY_ROAD = {"traffic": {"count": 0}}


def fixed_speed_lap(env_id: str, speed_ftps: float, config: dict) -> tuple[float, float, dict]:
    """(undiscounted return, lap time) of a lap driven up to ``speed_ftps`` at +10 ft/s^2, then held."""
    env = gym.make(env_id, config=config)
    unwrapped = env.unwrapped
    env.reset(seed=0)
    total, terminated, truncated, info = 0.0, False, False, {}
    speed = 0.0
    while not (terminated or truncated):
        command = unwrapped.encode_command(10 if speed < speed_ftps - 1e-9 else 0)
        _, reward, terminated, truncated, info = env.step(command)
        total += reward
        speed = info["speed_ftps"]
    assert truncated and not info["crashed"] and info["position_ft"] >= 3500.0
    assert speed == pytest.approx(speed_ftps)
    return total, info["lap_time_s"], info


@pytest.mark.parametrize("env_id", ["pharos-accel-v1", "pharos-multilane-v1"])
def test_a_faster_clean_lap_returns_strictly_more_on_v1(env_id):
    slow, slow_time, slow_info = fixed_speed_lap(env_id, 30.0, EMPTY_ROAD)
    fast, fast_time, fast_info = fixed_speed_lap(env_id, 60.0, EMPTY_ROAD)
    assert fast_time < slow_time
    assert fast > slow
    assert slow_info["rewards"]["time"] == 0.5  # the step's seconds
    for total, lap_time, info in ((slow, slow_time, slow_info), (fast, fast_time, fast_info)):
        assert total == pytest.approx(0.01 * info["position_ft"] - 0.02 * lap_time)  # progress x 0.01 - 0.02 / s


def test_v0_return_does_not_rank_laps_and_the_term_is_there_by_config():
    none = {"zombies": {"count": 0}}
    slow, slow_time, _ = fixed_speed_lap("pharos-accel-v0", 30.0, none)
    fast, fast_time, _ = fixed_speed_lap("pharos-accel-v0", 60.0, none)
    assert fast_time < slow_time - 50
    assert abs(fast - slow) < 1.0  # 35 + the overshoot past the segment's end, whatever the speed
    timed = {**none, "time_reward": -0.02}
    slow_t, _, _ = fixed_speed_lap("pharos-accel-v0", 30.0, timed)
    fast_t, _, _ = fixed_speed_lap("pharos-accel-v0", 60.0, timed)
    assert slow_t == pytest.approx(slow - 0.02 * slow_time)
    assert fast_t == pytest.approx(fast - 0.02 * fast_time)
    assert fast_t > slow_t


def test_a_collision_at_the_start_returns_less_than_standing_still_for_a_whole_lap():
    # the reason for -0.02 (envs.env_config.V1_TIME_REWARD): crashing never pays more than not driving
    env = gym.make("pharos-accel-v1", config=EMPTY_ROAD)
    env.reset(seed=0)
    total, truncated = 0.0, False
    while not truncated:
        _, reward, _, truncated, info = env.step(env.unwrapped.encode_command(0))
        total += reward
    assert info["lap_time_s"] == pytest.approx(300.0)
    assert total == pytest.approx(-6.0)
    assert total > -10.0  # collision_reward alone
