"""The policy function: uniform tie-breaking, epsilon, bias from past experience, predict's state."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

from icarus import Icarus

# Chi-square critical values at p = 0.001 (df = number of categories - 1).
CHI2_999 = {1: 10.83, 3: 16.27, 6: 22.46}


def chi_square(counts, expected) -> float:
    counts, expected = np.asarray(counts, float), np.asarray(expected, float)
    return float(((counts - expected) ** 2 / expected).sum())


class Spaces(gym.Env):
    def __init__(self, n_states: int = 4, n_actions: int = 4) -> None:
        self.observation_space = spaces.Discrete(n_states)
        self.action_space = spaces.Discrete(n_actions)


def make(**kwargs) -> Icarus:
    return Icarus(Spaces(kwargs.pop("n_states", 4), kwargs.pop("n_actions", 4)), seed=11, **kwargs)


def draw(agent: Icarus, state: int, n: int, previous: int | None = None) -> np.ndarray:
    rng = agent.rngs["policy"]
    return np.bincount([agent.policy.act(state, previous, rng) for _ in range(n)], minlength=agent.q_table.n_actions)


def test_ties_are_broken_uniformly_at_random():
    agent = make(epsilon=0.0, n_actions=7)
    counts = draw(agent, 0, 7000)
    assert chi_square(counts, [1000] * 7) < CHI2_999[6]


def test_only_the_tied_best_actions_are_chosen_and_uniformly():
    agent = make(epsilon=0.0)
    agent.q_table.load_array(np.array([[1.0, 0.0, 1.0, -1.0]] + [[0.0] * 4] * 3))
    counts = draw(agent, 0, 4000)
    assert counts[1] == 0 and counts[3] == 0
    assert chi_square(counts[[0, 2]], [2000, 2000]) < CHI2_999[1]


def test_epsilon_is_the_probability_of_a_uniform_random_action():
    agent = make(epsilon=0.3)
    agent.q_table.load_array(np.array([[0.0, 5.0, 0.0, 0.0]] + [[0.0] * 4] * 3))
    n = 20000
    counts = draw(agent, 0, n)
    # P(action 1) = 0.7 + 0.3/4; each other action 0.3/4
    expected = [n * 0.075, n * 0.775, n * 0.075, n * 0.075]
    assert chi_square(counts, expected) < CHI2_999[3]


def test_epsilon_zero_is_greedy_and_one_is_uniform():
    greedy = make(epsilon=0.0)
    greedy.q_table.load_array(np.array([[0.0, 0.0, 2.0, 0.0]] + [[0.0] * 4] * 3))
    assert draw(greedy, 0, 500).tolist() == [0, 0, 500, 0]
    uniform = make(epsilon=1.0)
    uniform.q_table.load_array(np.array([[0.0, 0.0, 2.0, 0.0]] + [[0.0] * 4] * 3))
    assert chi_square(draw(uniform, 0, 4000), [1000] * 4) < CHI2_999[3]


def known_previous_state(bias: bool) -> Icarus:
    """State 0 known with best action 3; state 1 unknown; state 2 known with all values 0."""
    agent = make(epsilon=0.0, bias_from_past_experience=bias, alpha=1.0, planning="none")
    agent.observe(0, 3, 1.0, 1, True, False)
    agent.observe(2, 0, 0.0, 2, True, False)
    return agent


def test_bias_takes_the_previous_states_best_action_in_an_unknown_state():
    agent = known_previous_state(bias=True)
    assert draw(agent, 1, 200, previous=0).tolist() == [0, 0, 0, 200]
    assert agent.predict(1, state=np.array([0]), deterministic=True)[0] == 3


def test_bias_changes_nothing_in_a_known_state_or_without_a_known_previous_state():
    agent = known_previous_state(bias=True)
    # state 2 is known (an action was tried) although all its values are 0: its own ties rule
    assert chi_square(draw(agent, 2, 4000, previous=0), [1000] * 4) < CHI2_999[3]
    # previous state 3 is unknown: state 1's own (all-zero) ties rule
    assert chi_square(draw(agent, 1, 4000, previous=3), [1000] * 4) < CHI2_999[3]
    # no previous state at all
    assert chi_square(draw(agent, 1, 4000, previous=None), [1000] * 4) < CHI2_999[3]


def test_without_bias_an_unknown_state_is_random_even_after_a_known_one():
    agent = known_previous_state(bias=False)
    assert chi_square(draw(agent, 1, 4000, previous=0), [1000] * 4) < CHI2_999[3]


def test_bias_still_explores_with_probability_epsilon():
    agent = known_previous_state(bias=True)
    agent.policy.epsilon = 0.2
    n = 10000
    counts = draw(agent, 1, n, previous=0)
    assert chi_square(counts, [n * 0.05, n * 0.05, n * 0.05, n * 0.85]) < CHI2_999[3]


def test_predict_returns_the_state_for_the_next_call_and_episode_start_discards_it():
    agent = known_previous_state(bias=True)
    action, state = agent.predict(0, deterministic=True)
    assert action == 3 and state.tolist() == [0]
    assert agent.predict(1, state=state, deterministic=True)[0] == 3
    # a new episode: no previous state, so state 1's own all-zero row, lowest index
    assert agent.predict(1, state=state, episode_start=np.array([True]), deterministic=True)[0] == 0
    # batches: one previous state per observation
    actions, states = agent.predict(np.array([1, 1]), state=np.array([0, -1]), deterministic=True)
    assert actions.tolist() == [3, 0] and states.tolist() == [1, 1]


def test_predict_without_bias_returns_no_state():
    agent = known_previous_state(bias=False)
    action, state = agent.predict(0, deterministic=True)
    assert action == 3 and state is None and isinstance(action, np.integer)


def test_deterministic_predict_draws_no_random_numbers_and_breaks_ties_low():
    agent = make(epsilon=0.5)
    before = {name: rng.bit_generator.state for name, rng in agent.rngs.items()}
    assert [int(agent.predict(s, deterministic=True)[0]) for s in range(4)] == [0, 0, 0, 0]
    assert {name: rng.bit_generator.state for name, rng in agent.rngs.items()} == before


def test_stochastic_predict_uses_its_own_stream_not_the_learning_one():
    agent = make(epsilon=0.5)
    policy_state = agent.rngs["policy"].bit_generator.state
    agent.predict(np.arange(4))
    assert agent.rngs["policy"].bit_generator.state == policy_state


def test_predict_refuses_a_wrong_state_shape():
    agent = known_previous_state(bias=True)
    with pytest.raises(ValueError, match="state holds 2 entries for 1 observations"):
        agent.predict(1, state=np.array([0, 0]))


class OddActionsOnly(Icarus):
    """Icarus allowed only actions 1 and 3 in state 0 (everything elsewhere)."""

    def allowed_actions(self, observation, state):
        return [3, 1] if state == 0 else None


def test_allowed_actions_limit_greedy_exploring_and_predicted_choices():
    agent = OddActionsOnly(Spaces(), epsilon=0.0, seed=11)
    agent.q_table.load_array(np.array([[9.0, 1.0, 5.0, 1.0]] + [[0.0] * 4] * 3))
    # Greedy: the best allowed value is 1, tied between 3 and 1 (ties in the hook's order).
    assert agent.predict(0, deterministic=True)[0] == 3
    assert sorted(set(agent.act(0)[0] for _ in range(200))) == [1, 3]
    assert agent.predict(1, deterministic=True)[0] == 0  # state 1: all actions
    agent.epsilon = agent.policy.epsilon = 1.0
    counts = np.bincount([agent.act(0)[0] for _ in range(4000)], minlength=4)
    assert counts[0] == counts[2] == 0 and chi_square(counts[[1, 3]], [2000, 2000]) < CHI2_999[1]
    batch, _ = agent.predict(np.array([0, 0, 0]))
    assert set(batch.tolist()) <= {1, 3}
