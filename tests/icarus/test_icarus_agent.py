"""The SB3-style surface: arguments, config, callbacks, determinism, continuing to learn."""

from __future__ import annotations

import inspect

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces
from stable_baselines3.common.callbacks import BaseCallback

from icarus import Icarus
from icarus.config import IcarusConfig
from icarus_common.errors import ConfigError


def frozen_lake(slippery: bool = True) -> gym.Env:
    return gym.make("FrozenLake-v1", is_slippery=slippery)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"alpha": 0.0}, "alpha must be in (0, 1], got 0.0"),
        ({"alpha": 1.5}, "alpha must be in (0, 1], got 1.5"),
        ({"gamma": -0.1}, "gamma must be in [0, 1], got -0.1"),
        ({"gamma": 1.01}, "gamma must be in [0, 1], got 1.01"),
        ({"epsilon": 2}, "epsilon must be in [0, 1], got 2"),
        ({"planning": "mcts"}, "planning must be one of 'prioritized_sweeping', 'dyna', 'none', got 'mcts'"),
        ({"planning_limit": -1}, "planning_limit must be an integer >= 0, got -1"),
        ({"planning_limit": 2.5}, "planning_limit must be an integer >= 0, got 2.5"),
        ({"delta": -1e-3}, "delta must be >= 0, got -0.001"),
        ({"model": "gaussian"}, "model must be one of 'deterministic', 'counts', got 'gaussian'"),
        ({"seed": -3}, "seed must be None or an integer >= 0, got -3"),
        ({"alpha": "0.1"}, "alpha must be a number, got '0.1'"),
        ({"gamma": float("nan")}, "gamma must be finite, got nan"),
    ],
)
def test_bad_hyperparameters_say_what_is_allowed(kwargs, message):
    with pytest.raises(ValueError) as error:
        Icarus(frozen_lake(), **kwargs)
    assert str(error.value) == message


class BoxEnv(gym.Env):
    """Two named percepts; reward = the action; every 5th step truncates (a lap)."""

    percept_names = ("speed", "gap_ahead")

    def __init__(self, n_actions: int = 3, continuous_actions: bool = False) -> None:
        self.observation_space = spaces.Box(low=0.0, high=100.0, shape=(2,), dtype=np.float32)
        self.action_space = spaces.Box(-1, 1, shape=(1,)) if continuous_actions else spaces.Discrete(n_actions)
        self.t = 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.t = 0
        return self._obs(), {}

    def _obs(self):
        return np.array([10.0 * (self.t % 5), self.np_random.uniform(0, 100)], dtype=np.float32)

    def step(self, action):
        self.t += 1
        return self._obs(), float(action), False, self.t % 5 == 0, {"lap_time_s": float(self.t)}


def test_a_box_observation_without_a_discretizer_is_refused():
    with pytest.raises(ValueError) as error:
        Icarus(BoxEnv())
    assert str(error.value) == (
        "a Box observation needs a discretizer: map some of the percepts (speed, gap_ahead) to bin edges "
        "[e0, e1, ...] or {low: ..., high: ..., bins: ...}"
    )


def test_a_continuous_action_space_is_refused():
    with pytest.raises(ValueError, match=r"^Icarus needs a Discrete action space \(a finite set of commands"):
        Icarus(BoxEnv(continuous_actions=True), discretizer={"speed": [0, 50, 100]})


def test_a_discretizer_for_discrete_observations_is_refused():
    with pytest.raises(ValueError, match="discretizer is only for Box observations"):
        Icarus(frozen_lake(), discretizer={"0": [0, 1]})


def test_config_defaults_are_the_constructors():
    parameters = inspect.signature(Icarus).parameters
    for name, field in IcarusConfig.model_fields.items():
        assert parameters[name].default == field.default, name
    assert set(IcarusConfig.model_fields) == set(parameters) - {"policy", "env", "seed", "verbose", "tensorboard_log"}


def test_from_config_builds_the_agent_with_discretizer_specs():
    agent = Icarus.from_config(
        {"alpha": 0.5, "planning": "dyna", "discretizer": {"gap_ahead": {"low": 0, "high": 100, "bins": 4}}},
        BoxEnv(),
        seed=4,
    )
    assert (agent.alpha, agent.planning, agent.seed) == (0.5, "dyna", 4)
    assert agent.discretizer.to_spec() == {"gap_ahead": [0.0, 25.0, 50.0, 75.0, 100.0]}
    assert agent.q_table.n_states == 4


@pytest.mark.parametrize(
    ("config", "message"),
    [
        ({"alpha": 2}, "exp.yaml: agent.alpha: Input should be less than or equal to 1 (got 2)"),
        (
            {"planing": "dyna"},
            "exp.yaml: agent.planing: unknown key (did you mean 'planning'?); allowed keys: "
            "alpha, bias_from_past_experience, delta, discretizer, epsilon, gamma, initial_q, learning_rate_schedule, "
            "model, planning, planning_limit, untried_actions",
        ),
        (
            {"discretizer": {"speed": [0, 10, 5]}},
            "exp.yaml: agent.discretizer: Value error, percept 'speed': bin edges must be strictly increasing, "
            "got [0.0, 10.0, 5.0]",
        ),
        (
            {"discretizer": {"speed": {"low": 0, "high": 10, "bins": 0}}},
            "exp.yaml: agent.discretizer.speed.uniform.bins: Input should be greater than or equal to 1 (got 0)",
        ),
        (
            {"discretizer": {"speed": {"low": 0, "hi": 10, "bins": 2}}},
            "exp.yaml: agent.discretizer.speed.uniform.high: Field required",
        ),
    ],
)
def test_from_config_reports_the_bad_key(config, message):
    with pytest.raises(ConfigError) as error:
        Icarus.from_config(config, BoxEnv(), source="exp.yaml")
    assert str(error.value).startswith(message)


def test_from_config_names_an_unknown_percept():
    with pytest.raises(ValueError) as error:
        Icarus.from_config({"discretizer": {"sped": [0, 1]}}, BoxEnv())
    assert (
        str(error.value) == "discretizer names unknown percept 'sped'; the environment's percepts are: speed, gap_ahead"
    )


class Recorder(BaseCallback):
    def __init__(self, stop_at: int | None = None) -> None:
        super().__init__()
        self.stop_at = stop_at
        self.seen = []
        self.started = self.ended = 0

    def _on_training_start(self) -> None:
        self.started += 1
        self.total = self.locals["total_timesteps"]

    def _on_step(self) -> bool:
        loc = self.locals
        assert loc["rewards"].shape == loc["dones"].shape == loc["actions"].shape == (1,)
        assert loc["new_obs"].shape == (1, 2)
        self.seen.append(
            (
                self.model.num_timesteps,
                loc["infos"][0]["lap_time_s"],
                bool(loc["dones"][0]),
                float(loc["rewards"][0]),
                int(loc["actions"][0]),
            )
        )
        return self.stop_at is None or self.model.num_timesteps < self.stop_at

    def _on_training_end(self) -> None:
        self.ended += 1


def test_callbacks_see_sb3_locals_and_counters_incremented_before_on_step():
    agent = Icarus(BoxEnv(), discretizer={"speed": [0, 25, 50]}, seed=0)
    recorder = Recorder()
    agent.learn(12, callback=recorder)
    assert recorder.started == recorder.ended == 1 and recorder.total == 12
    assert [s[0] for s in recorder.seen] == list(range(1, 13))
    # lap_time_s restarts after each truncation: the env was reset and learning went on
    assert [s[1] for s in recorder.seen] == [1, 2, 3, 4, 5, 1, 2, 3, 4, 5, 1, 2]
    assert [s[2] for s in recorder.seen] == [t % 5 == 0 for t in range(1, 13)]
    assert all(r == a for _, _, _, r, a in recorder.seen)  # reward = action in BoxEnv
    assert recorder.model is agent and recorder.training_env is agent.get_env()


def test_a_callback_returning_false_stops_learning():
    agent = Icarus(BoxEnv(), discretizer={"speed": [0, 25, 50]}, seed=0)
    recorder = Recorder(stop_at=7)
    assert agent.learn(100, callback=recorder) is agent
    assert agent.num_timesteps == 7 and recorder.ended == 1


def test_function_and_list_callbacks_are_converted():
    agent = Icarus(BoxEnv(), discretizer={"speed": [0, 25, 50]}, seed=0)
    calls = []
    agent.learn(
        5, callback=lambda local, glob: calls.append(local["self"].num_timesteps) or local["self"].num_timesteps < 3
    )
    assert calls == [1, 2, 3]
    first, second = Recorder(), Recorder(stop_at=2)
    agent.learn(5, callback=[first, second])
    assert len(first.seen) == len(second.seen) == 2


def test_same_seed_same_env_seed_gives_the_same_q_table():
    # Slippery FrozenLake: the environment's randomness, the policy's and Dyna's all matter.
    tables = []
    for _ in range(2):
        agent = Icarus(frozen_lake(), planning="dyna", planning_limit=5, model="counts", seed=123)
        agent.learn(3000)
        tables.append(agent.q_table.to_array())
    np.testing.assert_array_equal(tables[0], tables[1])
    other = Icarus(frozen_lake(), planning="dyna", planning_limit=5, model="counts", seed=124).learn(3000)
    assert not np.array_equal(tables[0], other.q_table.to_array())


def test_learning_in_two_calls_continues_like_one_call():
    one = Icarus(frozen_lake(), seed=9).learn(2000)
    two = Icarus(frozen_lake(), seed=9).learn(1200)
    two.learn(800, reset_num_timesteps=False)
    assert two.num_timesteps == 2000 and two.num_updates == one.num_updates
    np.testing.assert_array_equal(one.q_table.to_array(), two.q_table.to_array())


def test_learn_again_keeps_the_table_and_restarts_the_counter():
    agent = Icarus(frozen_lake(slippery=False), alpha=1.0, seed=2).learn(500)
    before = agent.q_table.to_array()
    agent.learn(10)
    assert agent.num_timesteps == 10
    assert np.all(agent.q_table.to_array()[before != 0] != 0)


def test_observe_is_the_update_learn_makes():
    # Drive a second agent by hand with the first one's steps: identical tables.
    recorded = []

    class Tap(BaseCallback):
        def _on_step(self) -> bool:
            return True

    env = frozen_lake()
    learner = Icarus(env, seed=5)
    original_step = env.step
    last = {}

    def step(action):
        result = original_step(action)
        recorded.append((last.get("obs"), int(action), *result[:4]))
        last["obs"] = result[0] if not (result[2] or result[3]) else None
        return result

    original_reset = env.reset

    def reset(**kwargs):
        obs, info = original_reset(**kwargs)
        last["obs"] = obs
        return obs, info

    env.step, env.reset = step, reset
    learner.learn(1500, callback=Tap())
    follower = Icarus(frozen_lake(), seed=5)
    for obs, action, new_obs, reward, terminated, truncated in recorded:
        follower.observe(obs, action, reward, new_obs, terminated, truncated)
    np.testing.assert_array_equal(learner.q_table.to_array(), follower.q_table.to_array())
    assert follower.num_timesteps == 1500 and follower.num_updates == learner.num_updates


def test_observe_refuses_bad_values():
    agent = Icarus(frozen_lake(), seed=0)
    with pytest.raises(ValueError, match="reward must be a finite number, got nan"):
        agent.observe(0, 1, float("nan"), 1, False, False)
    with pytest.raises(ValueError, match=r"action 4 is outside Discrete\(4\)"):
        agent.observe(0, 4, 0.0, 1, False, False)
    with pytest.raises(ValueError, match=r"observation 16 is outside Discrete\(16\)"):
        agent.observe(0, 1, 0.0, 16, False, False)


def test_learn_refuses_bad_total_timesteps_and_a_missing_env(tmp_path):
    agent = Icarus(frozen_lake(), seed=0)
    with pytest.raises(ValueError, match=r"total_timesteps must be an integer >= 0, got -5"):
        agent.learn(-5)
    agent.save(tmp_path / "a.npz")
    loaded = Icarus.load(tmp_path / "a.npz")
    with pytest.raises(ValueError, match=r"no environment to learn on: pass env to Icarus.load\(path, env\)"):
        loaded.learn(10)


def test_progress_bar_counts_the_steps(capsys):
    agent = Icarus(frozen_lake(), seed=0)
    agent.learn(50, progress_bar=True)  # SB3's own ProgressBarCallback (rich, on stdout)
    captured = capsys.readouterr()
    assert "50/50" in captured.out + captured.err
