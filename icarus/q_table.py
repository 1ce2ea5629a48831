"""The Q-value array of Figure 1 with a cached V(s) = max_a Q(s, a).

Every value starts at ``initial`` (Figure 1 step 1 says 0, the default; ``IcarusConfig.initial_q``).

Values live in one flat Python list indexed by ``key = state * n_actions + action``. Planning
reads and writes one scalar at a time, and a Python list does that several times faster than a
NumPy array (measured: a NumPy scalar read or write costs a boxing step each time). ``V`` is kept
exact and incremental: raising a value can only raise the state's maximum; lowering the value that
*was* the maximum is the only case that rescans the state's row.
"""

from __future__ import annotations

import numpy as np

from icarus.config import DEFAULTS

#: Refuse tables larger than this many (state, action) entries: a Python list of that many
#: floats already takes about 0.8 GB. Raise the discretiser's bins sparingly.
MAX_ENTRIES = 50_000_000


class QTable:
    """Q(x, a) for ``n_states`` x ``n_actions`` pairs, all ``initial`` at first, plus ``V(x) = max_a Q(x, a)``.

    :param n_states: number of table rows (discrete states)
    :param n_actions: number of columns (discrete actions)
    :param initial: the value every Q(x, a), and so every V(x), starts at
    """

    def __init__(self, n_states: int, n_actions: int, initial: float = DEFAULTS.initial_q) -> None:
        if n_states < 1 or n_actions < 1:
            raise ValueError(f"a Q-table needs at least 1 state and 1 action, got {n_states} x {n_actions}")
        if n_states * n_actions > MAX_ENTRIES:
            raise ValueError(
                f"a Q-table of {n_states} states x {n_actions} actions has more than {MAX_ENTRIES:,} "
                "entries; use fewer discretiser bins"
            )
        self.n_states = n_states
        self.n_actions = n_actions
        #: Q values, flat: ``values[state * n_actions + action]``
        self.initial = float(initial)
        self.values: list[float] = [self.initial] * (n_states * n_actions)
        #: ``state_values[s] == max(values[s * n_actions:(s + 1) * n_actions])`` at all times
        self.state_values: list[float] = [self.initial] * n_states

    def key(self, state: int, action: int) -> int:
        """The flat index of (state, action)."""
        return state * self.n_actions + action

    def row(self, state: int) -> list[float]:
        """Q(state, a) for every action a (a copy)."""
        start = state * self.n_actions
        return self.values[start : start + self.n_actions]

    def update(self, key: int, target: float, alpha: float) -> float:
        """Q(key) += alpha * (target - Q(key)), keeping V exact; returns the new value.

        The planners inline this same arithmetic in their loops for speed.
        """
        values = self.values
        old = values[key]
        new = old + alpha * (target - old)
        values[key] = new
        state = key // self.n_actions
        best = self.state_values[state]
        if new > best:
            self.state_values[state] = new
        elif old == best and new < old:
            start = state * self.n_actions
            self.state_values[state] = max(values[start : start + self.n_actions])
        return new

    def to_array(self) -> np.ndarray:
        """The table as a float64 array of shape (n_states, n_actions)."""
        return np.array(self.values, dtype=np.float64).reshape(self.n_states, self.n_actions)

    def load_array(self, array: np.ndarray) -> None:
        """Replace every value by ``array`` (shape (n_states, n_actions)) and recompute V."""
        array = np.asarray(array, dtype=np.float64)
        if array.shape != (self.n_states, self.n_actions):
            raise ValueError(f"Q array has shape {array.shape}, expected {(self.n_states, self.n_actions)}")
        # In place, so that anything holding these lists sees the new values.
        self.values[:] = array.reshape(-1).tolist()
        self.state_values[:] = array.max(axis=1).tolist()
