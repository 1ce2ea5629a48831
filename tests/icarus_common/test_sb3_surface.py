"""The non-SB3 agents behave as SB3 algorithms: VecEnvs, SB3's callbacks, logger and TensorBoard."""

from __future__ import annotations

import csv

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.callbacks import (
    BaseCallback,
    CheckpointCallback,
    EvalCallback,
    StopTrainingOnRewardThreshold,
)
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.logger import configure
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv

import envs  # noqa: F401
from baselines.rule_based import RuleBasedDriver
from icarus import Icarus
from subsumption.stack import SubsumptionStack

ACCEL_BINS = {"speed": {"low": -1.25, "high": 121.25, "bins": 49}, "gap_ahead": [0, 25, 50, 100, 200, 350, 499.9, 501]}


def lake(slippery: bool = False) -> gym.Env:
    return gym.make("FrozenLake-v1", is_slippery=slippery)


def accel_agent(env, **kwargs) -> Icarus:
    return Icarus(env, alpha=0.5, discretizer=ACCEL_BINS, seed=3, **kwargs)


def test_a_plain_env_is_wrapped_and_get_env_is_the_vec_env():
    model = Icarus(lake(), seed=0)
    assert isinstance(model.get_env(), DummyVecEnv) and model.n_envs == 1
    assert model.get_vec_normalize_env() is None
    # SB3's getting-started loop.
    model.learn(2000)
    vec_env = model.get_env()
    obs = vec_env.reset()
    reached = 0.0
    for _ in range(200):
        action, _state = model.predict(obs, deterministic=True)
        obs, rewards, _dones, _info = vec_env.step(action)
        reached += float(rewards.sum())
    assert reached > 0  # the greedy policy reaches the goal of the non-slippery lake


def test_make_vec_env_works_and_gives_the_plain_envs_q_table():
    plain = accel_agent(gym.make("pharos-accel-v0")).learn(1500)
    vectorised = accel_agent(make_vec_env("pharos-accel-v0", n_envs=1)).learn(1500)
    np.testing.assert_array_equal(plain.q_table.to_array(), vectorised.q_table.to_array())
    assert vectorised.interface.discretizer.percept_names == ("speed", "gap_ahead")


class Transitions(BaseCallback):
    """Records every sub-env transition the way SB3's off-policy loop exposes it."""

    def __init__(self) -> None:
        super().__init__()
        self.seen = []

    def _on_step(self) -> bool:
        loc = self.locals
        for i, done in enumerate(loc["dones"]):
            info = loc["infos"][i]
            next_obs = info["terminal_observation"] if done else loc["new_obs"][i]
            truncated = bool(info.get("TimeLimit.truncated", False))
            self.seen.append((loc["obs"][i], loc["actions"][i], loc["rewards"][i], next_obs, done and not truncated))
        return True


def test_several_sub_envs_are_learned_in_order_with_the_ordinary_update():
    vec_env = DummyVecEnv([lambda: lake(slippery=True) for _ in range(3)])
    record = Transitions()
    model = Icarus(vec_env, seed=5).learn(900, callback=record)
    assert model.num_timesteps == 900 and len(record.seen) == 900
    replay = Icarus(lake(slippery=True), seed=5)
    for obs, action, reward, next_obs, terminated in record.seen:
        replay.observe(obs, action, reward, next_obs, terminated, False)
    np.testing.assert_array_equal(model.q_table.to_array(), replay.q_table.to_array())


def test_eval_callback_and_stop_on_reward_threshold():
    stop = StopTrainingOnRewardThreshold(reward_threshold=0.99, verbose=0)
    evaluation = EvalCallback(Monitor(lake()), callback_on_new_best=stop, eval_freq=200, n_eval_episodes=3, verbose=0)
    model = Icarus(lake(), seed=1)
    model.learn(20000, callback=evaluation)
    assert evaluation.best_mean_reward == pytest.approx(1.0)
    assert model.num_timesteps < 20000  # stopped at the threshold


def test_evaluate_policy_runs_on_every_non_sb3_agent():
    mean, _ = evaluate_policy(Icarus(lake(), seed=0).learn(3000), Monitor(lake()), n_eval_episodes=2)
    assert mean == pytest.approx(1.0)
    driver = RuleBasedDriver(gym.make("pharos-accel-v0"))
    vec_eval = DummyVecEnv([lambda: Monitor(gym.make("pharos-accel-v0"))])
    driver.perceive_through(vec_eval)  # the driver reads the simulator it is evaluated on
    mean, _ = evaluate_policy(driver, vec_eval, n_eval_episodes=1)
    assert mean > 30  # a finished lap: 35 of progress, no penalties
    stack = SubsumptionStack(gym.make("pharos-multilane-v0"), seed=0)
    rewards, lengths = evaluate_policy(
        stack, Monitor(gym.make("pharos-multilane-v0")), n_eval_episodes=1, return_episode_rewards=True
    )
    assert len(rewards) == 1 and lengths[0] > 0


def test_checkpoint_callback_files_load_back(tmp_path):
    model = Icarus(lake(), seed=2)
    model.learn(300, callback=CheckpointCallback(save_freq=100, save_path=str(tmp_path), name_prefix="icarus"))
    saved = sorted(p.name for p in tmp_path.iterdir())
    assert saved == ["icarus_100_steps.zip", "icarus_200_steps.zip", "icarus_300_steps.zip"]
    loaded = Icarus.load(tmp_path / "icarus_300_steps.zip")
    np.testing.assert_array_equal(loaded.q_table.to_array(), model.q_table.to_array())
    assert loaded.num_timesteps == 300


def read_progress(folder) -> list[dict[str, str]]:
    with open(folder / "progress.csv", newline="") as handle:
        return list(csv.DictReader(handle))


@pytest.mark.parametrize(
    "make",
    [
        lambda: accel_agent(gym.make("pharos-accel-v0")),
        lambda: RuleBasedDriver(gym.make("pharos-accel-v0"), seed=0),
        lambda: SubsumptionStack(gym.make("pharos-multilane-v0"), seed=0),
    ],
    ids=["icarus", "rule_based", "subsumption"],
)
def test_a_csv_logger_records_rollout_train_and_time(tmp_path, make):
    model = make()
    model.set_logger(configure(str(tmp_path), ["csv"]))
    model.learn(1500, log_interval=1)
    rows = read_progress(tmp_path)
    assert rows, "nothing recorded"
    last = rows[-1]
    for key in (
        "rollout/ep_rew_mean",
        "rollout/ep_len_mean",
        "rollout/lap_time_mean",
        "time/fps",
        "time/total_timesteps",
    ):
        assert last[key] != "", key
    assert float(last["rollout/lap_time_mean"]) > 40  # seconds per lap (the best is about 56 s)
    if isinstance(model, Icarus):
        for key in ("train/epsilon", "train/num_updates", "train/queue_length"):
            assert last[key] != "", key
        assert float(last["train/epsilon"]) == 0.1


def test_lap_times_are_recorded_only_for_envs_with_a_lap_rule(tmp_path):
    """FrozenLake has no ``lap_completed``: its episodes are not laps, so no lap time is logged."""
    model = Icarus(lake(), seed=0)
    model.set_logger(configure(str(tmp_path), ["csv"]))
    model.learn(400, log_interval=1)
    rows = read_progress(tmp_path)
    assert rows and "rollout/ep_len_mean" in rows[-1]
    assert all(row.get("rollout/lap_time_mean", "") == "" for row in rows)


def test_verbose_prints_the_logger_table(capsys):
    Icarus(lake(), seed=0, verbose=1).learn(400, log_interval=10)
    out = capsys.readouterr().out
    assert "rollout/" in out and "ep_len_mean" in out and "train/" in out


def test_tensorboard_log_writes_event_files(tmp_path):
    Icarus(lake(), seed=0, tensorboard_log=str(tmp_path)).learn(500, tb_log_name="lake")
    events = list((tmp_path / "lake_1").glob("events.out.tfevents.*"))
    assert len(events) == 1 and events[0].stat().st_size > 0


def test_bad_surface_arguments_are_refused():
    with pytest.raises(ValueError, match=r"verbose must be an integer >= 0 \(0 silent, 1 info, 2 debug\), got -1"):
        Icarus(lake(), verbose=-1)
    with pytest.raises(ValueError, match=r"a subsumption stack learns from one env \(n_envs=1\), got 2"):
        SubsumptionStack(make_vec_env("pharos-multilane-v0", n_envs=2))
    from icarus_common.errors import UserError

    with pytest.raises(UserError, match="the rule_based driver reads one simulator: give it one env, not 2"):
        RuleBasedDriver(make_vec_env("pharos-accel-v0", n_envs=2))
    assert isinstance(Icarus(lake()).get_env(), VecEnv)
