"""The rule-based expert (highway-env's IDM + MOBIL through the discrete commands) drives well."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.callbacks import BaseCallback

import envs  # noqa: F401
from baselines.expert_driver import ExpertDriver
from baselines.rule_based import RuleBasedDriver
from baselines.rule_based_config import RuleBasedConfig
from envs.acceleration_task import SLOWER_LEADER_CONFIG
from icarus_common.errors import ConfigError, UserError
from lab.run.experiment import validate_experiment
from lab.run.training import train
from lab.run.trajectory_log import read_trajectory


class Recorder(BaseCallback):
    def __init__(self):
        super().__init__()
        self.infos, self.dones, self.obs = [], [], []

    def _on_step(self) -> bool:
        self.infos.append(self.locals["infos"][0])
        self.dones.append(bool(self.locals["dones"][0]))
        self.obs.append(self.locals["new_obs"][0])
        return True


def drive(env_id, config, steps, seed=0):
    env = gym.make(env_id, config=config)
    recorder = Recorder()
    agent = RuleBasedDriver(env, seed=seed).learn(steps, callback=recorder)
    assert agent.num_timesteps == steps
    return recorder


@pytest.mark.parametrize(
    ("acceleration", "speed", "expected"),
    [
        (7.0, 30.0, 5.0),  # closest command
        (7.5, 30.0, 5.0),  # a tie goes to the gentler command
        (30.0, 0.0, 20.0),  # beyond the command set: the largest
        (3.0, 65.0, 0.0),  # +5 would end the interval at 67.5 > 66
        (20.0, 60.0, 10.0),  # +20 and +10... +10 ends at 65 <= 66, +20 at 70
        (-3.0, 0.0, 0.0),  # never brake at a standstill (the filter would refuse it)
        (-30.0, 10.0, -20.0),
        (0.0, 80.0, -20.0),  # above the limit by more than any braking can fix: brake hardest
    ],
)
def test_the_command_is_the_closest_one_that_keeps_the_speed_under_the_limit(acceleration, speed, expected):
    assert ExpertDriver.closest_command(acceleration, speed, 66.0, 0.5) == expected


def test_on_the_acceleration_task_it_settles_at_the_limit_without_exceeding_it_and_never_collides():
    record = drive("pharos-accel-v0", {}, 4 * 112)
    speeds = np.array([i["speed_ftps"] for i in record.infos])
    assert not any(i["crashed"] for i in record.infos) and not any(i["filtered"] for i in record.infos)
    assert speeds.max() <= 66.0
    lap_ends = [k for k, d in enumerate(record.dones) if d]
    assert lap_ends == [111, 223, 335, 447]  # every lap: 112 decisions = 56 s
    first_lap = speeds[:112]
    at_65 = np.isclose(first_lap, 65.0)
    settled = int(np.argmax(at_65))
    assert 0 < settled <= 8 and np.all(at_65[settled:])  # 65 ft/s: the best the 2.5 ft/s steps allow
    assert [i["acceleration_ftps2"] for i in record.infos[:3]] == [20.0, 20.0, 20.0]  # IDM from rest: full throttle


def test_behind_a_slower_leader_it_follows_at_a_safe_gap_and_never_collides_over_several_laps():
    record = drive("pharos-accel-v0", SLOWER_LEADER_CONFIG, 5 * 164)
    assert sum(record.dones) >= 4
    assert not any(i["crashed"] for i in record.infos)
    assert max(i["speed_ftps"] for i in record.infos) <= 66.0
    gaps = np.array([o[1] for o in record.obs])
    speeds = np.array([o[0] for o in record.obs])
    following = (gaps < 200) & (speeds > 30)
    assert following.sum() > 50  # it does catch up with the 40 ft/s leader ...
    assert gaps[following].min() > 30  # ... and keeps its distance (IDM: s0 16 ft + 1.5 s headway)
    assert abs(np.median(speeds[following]) - 40.0) <= 5.0


def test_on_multilane_it_changes_lanes_past_a_slow_zombie(tmp_path):
    slow_zombie = {"zombies": {"count": 1, "first_position_ft": 300.0, "desired_speeds_ftps": [40.0]}}
    config = validate_experiment(
        {
            "name": "rb",
            "env": {"id": "pharos-multilane-v0", "config": slow_zombie},
            "agent": {"algorithm": "rule_based"},
            "budget": {"laps": 1},
            "output": {"checkpoint_interval": 0, "plot": False},
        }
    )
    train(config, tmp_path / "run", progress=False)
    t = read_trajectory(tmp_path / "run")
    lane = t["lane"]
    assert lane[0] == 2  # starts in the rightmost lane, behind the zombie
    changes = [(int(s), c) for s, c in zip(t["step"], t["lane_change"]) if c != "keep"]
    assert changes and changes[0][1] == "left" and changes[0][0] < 20  # out of the zombie's lane early
    # Where the zombie would be (40 ft/s from 300 ft), the robot is ahead of it and in another lane while passing.
    zombie_ft = 300.0 + 40.0 * t["step"] * 0.5
    alongside = np.abs(t["position_ft"] - zombie_ft) < 30
    assert alongside.any() and np.all(lane[alongside] != 2)
    assert t["position_ft"][-1] >= 3500 and t["crashed"].sum() == 0 and t["filtered"].sum() == 0
    assert t["step"][-1] <= 115  # a 40 ft/s leader followed would take ~170 decisions


def test_evaluation_during_training_drives_the_evaluation_env_and_writes_evaluations(tmp_path):
    config = validate_experiment(
        {
            "name": "rb",
            "env": {"id": "pharos-multilane-v0"},
            "agent": {"algorithm": "rule_based"},
            "budget": {"timesteps": 200},
            "evaluation": {"interval": 100, "episodes": 1},
            "output": {"checkpoint_interval": 100, "plot": False},
        }
    )
    result = train(config, tmp_path / "run", progress=False)
    with np.load(tmp_path / "run" / "evaluations.npz") as e:
        assert e["timesteps"].tolist() == [100, 200]
        assert e["lap_times"].tolist() == [[56.0], [56.0]]
    assert result.num_timesteps == 200 and (tmp_path / "run" / "checkpoints" / "model_200_steps.json").is_file()


def test_predict_answers_for_the_env_it_perceives_and_refuses_an_observation_from_another():
    a, b = gym.make("pharos-accel-v0"), gym.make("pharos-accel-v0")
    agent = RuleBasedDriver(a)
    obs_a, _ = a.reset(seed=0)
    for _ in range(10):
        obs_a, *_ = a.step(agent.predict(obs_a)[0])
    obs_b, _ = b.reset(seed=0)
    with pytest.raises(ValueError, match="perceive_through"):
        agent.predict(obs_b)
    agent.perceive_through(b)
    assert agent.predict(obs_b)[0] == a.unwrapped.encode_command(20.0)
    with pytest.raises(ValueError, match="one observation"):
        agent.predict(np.stack([obs_b, obs_b]))


def test_save_and_load_round_trip_and_bad_files_are_user_errors(tmp_path):
    env = gym.make("pharos-accel-v0")
    agent = RuleBasedDriver(env, RuleBasedConfig(time_headway_s=2.0), seed=4).learn(30)
    agent.save(tmp_path / "m.json")
    loaded = RuleBasedDriver.load(tmp_path / "m.json", env)
    assert loaded.config == agent.config and loaded.num_timesteps == 30 and loaded.seed == 4
    (tmp_path / "bad.json").write_text("{not json")
    with pytest.raises(UserError, match="not a rule_based driver file"):
        RuleBasedDriver.load(tmp_path / "bad.json", env)
    (tmp_path / "other.json").write_text('{"format": "icarus-rule-based", "version": 1, "config": {"headway": 1}}')
    with pytest.raises(ConfigError, match="config.headway is an unknown key"):
        RuleBasedDriver.load(tmp_path / "other.json", env)


def test_it_needs_a_local_pharos_env():
    with pytest.raises(UserError, match="needs a local Pharos/R env"):
        RuleBasedDriver(gym.make("CartPole-v1"))


def test_an_unknown_rule_based_key_is_a_config_error():
    with pytest.raises(ConfigError) as error:
        validate_experiment(
            {"name": "rb", "agent": {"algorithm": "rule_based", "headway_s": 1.0}, "budget": {"laps": 1}},
            check_env=False,
        )
    assert error.value.key == "agent.headway_s" and "time_headway_s" in str(error.value)
