"""Icarus learns the right answers: value iteration's optimal policies, the maze speed-up of
prioritized sweeping, the counts model's expected backups, truncation versus termination."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces
from stable_baselines3.common.callbacks import BaseCallback

from icarus import Icarus


def value_iteration(P, n_states: int, n_actions: int, gamma: float, tol: float = 1e-12) -> np.ndarray:
    """Optimal Q from a toy-text ``env.unwrapped.P`` (terminal transitions do not bootstrap)."""
    q = np.zeros((n_states, n_actions))
    while True:
        v = q.max(axis=1)
        new = np.zeros_like(q)
        for s in range(n_states):
            for a in range(n_actions):
                new[s, a] = sum(p * (r + (0.0 if done else gamma * v[y])) for p, y, r, done in P[s][a])
        if np.abs(new - q).max() < tol:
            return new
        q = new


def greedy_rollout(agent: Icarus, env: gym.Env, start_seed: int, cap: int = 200):
    """States, greedy actions and rewards of the agent's greedy policy from a seeded reset."""
    obs, _ = env.reset(seed=start_seed)
    visited = []
    for _ in range(cap):
        action, _ = agent.predict(obs, deterministic=True)
        next_obs, reward, terminated, truncated, _ = env.step(action)
        visited.append((int(obs), int(action), reward))
        obs = next_obs
        if terminated or truncated:
            break
    return visited


def solve_learned_model(agent: Icarus, gamma: float) -> np.ndarray:
    """Value iteration on the agent's deterministic model (untried pairs stay 0, as in its table)."""
    n_actions = agent.q_table.n_actions
    model = agent.world_model
    P = {s: {a: [] for a in range(n_actions)} for s in range(agent.q_table.n_states)}
    for key in model.pairs:
        y, r, terminal = model.outcome(key)
        P[key // n_actions][key % n_actions] = [(1.0, y, r, terminal)]
    return value_iteration(P, agent.q_table.n_states, n_actions, gamma)


@pytest.mark.parametrize(
    ("env_id", "kwargs", "steps"),
    [
        ("FrozenLake-v1", {"is_slippery": False}, 3_000),
        ("FrozenLake-v1", {"is_slippery": False, "map_name": "8x8"}, 20_000),
        ("CliffWalking-v1", {}, 30_000),
        ("Taxi-v4", {}, 60_000),
    ],
)
def test_greedy_policy_is_optimal_on_deterministic_toy_text(env_id, kwargs, steps):
    gamma = 0.95
    env = gym.make(env_id, **kwargs)
    base = env.unwrapped
    n_states, n_actions = base.observation_space.n, base.action_space.n
    q_star = value_iteration(base.P, n_states, n_actions, gamma)
    # epsilon = 1: Q-learning is off-policy, so a uniformly exploring agent must still end with
    # the optimal greedy policy once its model covers the states that matter.
    agent = Icarus(env, alpha=1.0, gamma=gamma, epsilon=1.0, planning_limit=50, delta=1e-9, seed=0).learn(steps)

    # Once the queue is drained, Q is the optimal Q of the model it has learned.
    agent.learner.sweep(10**7)
    assert len(agent.learner.queue) == 0
    np.testing.assert_allclose(agent.q_table.to_array(), solve_learned_model(agent, gamma), atol=1e-6)
    # From every start tried, the greedy policy takes optimal actions all the way and earns the
    # optimal discounted return.
    probe = gym.make(env_id, **kwargs)
    for start_seed in range(20):
        rollout = greedy_rollout(agent, probe, start_seed)
        for state, action, _ in rollout:
            assert q_star[state, action] == pytest.approx(q_star[state].max(), abs=1e-9), (state, action)
        earned = sum(gamma**t * reward for t, (_, _, reward) in enumerate(rollout))
        assert earned == pytest.approx(q_star[rollout[0][0]].max(), abs=1e-9)


class DynaMaze(gym.Env):
    """Sutton & Barto (2018) Example 8.1: 6 x 9 grid, start (2, 0), goal (0, 8), reward 1 at the goal."""

    ROWS, COLS = 6, 9
    WALLS = {(1, 2), (2, 2), (3, 2), (4, 5), (0, 7), (1, 7), (2, 7)}
    START, GOAL = (2, 0), (0, 8)
    MOVES = ((-1, 0), (1, 0), (0, -1), (0, 1))
    SHORTEST = 14

    def __init__(self) -> None:
        self.observation_space = spaces.Discrete(self.ROWS * self.COLS)
        self.action_space = spaces.Discrete(4)
        self.pos = self.START

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.pos = self.START
        return self.pos[0] * self.COLS + self.pos[1], {}

    def step(self, action):
        dr, dc = self.MOVES[int(action)]
        r, c = self.pos[0] + dr, self.pos[1] + dc
        if 0 <= r < self.ROWS and 0 <= c < self.COLS and (r, c) not in self.WALLS:
            self.pos = (r, c)
        done = self.pos == self.GOAL
        return self.pos[0] * self.COLS + self.pos[1], float(done), done, False, {}


def greedy_path_length(agent: Icarus, cap: int = 100) -> int | None:
    env = DynaMaze()
    obs, _ = env.reset()
    for t in range(1, cap + 1):
        action, _ = agent.predict(obs, deterministic=True)
        obs, _, terminated, _, _ = env.step(action)
        if terminated:
            return t
    return None


class StopOnOptimalPath(BaseCallback):
    """Stops learning at the end of the first episode after which the greedy path is shortest."""

    def _on_step(self) -> bool:
        return not (self.locals["dones"][0] and greedy_path_length(self.model) == DynaMaze.SHORTEST)


def real_steps_to_optimal_path(seed: int, cap: int, **kwargs) -> int:
    agent = Icarus(DynaMaze(), seed=seed, **kwargs)
    agent.learn(cap, callback=StopOnOptimalPath())
    return agent.num_timesteps


def test_prioritized_sweeping_finds_the_maze_path_in_several_times_fewer_real_steps():
    # Sutton & Barto's Dyna maze with their parameters (alpha 0.1, gamma 0.95, epsilon 0.1 are
    # Icarus' defaults). The literature reports 5-10x fewer steps (S&B Example 8.4) and 19x
    # (Moore & Atkeson); a run that never finds the path counts as `cap` steps, which only
    # understates the ratio.
    cap = 50_000
    seeds = range(5)
    sweeping = [real_steps_to_optimal_path(s, cap) for s in seeds]
    plain = [real_steps_to_optimal_path(s, cap, planning="none") for s in seeds]
    assert max(sweeping) < cap
    assert sum(plain) / sum(sweeping) >= 5.0


def test_counts_model_expected_backups_match_value_iteration_on_slippery_frozen_lake():
    gamma = 0.9
    env = gym.make("FrozenLake-v1", is_slippery=True)
    base = env.unwrapped
    q_star = value_iteration(base.P, 16, 4, gamma)
    agent = Icarus(env, alpha=1.0, gamma=gamma, epsilon=1.0, model="counts", planning_limit=2, delta=1e-9, seed=3)
    agent.learn(60_000)
    agent.learner.sweep(10**7)  # drain the queue: Q now solves the learned model
    model = agent.world_model
    P_hat = {s: {a: [] for a in range(4)} for s in range(16)}
    for key in model.pairs:
        s, a = divmod(key, 4)
        # mean reward and non-terminal probabilities; the terminal mass carries no bootstrap
        probs = model.probabilities(key)
        P_hat[s][a] = [(p, y, 0.0, False) for y, p in probs.items()] + [(1.0, 0, model.reward[key], True)]
    q = agent.q_table.to_array()
    np.testing.assert_allclose(q, value_iteration(P_hat, 16, 4, gamma), atol=1e-6)
    # The learned model is close to the true one, so Q is close to value iteration's on the real MDP.
    reachable = [s for s in range(16) if s not in (5, 7, 11, 12, 15)]
    np.testing.assert_allclose(q[reachable], q_star[reachable], atol=0.05)


class TwoStates(gym.Env):
    """State 0 --a--> state 1 with reward r0; state 1 --a--> (end) with reward 10."""

    def __init__(self) -> None:
        self.observation_space = spaces.Discrete(3)
        self.action_space = spaces.Discrete(2)


def test_counts_model_backup_on_a_hand_built_stochastic_mdp():
    # Pair (0, 0) went to state 1 three times (rewards 1, 1, 4) and ended once (reward 0):
    # P(1) = 3/4, mean reward 6/4; Q(1, 0) is 10 after one terminal update with alpha 1.
    # Expected backup: 1.5 + 0.5 * 3/4 * 10 = 5.25.
    agent = Icarus(TwoStates(), alpha=1.0, gamma=0.5, model="counts", planning_limit=10, delta=0.0, seed=0)
    agent.observe(1, 0, 10.0, 2, True, False)
    for reward, nxt, terminated in [(1.0, 1, False), (1.0, 1, False), (4.0, 1, False), (0.0, 2, True)]:
        agent.observe(0, 0, reward, nxt, terminated, False)
    assert agent.q_table.values[0] == pytest.approx(5.25)
    assert agent.world_model.probabilities(0) == {1: 0.75}


@pytest.mark.parametrize("planning", ["prioritized_sweeping", "dyna", "none"])
def test_truncation_bootstraps_and_termination_does_not(planning):
    gamma, alpha = 0.5, 0.5
    agent = Icarus(
        TwoStates(),
        alpha=alpha,
        gamma=gamma,
        planning=planning,
        planning_limit=0 if planning == "dyna" else 10,
        delta=0.0,
        seed=0,
    )
    agent.observe(1, 0, 10.0, 2, True, False)  # Q(1, 0) = 0.5 * 10 = 5
    assert agent.q_table.values[2] == 5.0
    agent.observe(0, 0, 1.0, 1, False, True)  # truncated: Q(0, 0) = 0.5 * (1 + 0.5 * 5) = 1.75
    agent.observe(0, 1, 1.0, 1, True, False)  # terminated: Q(0, 1) = 0.5 * 1 = 0.5
    assert agent.q_table.values[0] == 1.75
    assert agent.q_table.values[1] == 0.5
