"""The learner settings against hand-computed Q-values: ``initial_q``, ``untried_actions``,
``learning_rate_schedule``, and the counts model's expected backups, on tiny MDPs written here.

Every expected value below is worked out by hand in the comments (gamma 0.5 and alpha 0.5 keep the
arithmetic exact in binary floating point, so most comparisons are exact).
"""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces
from stable_baselines3.common.callbacks import BaseCallback

from icarus import Icarus
from icarus.save_file import read_agent_file, write_agent_file
from icarus_common.errors import ConfigError


class Chain(gym.Env):
    """0 --(reward 1)--> 1 --(reward 8, terminates)--> 2; one action."""

    observation_space = spaces.Discrete(3)
    action_space = spaces.Discrete(1)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.state = 0
        return 0, {}

    def step(self, action):
        if self.state == 0:
            self.state = 1
            return 1, 1.0, False, False, {}
        return 2, 8.0, True, False, {}


class Bandit(gym.Env):
    """One state; every step ends the episode with the next reward of a fixed cycle."""

    observation_space = spaces.Discrete(2)  # 1: the end

    def __init__(self, rewards=(0.0,), n_actions: int = 1) -> None:
        self.action_space = spaces.Discrete(n_actions)
        self.rewards = list(rewards)
        self.steps = 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return 0, {}

    def step(self, action):
        reward = self.rewards[self.steps % len(self.rewards)]
        self.steps += 1
        return 1, reward, True, False, {}


class Split(gym.Env):
    """From 0 (one action): to 1 with reward 2 on tries 1-3 of every 4, to 2 with reward 0 on try 4;
    1 ends with reward 8, 2 ends with reward -4. A stochastic MDP whose draws are known in advance."""

    observation_space = spaces.Discrete(4)  # 3: the end
    action_space = spaces.Discrete(1)

    def __init__(self) -> None:
        self.tries = 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.state = 0
        return 0, {}

    def step(self, action):
        if self.state == 0:
            self.tries += 1
            self.state = 2 if self.tries % 4 == 0 else 1
            return self.state, 0.0 if self.state == 2 else 2.0, False, False, {}
        return 3, 8.0 if self.state == 1 else -4.0, True, False, {}


class QAfterEachStep(BaseCallback):
    """Records the Q-table after every real step of ``learn``."""

    def __init__(self) -> None:
        super().__init__()
        self.tables: list[np.ndarray] = []

    def _on_step(self) -> bool:
        self.tables.append(self.model.q_table.to_array())
        return True


class Spaces(gym.Env):
    def __init__(self, n_states: int, n_actions: int) -> None:
        self.observation_space = spaces.Discrete(n_states)
        self.action_space = spaces.Discrete(n_actions)


# initial_q -----------------------------------------------------------------------------------
def test_initial_q_is_where_every_q_and_v_starts():
    agent = Icarus(Spaces(3, 2), initial_q=2.5, seed=0)
    assert agent.q_table.values == [2.5] * 6
    assert agent.q_table.state_values == [2.5] * 3
    assert Icarus(Spaces(3, 2), seed=0).q_table.values == [0.0] * 6  # Figure 1, step 1


@pytest.mark.parametrize(
    ("initial_q", "expected"),
    [
        # initial_q 4 (prioritized sweeping, alpha 0.5, gamma 0.5):
        # 1: (0)->1, r 1: target 1 + .5 * V(1)=4 -> 3; Q(0) = 4 + .5 (3 - 4) = 3.5
        # 2: (1)->end, r 8: Q(1) = 4 + .5 (8 - 4) = 6; predecessor 0: target 1 + 3 = 4, Q(0) = 3.75
        # 3: (0)->1: target 4, Q(0) = 3.75 + .5 * .25 = 3.875
        # 4: (1)->end: Q(1) = 6 + 1 = 7; predecessor 0: target 4.5, Q(0) = 3.875 + .3125 = 4.1875
        # State 2 is never acted in: it keeps 4.
        (4.0, [[4.1875], [7.0], [4.0]]),
        # initial_q 0: Q(0) = .5; Q(1) = 4, Q(0) = .5 + .5 * 2.5 = 1.75; Q(0) = 1.75 + .625 = 2.375;
        # Q(1) = 6, Q(0) = 2.375 + .5 (4 - 2.375) = 3.1875
        (0.0, [[3.1875], [6.0], [0.0]]),
    ],
)
def test_initial_q_on_a_chain_by_hand(initial_q, expected):
    agent = Icarus(Chain(), alpha=0.5, gamma=0.5, initial_q=initial_q, seed=0).learn(4)
    assert agent.q_table.to_array().tolist() == expected
    assert agent.q_table.state_values == [row[0] for row in expected]


def test_v_stays_the_row_maximum_with_initial_q():
    # Two actions starting at 5; lowering the one tried leaves V at the untried action's 5, lowering
    # both brings V down (planning none, alpha .5: 5 + .5 (-10 - 5) = -2.5).
    agent = Icarus(Spaces(2, 2), alpha=0.5, gamma=0.5, planning="none", initial_q=5.0, seed=0)
    agent.observe(0, 0, -10.0, 1, True, False)
    assert agent.q_table.row(0) == [-2.5, 5.0] and agent.q_table.state_values == [5.0, 5.0]
    agent.observe(0, 1, -10.0, 1, True, False)
    assert agent.q_table.row(0) == [-2.5, -2.5] and agent.q_table.state_values == [-2.5, 5.0]
    # Bootstrapping from the never-tried state 1 reads its initial 5: 5 + .5 (1 + .5 * 5 - 5) = 4.25 ...
    agent2 = Icarus(Spaces(2, 2), alpha=0.5, gamma=0.5, planning="none", initial_q=5.0, seed=0)
    agent2.observe(0, 0, 1.0, 1, False, False)
    assert agent2.q_table.row(0) == [4.25, 5.0]
    # ... and state 1 is still unknown (the bias rule's test reads the model, not the values).
    assert not agent2.world_model.is_known(1) and agent2.world_model.is_known(0)


def test_bias_from_past_experience_with_initial_q():
    # State 0 known, its best action 1 (5 + .5 (9 - 5) = 7 against 5); state 1 unknown (all 5):
    # the greedy action in 1 after 0 is 1, the previous state's best.
    agent = Icarus(Spaces(2, 3), alpha=0.5, planning="none", initial_q=5.0, bias_from_past_experience=True, seed=0)
    agent.observe(0, 1, 9.0, 0, True, False)
    assert agent.q_table.row(0) == [5.0, 7.0, 5.0]
    assert agent.predict(1, state=np.array([0]), deterministic=True)[0] == 1
    assert agent.predict(1, deterministic=True)[0] == 0  # no previous state: the lowest tie


def test_a_stack_module_takes_initial_q_from_its_learner_section(tmp_path):
    import envs  # noqa: F401 - registers the Pharos/R ids
    from subsumption.stack import SubsumptionStack
    from subsumption.stack_config import StackConfig

    config = StackConfig().model_dump()
    config["layers"][1]["learner"]["initial_q"] = 2.0
    stack = SubsumptionStack(gym.make("pharos-multilane-v0"), config, seed=0)
    acceleration, lane_change = stack.module("acceleration").learner, stack.module("lane_change").learner
    assert set(acceleration.q_table.values) == {2.0} and set(lane_change.q_table.values) == {0.0}
    stack.save(tmp_path / "stack")
    loaded = SubsumptionStack.load(tmp_path / "stack")
    assert loaded.module("acceleration").learner.initial_q == 2.0
    assert set(loaded.module("acceleration").learner.q_table.values) == {2.0}


# untried_actions -----------------------------------------------------------------------------
def tied_after_one_try(untried_actions: str) -> Icarus:
    """Three actions, all Q = 0; action 1 tried with reward 0 (no surprise, so nothing updated)."""
    agent = Icarus(Spaces(2, 3), epsilon=0.0, untried_actions=untried_actions, seed=0)
    agent.observe(0, 1, 0.0, 1, True, False)
    assert agent.q_table.row(0) == [0.0, 0.0, 0.0] and agent.world_model.count[:3] == [0, 1, 0]
    return agent


def test_avoid_takes_the_tried_action_out_of_a_tie():
    agent = tied_after_one_try("avoid")
    assert [agent.act(0)[0] for _ in range(300)] == [1] * 300
    assert agent.predict(0, deterministic=True)[0] == 1
    assert agent.policy.greedy_actions(1) == [0, 1, 2]  # nothing tried in state 1: all of them


def test_value_leaves_never_tried_actions_in_the_tie():
    agent = tied_after_one_try("value")
    assert agent.predict(0, deterministic=True)[0] == 0
    assert sorted(set(agent.act(0)[0] for _ in range(300))) == [0, 1, 2]


def test_avoid_does_not_overrule_a_better_untried_value():
    # initial_q 1; action 1 tried and lowered to 1 + .5 (0 - 1) = .5: the untried 0 and 2 are best.
    agent = Icarus(Spaces(2, 3), epsilon=0.0, alpha=0.5, initial_q=1.0, untried_actions="avoid", seed=0)
    agent.observe(0, 1, 0.0, 1, True, False)
    assert agent.q_table.row(0) == [1.0, 0.5, 1.0]
    assert agent.policy.greedy_actions(0) == [0, 2]


def test_avoid_reads_the_tries_of_the_state_the_bias_borrows():
    # Bias: in unknown state 1 after state 0, the tie is state 0's, where only action 2 was tried.
    agent = Icarus(Spaces(2, 3), epsilon=0.0, untried_actions="avoid", bias_from_past_experience=True, seed=0)
    agent.observe(0, 2, 0.0, 1, True, False)
    assert agent.policy.greedy_actions(1, previous=0) == [2]
    assert agent.predict(1, state=np.array([0]), deterministic=True)[0] == 2


def test_avoid_on_a_bandit_keeps_to_the_first_action_tried():
    # Rewards all 0, epsilon 0: the first step is a tie of three; after it the tried action wins
    # every tie, so it alone is ever taken. With "value" every tie stays open (seeded: all three).
    avoid = Icarus(Bandit(n_actions=3), epsilon=0.0, untried_actions="avoid", seed=0).learn(50)
    assert sorted(avoid.world_model.count[:3]) == [0, 0, 50]
    value = Icarus(Bandit(n_actions=3), epsilon=0.0, untried_actions="value", seed=0).learn(50)
    assert min(value.world_model.count[:3]) > 0 and sum(value.world_model.count[:3]) == 50


# counts model --------------------------------------------------------------------------------
def test_counts_model_backs_up_the_expectation_on_a_stochastic_mdp():
    # alpha 1, gamma .5, 4 episodes of Split (8 steps). Counts: pair 0 went to 1 three times with
    # reward 2 and to 2 once with reward 0: P(1) = 3/4, P(2) = 1/4, mean reward 1.5; Q(1) = 8, Q(2) = -4.
    # Expected backup: Q(0) = 1.5 + .5 (3/4 * 8 + 1/4 * -4) = 1.5 + .5 * 5 = 4.
    counts = Icarus(Split(), alpha=1.0, gamma=0.5, model="counts", seed=0).learn(8)
    assert counts.q_table.to_array()[:3, 0].tolist() == [4.0, 8.0, -4.0]
    assert counts.world_model.probabilities(0) == {1: 0.75, 2: 0.25}
    assert counts.world_model.count[0] == 4 and counts.world_model.reward[0] == 1.5
    # The deterministic model backs up the last outcome only: Q(0) = 0 + .5 * -4 = -2.
    last = Icarus(Split(), alpha=1.0, gamma=0.5, model="deterministic", seed=0).learn(8)
    assert last.q_table.to_array()[:3, 0].tolist() == [-2.0, 8.0, -4.0]


# learning_rate_schedule ----------------------------------------------------------------------
@pytest.mark.parametrize("planning", ["none", "prioritized_sweeping"])
@pytest.mark.parametrize(
    ("alpha", "schedule", "expected"),
    [
        # Rewards 4, 8, 0, 2, each ending the episode (target = reward).
        # constant .5: 0 -> 2 -> 5 -> 2.5 -> 2.25
        (0.5, "constant", [2.0, 5.0, 2.5, 2.25]),
        # 1/n with a floor below 1/4: rates 1, 1/2, 1/3, 1/4: the running mean 4, 6, 4, 3.5
        (0.1, "one_over_n", [4.0, 6.0, 4.0, 3.5]),
        # floor .5: rates 1, .5, .5, .5: 4 -> 6 -> 3 -> 2.5
        (0.5, "one_over_n", [4.0, 6.0, 3.0, 2.5]),
    ],
)
def test_learning_rate_schedules_on_a_bandit(planning, alpha, schedule, expected):
    record = QAfterEachStep()
    Icarus(Bandit([4.0, 8.0, 0.0, 2.0]), alpha=alpha, planning=planning, learning_rate_schedule=schedule, seed=0).learn(
        4, callback=record
    )
    assert [t[0, 0] for t in record.tables] == pytest.approx(expected, rel=1e-12)


def test_one_over_n_with_the_counts_model_averages_an_average():
    # The counts model's target is the mean reward so far (4, 6, 4, 3.5); the rates 1, 1/2, 1/3, 1/4:
    # 4; 4 + (6 - 4)/2 = 5; 5 + (4 - 5)/3 = 14/3; 14/3 + (3.5 - 14/3)/4 = 4.375
    record = QAfterEachStep()
    Icarus(Bandit([4.0, 8.0, 0.0, 2.0]), alpha=0.1, model="counts", learning_rate_schedule="one_over_n", seed=0).learn(
        4, callback=record
    )
    assert [t[0, 0] for t in record.tables] == pytest.approx([4.0, 5.0, 14 / 3, 4.375], rel=1e-12)


def test_one_over_n_removes_the_initial_value_on_a_chain():
    # Floor .25, initial_q 4. 1: Q(0) = target 1 + .5 * 4 = 3 (rate 1, first try). 2: Q(1) = 8 (rate 1);
    # predecessor 0, still one try: Q(0) = 1 + .5 * 8 = 5. 3, 4: no surprise, nothing changes.
    agent = Icarus(Chain(), alpha=0.25, gamma=0.5, initial_q=4.0, learning_rate_schedule="one_over_n", seed=0)
    assert agent.learn(4).q_table.to_array().tolist() == [[5.0], [8.0], [4.0]]


@pytest.mark.parametrize("schedule", ["constant", "one_over_n"])
def test_dyna_planning_updates_use_the_schedule(schedule):
    # Dyna, 1 planning update, one pair: each step is the direct update then one planning update on the
    # same pair with the same target (the last reward). Rewards 4 then 8, alpha .5:
    # constant: 0 -> 2 -> 3 (step 1); 3 -> 5.5 -> 6.75 (step 2)
    # 1/n: rate 1: 4 -> 4 (step 1); rate 1/2: 4 -> 6 -> 7 (step 2)
    record = QAfterEachStep()
    Icarus(
        Bandit([4.0, 8.0]), alpha=0.5, planning="dyna", planning_limit=1, learning_rate_schedule=schedule, seed=0
    ).learn(2, callback=record)
    expected = {"constant": [3.0, 6.75], "one_over_n": [4.0, 7.0]}[schedule]
    assert [t[0, 0] for t in record.tables] == expected


# validation, saving ----------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"initial_q": float("nan")}, "initial_q must be a finite number in [-1000000000, 1000000000], got nan"),
        ({"initial_q": float("-inf")}, "initial_q must be a finite number in [-1000000000, 1000000000], got -inf"),
        ({"initial_q": "1"}, "initial_q must be a finite number in [-1000000000, 1000000000], got '1'"),
        ({"initial_q": 1e308}, "initial_q must be in [-1000000000, 1000000000], got 1e+308"),
        ({"untried_actions": "never"}, "untried_actions must be one of 'value', 'avoid', got 'never'"),
        (
            {"learning_rate_schedule": "1/n"},
            "learning_rate_schedule must be one of 'constant', 'one_over_n', got '1/n'",
        ),
    ],
)
def test_bad_settings_are_one_line_errors(kwargs, message):
    with pytest.raises(ValueError) as error:
        Icarus(Spaces(2, 2), **kwargs)
    assert str(error.value) == message


SETTINGS = {"initial_q": 1.5, "untried_actions": "avoid", "learning_rate_schedule": "one_over_n"}


def test_the_settings_are_saved_and_loaded(tmp_path):
    agent = Icarus(Bandit([4.0, 8.0], n_actions=2), alpha=0.1, seed=3, **SETTINGS).learn(30)
    agent.save(tmp_path / "a.npz")
    loaded = Icarus.load(tmp_path / "a.npz", Bandit([4.0, 8.0], n_actions=2))
    assert {k: getattr(loaded, k) for k in SETTINGS} == SETTINGS
    assert loaded.q_table.values == agent.q_table.values and loaded.world_model.count == agent.world_model.count
    # The loaded agent goes on with the 1/n rate from the saved counts: both learn the same.
    agent.learn(20, reset_num_timesteps=False)
    loaded.learn(20, reset_num_timesteps=False)
    assert loaded.q_table.values != [1.5] * 4 and loaded.q_table.values == agent.q_table.values


def test_a_file_saved_before_the_settings_loads_with_the_old_behaviour(tmp_path):
    agent = Icarus(Bandit([4.0, 8.0], n_actions=2), seed=3).learn(30)
    agent.save(tmp_path / "new.npz")
    header, arrays = read_agent_file(tmp_path / "new.npz")
    for key in SETTINGS:
        del header["hyperparameters"][key]
    del arrays["model.count"]  # the deterministic model kept no tries then
    header = {k: v for k, v in header.items() if k not in ("format", "version")}
    write_agent_file(tmp_path / "old.npz", json.loads(json.dumps(header)), arrays)
    old = Icarus.load(tmp_path / "old.npz")
    assert (old.initial_q, old.untried_actions, old.learning_rate_schedule) == (0.0, "value", "constant")
    tried = agent.world_model.pairs
    assert [old.world_model.count[k] for k in tried] == [1] * len(tried)  # one try per tried pair
    assert old.q_table.values == agent.q_table.values
    assert [old.predict(0)[0] for _ in range(50)] == [agent.predict(0)[0] for _ in range(50)]


def test_pessimism_prefers_a_well_tried_command_over_a_lucky_single_try():
    # Terminal steps with alpha 1: Q(0, 0) = -0.075 after 1 try; Q(0, 1) = -0.084 after 24 tries.
    # Plain argmax takes action 0. With pessimism 0.1 the scores are -0.075 - 0.1 / 1 = -0.175 and
    # -0.084 - 0.1 / sqrt(24) = -0.1044: action 1. Action 2, never tried at -1, scores -1 - 0.1 = -1.1.
    def agent(**kwargs):
        a = Icarus(Spaces(2, 3), epsilon=0.0, alpha=1.0, seed=0, **kwargs)
        a.observe(0, 0, -0.075, 1, True, False)
        for _ in range(24):
            a.observe(0, 1, -0.084, 1, True, False)
        a.q_table.values[2] = -1.0  # action 2 untried at -1, as initial_q -1 would leave it
        return a

    assert agent().policy.greedy_actions(0) == [0]
    pessimistic = agent(pessimism=0.1)
    assert pessimistic.policy.greedy_actions(0) == [1]
    assert pessimistic.predict(0, deterministic=True)[0] == 1
    assert pessimistic.q_table.row(0) == pytest.approx([-0.075, -0.084, -1.0])  # the values are not changed
    assert agent(pessimism=0.1, untried_actions="avoid").policy.greedy_actions(0) == [1]


def test_pessimism_must_be_a_non_negative_number():
    with pytest.raises(ConfigError, match=r"^pessimism must be in \[0, 1000000000\], got -0.1$"):
        Icarus(Spaces(2, 3), pessimism=-0.1)
