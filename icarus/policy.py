"""Icarus' policy function (paper section 1.2 note 1, section 3, section 4).

With probability ``1 - epsilon`` the action maximising Q(x, .), ties broken uniformly at random;
otherwise an action drawn uniformly from all actions (the paper's "best move only 90% of the
time" is ``epsilon = 0.1``).

**Bias from past experience** (section 4), when switched on: if *nothing is known* about the
current state but something is known about the previous one, the greedy choice is the action that
is best in the *previous* state (its argmax, ties again broken at random) instead of a random tie
among the current state's all-initial values. Exploration still happens with probability
``epsilon``. "Nothing is known about x" means precisely: no action of ``x`` has ever been tried in
the real environment (:attr:`icarus.world_model.WorldModel.known`). It does *not* mean "all
Q(x, .) equal ``initial_q``": a tried state whose rewards were all 0 is known. Planning never
changes a state from unknown to known, since only tried pairs are ever updated. The previous state
is the state of the previous real step in the same episode; at the start of an episode there is none.

**Never-tried actions** (``untried_actions``): with ``"value"`` (the paper's) an action never
tried in the real environment competes with its Q-value like any other. With ``"avoid"``, when
the best value of the state being maximised (the current state, or the previous one under the
bias) is shared by tried and never-tried actions, only the tried ones are candidates: a
never-tried action is chosen greedily only when it alone holds the best value or when no action of
that state has been tried. Exploration still draws from all actions, so everything still gets tried.

**Pessimism** (``pessimism`` c > 0): the greedy choice maximises Q(x, a) - c / sqrt(n(x, a)), n the
real tries of the pair (at least 1), instead of Q(x, a): a command tried once is trusted less than
one tried often (a lower confidence bound). Ties and the ``avoid`` rule apply to these scores; the
learner's targets still take max Q.

**Allowed actions**: an agent may withhold actions in a state (``allowed``, from
:meth:`icarus.agent.Icarus.allowed_actions`; ActiveIcarus withholds driving in an aliased state);
then both the greedy choice and exploration are over the allowed actions only.

``deterministic=True`` (evaluation) takes the greedy choice (with the same bias rule) and breaks
ties by the lowest action index, like :func:`numpy.argmax`, so it draws no random numbers: the
same table and observation always give the same action.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from icarus.q_table import QTable
from icarus.world_model import WorldModel


class EpsilonGreedyPolicy:
    """Epsilon-greedy action choice over a Q-table, optionally biased by the previous state.

    :param q_table: the Q-values it reads
    :param model: the world model, which says which states are known
    :param epsilon: probability of a uniformly random action
    :param bias_from_past_experience: whether unknown states borrow the previous state's best action
    :param avoid_untried: whether a greedy tie between tried and never-tried actions goes to the tried ones
    :param pessimism: c of the greedy score Q(x, a) - c / sqrt(max(n(x, a), 1)); 0: Q itself
    """

    def __init__(
        self,
        q_table: QTable,
        model: WorldModel,
        *,
        epsilon: float,
        bias_from_past_experience: bool,
        avoid_untried: bool,
        pessimism: float = 0.0,
    ) -> None:
        self.q_table = q_table
        self.model = model
        self.epsilon = epsilon
        self.bias_from_past_experience = bias_from_past_experience
        self.avoid_untried = avoid_untried
        self.pessimism = float(pessimism)

    def greedy_state(self, state: int, previous: int | None) -> int:
        """The state whose Q-values the greedy choice maximises: ``state``, or ``previous`` (bias)."""
        if self.bias_from_past_experience and previous is not None:
            known = self.model.known
            if not known[state] and known[previous]:
                return previous
        return state

    def greedy_actions(
        self, state: int, previous: int | None = None, allowed: Sequence[int] | None = None
    ) -> list[int]:
        """All actions tied for the best value in :meth:`greedy_state`, in index order (or in the
        order of ``allowed``, when only those may be chosen); with ``avoid_untried``, only the
        tried ones among them when there are any."""
        greedy = self.greedy_state(state, previous)
        row = self.q_table.row(greedy)
        if self.pessimism > 0.0:
            start, n = greedy * self.q_table.n_actions, self.q_table.n_actions
            tries = self.model.count[start : start + n]
            row = [q - self.pessimism / max(int(t), 1) ** 0.5 for q, t in zip(row, tries)]
        if allowed is None:
            best = max(row)
            ties = [action for action, value in enumerate(row) if value == best]
        else:
            best = max(row[a] for a in allowed)
            ties = [a for a in allowed if row[a] == best]
        if self.avoid_untried and len(ties) > 1:
            count, start = self.model.count, greedy * self.q_table.n_actions
            tried = [action for action in ties if count[start + action]]
            if tried:
                return tried
        return ties

    def act(
        self,
        state: int,
        previous: int | None,
        rng: np.random.Generator | None,
        deterministic: bool = False,
        allowed: Sequence[int] | None = None,
    ) -> int:
        """An action index for ``state``, the previous state being ``previous`` (or None).

        ``allowed`` (non-empty; None: all actions) limits the greedy choice and the exploring draw
        to those actions (:meth:`icarus.agent.Icarus.allowed_actions`). Draws ``rng.random()``
        once, then (exploring, or breaking a tie) ``rng.integers`` once.
        """
        if deterministic:
            return self.greedy_actions(state, previous, allowed)[0]
        if rng.random() < self.epsilon:
            if allowed is None:
                return int(rng.integers(self.q_table.n_actions))
            return int(allowed[int(rng.integers(len(allowed)))])
        ties = self.greedy_actions(state, previous, allowed)
        if len(ties) == 1:
            return ties[0]
        return ties[int(rng.integers(len(ties)))]
