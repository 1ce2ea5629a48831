"""Street subsumption: the shipped configs are street_stack(), the stop-line module takes over near a
line, module rewards read the street's terms, and evaluation counts violations against good driving."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401
from lab.experiments.comparison import _good_rounds
from lab.measure.evaluation import EpisodeSummary, aggregate, good_laps, run_episode
from lab.run.experiment import load_experiment_data
from subsumption.module_rewards import ModuleReward, ModuleRewardConfig
from subsumption.stack import SubsumptionStack
from subsumption.street_layers import STOP_LINE_RANGE_FT, street_stack

CONFIGS = Path(__file__).resolve().parents[3] / "configs"


@pytest.mark.parametrize(
    ("name", "preset"),
    [("street_subsumption.yaml", "mixed"), ("street_subsumption_intersections.yaml", "intersections")],
)
def test_the_shipped_stacks_are_street_stack(name, preset):
    data = load_experiment_data(CONFIGS / name)
    env = gym.make("pharos-street-v0", config={"road": {"preset": preset}})
    assert data["env"]["config"] == {"road": {"preset": preset}}
    assert data["agent"] == street_stack(env.unwrapped.percept_names)


def test_the_monolithic_bins_are_the_stacks():
    icarus = load_experiment_data(CONFIGS / "icarus_street.yaml")["agent"]["discretizer"]
    stack = load_experiment_data(CONFIGS / "street_subsumption_intersections.yaml")["agent"]["discretizer"]
    assert icarus == stack


def test_the_stop_line_module_drives_near_a_line():
    env = gym.make(
        "pharos-street-v0",
        config={
            "road": {"segments": [{"type": "straight", "length_ft": 400}, {"type": "signal"}]},
            "traffic": None,
            "zombies": {"count": 0},
        },
    )
    agent = {k: v for k, v in street_stack(env.unwrapped.percept_names).items() if k != "algorithm"}
    stack = SubsumptionStack(env, agent, seed=0)
    assert [m.name for m in stack.modules] == ["stop_line", "acceleration"]
    obs, _ = env.reset(seed=0)
    far = obs.copy()
    near = obs.copy()
    i = env.unwrapped.percept_names.index("distance_to_stop_line")
    far[i], near[i] = STOP_LINE_RANGE_FT, STOP_LINE_RANGE_FT - 1
    assert [m.name for m in stack.modules if m.applies(far)] == ["acceleration"]
    assert [m.name for m in stack.modules if m.applies(near)] == ["stop_line", "acceleration"]


def test_module_rewards_read_violations_and_bend_speed_only_where_reported():
    reward = ModuleReward(ModuleRewardConfig(progress=0.0, speed_limit=0.0, collision=0.0))
    street = {"rewards": {"violation": 1.0, "bend_speed": 0.5}, "filter_penalties": {"longitudinal": 0, "lateral": 0}}
    highway = {"rewards": {"progress": 10.0}, "filter_penalties": {"longitudinal": 0.0, "lateral": 0.0}}
    assert reward(street) == pytest.approx(-5.0 - 2.0 * 0.5)
    assert reward(highway) == 0.0


def summary(violations):
    return EpisodeSummary(200, 30.0, True, 100.0, 3500.0, 35.0, 0.0, 0.0, 0, 0, violations)


def test_a_lap_with_a_violation_is_never_good():
    reference = [summary(0).to_dict()]
    assert good_laps([summary(0).to_dict()], reference, 0.05) == [True]
    assert good_laps([summary(1).to_dict()], reference, 0.05) == [False]
    laps, ref = np.array([[100.0, 100.0], [100.0, 100.0]]), np.array([100.0, 100.0])
    assert _good_rounds(laps, ref, 0.05, np.array([[0, 1], [0, 0]])).tolist() == [False, True]
    assert _good_rounds(laps, ref, 0.05).tolist() == [True, True]


def test_violations_are_counted_per_lap_only_on_an_env_with_rules():
    assert "violations" not in summary(None).to_dict()
    assert "violations_per_lap" not in aggregate([summary(None)])
    assert aggregate([summary(0), summary(2)])["violations_per_lap"] == 1.0

    class RedRunner:
        def predict(self, obs, state=None, episode_start=None, deterministic=True):
            return 6, None  # +20 ft/s^2 through every light

    env = gym.make(
        "pharos-street-v0",
        config={
            "road": {
                "segments": [
                    {"type": "straight", "length_ft": 100},
                    {"type": "signal", "green_s": 1, "yellow_s": 1, "red_s": 100, "offset_s": 2},
                ]
            },
            "traffic": None,
            "zombies": {"count": 0},
        },
    )
    lap = run_episode(RedRunner(), env, seed=0)
    assert lap.violations == 1 and lap.lap_completed
    highway = run_episode(RedRunner(), gym.make("pharos-accel-v0", config={"zombies": {"count": 0}}), seed=0)
    assert highway.violations is None
