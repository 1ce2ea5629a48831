"""Regression tests for the issue 17 items fixed before this suite (env side: items 2, 4, 5, 12;
logs: item 8), written against the audit's own inputs."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401 - registers the Pharos/R ids
from lab.run.run_folder import RunFolder
from lab.run.trajectory_log import TrajectoryWriter, read_trajectory


@pytest.mark.parametrize(
    ("config", "key"),
    [
        ({"policy_frequency": 1e-300}, "policy_frequency"),  # 1e301 frames per step: used to hang
        ({"policy_frequency": 0}, "policy_frequency"),
        ({"simulation_frequency": 10**9}, "simulation_frequency"),
        ({"max_lap_time_s": 1e300}, "max_lap_time_s"),
        ({"max_lap_time_s": float("nan")}, "max_lap_time_s"),
        ({"scaling": float("nan")}, "scaling"),
        ({"zombies": {"count": 10**6}}, "zombies.count"),
    ],
)
def test_work_per_step_is_bounded_at_construction(config, key):
    with pytest.raises(ValueError) as caught:
        gym.make("pharos-accel-v0", config=config)
    assert str(caught.value).startswith(f"{key} ") and "\n" not in str(caught.value)


def test_an_infinite_action_is_a_value_error():
    env = gym.make("pharos-accel-v0")
    env.reset(seed=0)
    for action in (float("inf"), float("-inf"), float("nan"), 10**30):
        with pytest.raises(ValueError):
            env.unwrapped.step(action)
    env.close()


def test_stepping_past_the_end_of_a_lap_raises_reset_needed():
    env = gym.make("pharos-accel-v0").unwrapped  # no TimeLimit/OrderEnforcing: the env's own rule
    env.reset(seed=0)
    full = len(env.accelerations_ftps2) - 1
    done = False
    while not done:
        _, _, terminated, truncated, info = env.step(full)
        done = terminated or truncated
    position = info["position_ft"]
    with pytest.raises(gym.error.ResetNeeded):
        env.step(full)
    assert position <= env.segment_length_ft + 100  # it did not drive on past the segment's end
    env.reset(seed=1)
    env.step(full)


def test_numpy_scalars_are_treated_like_python_numbers():
    env = gym.make("pharos-accel-v0", config={"zombies": {"count": np.int64(2), "spacing_ft": np.float64(900.0)}})
    assert env.unwrapped.config["zombies"]["count"] == 2
    env.close()


def test_the_logged_distance_round_trips_exactly_and_never_decreases(tmp_path):
    """Item 8: ``%.6g`` gave 10 ft resolution past 10^6 ft (``1638961`` then ``1.63896e+06``)."""
    run = RunFolder(tmp_path / "run")
    run.path.mkdir()
    writer = TrajectoryWriter(run.trajectory)
    writer.state.cumulative_distance_ft = 1638960.0
    rng = np.random.default_rng(8)
    positions = np.cumsum(rng.uniform(0.01, 3.3, size=3000))
    expected = []
    for step, position in enumerate(positions, start=1):
        writer.write(step, 3, 0.1, False, {"position_ft": float(position), "rewards": {"progress": 0.1}})
        expected.append(writer.state.cumulative_distance_ft)
    writer.close()
    logged = read_trajectory(run.path)["cumulative_distance_ft"]
    assert logged.tolist() == expected  # exact, not rounded
    assert np.all(np.diff(logged) > 0)
    assert logged[-1] > 1638960.0 + 1000 and math.isfinite(logged[-1])
    # a resume restores the exact last value
    assert run.truncate_to_step(len(positions)).cumulative_distance_ft == expected[-1]
