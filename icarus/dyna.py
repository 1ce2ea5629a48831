"""The two comparison learners: plain one-step Q-learning and Sutton's Dyna-Q.

Both make the usual direct Q-learning update from the real tuple,
``Q(x, a) += alpha (r + gamma V(y) - Q(x, a))`` with ``V(y)`` left out when the transition
terminated (Watkins 1989; Sutton & Barto 2018, section 6.5). Dyna-Q then makes
``planning_limit`` more updates, each on a pair drawn uniformly from the pairs tried so far, backed
up with the world model (Sutton 1990; Sutton & Barto 2018, section 8.2, "Tabular Dyna-Q"); with
the ``counts`` model that backup is the expected one. With ``one_over_n`` every update of a pair
tried ``n`` times uses the rate ``max(alpha, 1/n)`` (:meth:`OneStepQLearning.rate`).
"""

from __future__ import annotations

import numpy as np

from icarus.q_table import QTable
from icarus.world_model import WorldModel


class OneStepQLearning:
    """Watkins' one-step Q-learning: one direct update per real step, no planning.

    :param q_table: the Q-values it updates
    :param model: the world model (unused for planning; kept so all learners share one signature)
    :param alpha: learning rate (the floor of the ``one_over_n`` rate)
    :param gamma: discount factor
    :param one_over_n: learning rate ``max(alpha, 1/n)``, n the pair's real tries (the model's ``count``)
    """

    def __init__(self, q_table: QTable, model: WorldModel, *, alpha: float, gamma: float, one_over_n: bool) -> None:
        self.q_table = q_table
        self.model = model
        self.alpha = alpha
        self.gamma = gamma
        self.one_over_n = one_over_n

    def rate(self, key: int) -> float:
        """The learning rate of pair ``key``'s next update: alpha, or ``max(alpha, 1/n)``."""
        if not self.one_over_n:
            return self.alpha
        return max(self.alpha, 1.0 / self.model.count[key])

    def learn(self, key: int, next_state: int, reward: float, terminal: bool) -> int:
        """The direct update for the real tuple; returns the number of Q updates made (1)."""
        q = self.q_table
        target = reward if terminal else reward + self.gamma * q.state_values[next_state]
        q.update(key, target, self.rate(key))
        return 1


class DynaQ(OneStepQLearning):
    """Dyna-Q: the direct update, then ``planning_limit`` updates on uniformly sampled pairs.

    :param rng: the generator that draws the remembered pairs (its own stream, see
        :class:`icarus.agent.Icarus`)
    :param planning_limit: number of planning updates after each real step
    """

    def __init__(
        self,
        q_table: QTable,
        model: WorldModel,
        *,
        alpha: float,
        gamma: float,
        planning_limit: int,
        rng: np.random.Generator,
        one_over_n: bool,
    ) -> None:
        super().__init__(q_table, model, alpha=alpha, gamma=gamma, one_over_n=one_over_n)
        self.planning_limit = planning_limit
        self.rng = rng

    def learn(self, key: int, next_state: int, reward: float, terminal: bool) -> int:
        done = super().learn(key, next_state, reward, terminal)
        limit = self.planning_limit
        if limit <= 0:
            return done
        pairs = self.model.pairs
        q = self.q_table
        update, target, rate = q.update, self.model.target, self.rate
        state_values = q.state_values
        for index in self.rng.integers(0, len(pairs), size=limit).tolist():
            sampled = pairs[index]
            update(sampled, target(sampled, state_values), rate(sampled))
        return done + limit
