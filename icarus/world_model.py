"""Icarus' internal world model (paper section 1.3): the record of experienced tuples.

Each real step contributes one tuple ``(x, a, y, r, terminal)``; pairs are stored under the flat
key ``x * n_actions + a`` (as in :class:`icarus.q_table.QTable`). Two kinds:

* :class:`DeterministicModel` (``model="deterministic"``, the paper's): the *last* outcome of each
  pair. When a pair's outcome changes, the link from its old next state is removed, so a state's
  predecessors are exactly the pairs whose current outcome leads to it.
* :class:`CountsModel` (``model="counts"``): transition counts and the mean reward of each pair, for
  stochastic environments such as traffic; planning uses the expected backup
  ``R(x, a) + gamma * sum_y P(y | x, a) V(y)`` of the paper's equation (2).

Conventions shared by both:

* A terminal transition (``terminated=True``) does not bootstrap: its backup is ``r`` alone. A
  truncated one (a lap's end, a time limit) is recorded as an ordinary transition and bootstraps.
  The caller never records a tuple across a reset.
* ``predecessors[y]`` holds the pairs that have led to ``y`` by a *non-terminal* transition
  (paper, note 3 of Figure 1). Terminal transitions are left out because their backup does not
  read ``V(y)``, so a change of ``V(y)`` cannot change their prediction difference. Each entry is a
  ``dict`` used as an insertion-ordered set (keys -> ``None``; the deterministic model stores the
  transition's reward there instead, for the sweep's speed), so iteration order, and hence the
  planner's queue order, is reproducible; ``None`` instead of a dict means "no predecessor yet".
* A state is *known* once one of its actions has been tried in the real environment; this is the
  "nothing is known" test of bias from past experience (:mod:`icarus.policy`).
* ``count[k]`` is the number of real tries of pair ``k`` (0: never tried): the ``untried_actions``
  rule of the policy and the ``one_over_n`` learning rate read it.
"""

from __future__ import annotations

import numpy as np

MODEL_KINDS = ("deterministic", "counts")


class WorldModel:
    """What both model kinds share: the tried pairs, the known states, the predecessor sets."""

    kind = ""
    #: arrays :meth:`load_arrays` does without (those files saved before them lack)
    optional_arrays: tuple[str, ...] = ()

    def __init__(self, n_states: int, n_actions: int, gamma: float) -> None:
        self.n_states = n_states
        self.n_actions = n_actions
        self.gamma = gamma
        #: keys of the pairs tried at least once, in the order first tried (Dyna samples from it)
        self.pairs: list[int] = []
        #: ``known[s]`` is 1 once some action of ``s`` has been tried
        self.known = bytearray(n_states)
        #: ``predecessors[y]``: dict of keys of pairs that have led to ``y`` (non-terminally), or None
        self.predecessors: list[dict[int, None] | None] = [None] * n_states
        #: ``count[k]``: real tries of pair ``k``
        self.count: list[int] = [0] * (n_states * n_actions)

    def adopt(self, other: WorldModel) -> None:
        """Take ``other``'s contents (same kind and size) in place of this model's own, keeping this
        object, which the learners and the policy hold (its lists are replaced: read them through it)."""
        if type(other) is not type(self) or (other.n_states, other.n_actions) != (self.n_states, self.n_actions):
            raise ValueError(f"cannot adopt a {other.kind} model of {other.n_states} x {other.n_actions} pairs")
        self.__dict__.update(other.__dict__)

    def is_known(self, state: int) -> bool:
        return bool(self.known[state])

    def is_tried(self, key: int) -> bool:
        """Whether pair ``key`` has been tried in the real environment."""
        return self.count[key] > 0

    def predecessor_keys(self, state: int) -> list[int]:
        """Keys of the pairs that currently count as predecessors of ``state``."""
        preds = self.predecessors[state]
        return list(preds) if preds else []

    def _first_seen(self, key: int) -> None:
        self.pairs.append(key)
        self.known[key // self.n_actions] = 1

    def _link(self, key: int, next_state: int, value: float | None = None) -> None:
        preds = self.predecessors[next_state]
        if preds is None:
            self.predecessors[next_state] = {key: value}
        else:
            preds[key] = value

    def _predecessor_arrays(self) -> dict[str, np.ndarray]:
        lengths = [len(p) if p else 0 for p in self.predecessors]
        indptr = np.zeros(self.n_states + 1, dtype=np.int64)
        np.cumsum(lengths, out=indptr[1:])
        keys = [k for p in self.predecessors if p for k in p]
        return {"pred_indptr": indptr, "pred_keys": np.array(keys, dtype=np.int64)}

    def _load_predecessors(self, arrays: dict[str, np.ndarray]) -> None:
        indptr = arrays["pred_indptr"].tolist()
        keys = arrays["pred_keys"].tolist()
        if len(indptr) != self.n_states + 1:
            raise ValueError("predecessor table does not match the number of states")
        for state in range(self.n_states):
            lo, hi = indptr[state], indptr[state + 1]
            if hi > lo:
                self.predecessors[state] = {k: self._link_value(k) for k in keys[lo:hi]}

    def _link_value(self, key: int) -> float | None:
        """The value stored with a predecessor link (None; the deterministic model: the reward)."""
        return None

    def _load_pairs(self, pairs: list[int]) -> None:
        for key in pairs:
            self._first_seen(key)

    # Interface implemented by the two kinds -------------------------------------------------
    def record(self, key: int, next_state: int, reward: float, terminal: bool) -> None:
        raise NotImplementedError

    def target(self, key: int, state_values: list[float]) -> float:
        """The model's backup target for a tried pair (``r + gamma V(y)`` or its expectation)."""
        raise NotImplementedError

    def to_arrays(self) -> dict[str, np.ndarray]:
        raise NotImplementedError

    def load_arrays(self, arrays: dict[str, np.ndarray]) -> None:
        raise NotImplementedError


class DeterministicModel(WorldModel):
    """The last outcome of every tried pair (the paper's model).

    ``next_state[k]``, ``reward[k]``, ``terminal[k]`` and ``discount[k]`` (``gamma``, or 0.0 for a
    terminal transition) describe pair ``k``'s last outcome; ``next_state[k] == -1`` means never
    tried. Files saved before ``count`` was kept load with one try per tried pair.
    """

    kind = "deterministic"
    optional_arrays = ("count",)  # one try per tried pair without it

    def __init__(self, n_states: int, n_actions: int, gamma: float) -> None:
        super().__init__(n_states, n_actions, gamma)
        size = n_states * n_actions
        self.next_state: list[int] = [-1] * size
        self.reward: list[float] = [0.0] * size
        self.discount: list[float] = [0.0] * size
        self.terminal = bytearray(size)

    def record(self, key: int, next_state: int, reward: float, terminal: bool) -> None:
        old = self.next_state[key]
        self.count[key] += 1
        if old == -1:
            self._first_seen(key)
        elif not self.terminal[key] and (old != next_state or terminal):
            # The outcome changed: the old next state no longer has this pair as a predecessor.
            del self.predecessors[old][key]
        self.next_state[key] = next_state
        self.reward[key] = reward
        self.discount[key] = 0.0 if terminal else self.gamma
        self.terminal[key] = 1 if terminal else 0
        if not terminal:
            # The predecessor entry carries the transition's reward: the sweep then needs one
            # lookup per predecessor (all linked transitions are non-terminal, discount gamma).
            self._link(key, next_state, reward)

    def target(self, key: int, state_values: list[float]) -> float:
        return self.reward[key] + self.discount[key] * state_values[self.next_state[key]]

    def _link_value(self, key: int) -> float:
        return self.reward[key]

    def outcome(self, key: int) -> tuple[int, float, bool] | None:
        """``(next_state, reward, terminal)`` last seen for pair ``key``, or None if never tried."""
        if self.next_state[key] == -1:
            return None
        return self.next_state[key], self.reward[key], bool(self.terminal[key])

    def to_arrays(self) -> dict[str, np.ndarray]:
        pairs = self.pairs
        return {
            "pairs": np.array(pairs, dtype=np.int64),
            "next_state": np.array([self.next_state[k] for k in pairs], dtype=np.int64),
            "reward": np.array([self.reward[k] for k in pairs], dtype=np.float64),
            "terminal": np.array([self.terminal[k] for k in pairs], dtype=bool),
            "count": np.array([self.count[k] for k in pairs], dtype=np.int64),
            **self._predecessor_arrays(),
        }

    def load_arrays(self, arrays: dict[str, np.ndarray]) -> None:
        pairs = arrays["pairs"].tolist()
        self._load_pairs(pairs)
        counts = arrays["count"].tolist() if "count" in arrays else [1] * len(pairs)
        for key, y, r, term, n in zip(
            pairs, arrays["next_state"].tolist(), arrays["reward"].tolist(), arrays["terminal"].tolist(), counts
        ):
            if n < 1:
                raise ValueError(f"pair {key} is listed as tried with a count of {n}")
            self.count[key] = n
            self.next_state[key] = y
            self.reward[key] = r
            self.discount[key] = 0.0 if term else self.gamma
            self.terminal[key] = 1 if term else 0
        self._load_predecessors(arrays)


class CountsModel(WorldModel):
    """Transition counts and mean rewards of every tried pair; expected backups.

    ``count[k]`` is the number of times pair ``k`` was tried, ``reward[k]`` the mean reward over
    those tries, ``outcomes[k]`` maps each next state reached *non-terminally* to its count, and
    ``successors[k]`` caches ``[(y, gamma * n_y / count[k]), ...]`` so that the backup is
    ``reward[k] + sum(w * V[y])``: terminal outcomes weigh in the mean reward but not in the sum.
    """

    kind = "counts"

    def __init__(self, n_states: int, n_actions: int, gamma: float) -> None:
        super().__init__(n_states, n_actions, gamma)
        size = n_states * n_actions
        self.reward: list[float] = [0.0] * size
        self.outcomes: list[dict[int, int] | None] = [None] * size
        self.successors: list[list[tuple[int, float]] | tuple] = [()] * size

    def record(self, key: int, next_state: int, reward: float, terminal: bool) -> None:
        n = self.count[key] + 1
        if n == 1:
            self._first_seen(key)
        self.count[key] = n
        self.reward[key] += (reward - self.reward[key]) / n
        outcomes = self.outcomes[key]
        if outcomes is None:
            outcomes = self.outcomes[key] = {}
        if not terminal:
            if next_state not in outcomes:
                self._link(key, next_state)
            outcomes[next_state] = outcomes.get(next_state, 0) + 1
        self._refresh_successors(key)

    def _refresh_successors(self, key: int) -> None:
        n = self.count[key]
        gamma = self.gamma
        self.successors[key] = [(y, gamma * (c / n)) for y, c in self.outcomes[key].items()]

    def target(self, key: int, state_values: list[float]) -> float:
        total = self.reward[key]
        for y, w in self.successors[key]:
            total += w * state_values[y]
        return total

    def probabilities(self, key: int) -> dict[int, float]:
        """Estimated P(y | pair) for next states reached non-terminally."""
        n = self.count[key]
        return {y: c / n for y, c in (self.outcomes[key] or {}).items()}

    def to_arrays(self) -> dict[str, np.ndarray]:
        pairs = self.pairs
        lengths = [len(self.outcomes[k]) for k in pairs]
        indptr = np.zeros(len(pairs) + 1, dtype=np.int64)
        np.cumsum(lengths, out=indptr[1:])
        return {
            "pairs": np.array(pairs, dtype=np.int64),
            "count": np.array([self.count[k] for k in pairs], dtype=np.int64),
            "reward": np.array([self.reward[k] for k in pairs], dtype=np.float64),
            "outcome_indptr": indptr,
            "outcome_states": np.array([y for k in pairs for y in self.outcomes[k]], dtype=np.int64),
            "outcome_counts": np.array([c for k in pairs for c in self.outcomes[k].values()], dtype=np.int64),
            **self._predecessor_arrays(),
        }

    def load_arrays(self, arrays: dict[str, np.ndarray]) -> None:
        pairs = arrays["pairs"].tolist()
        self._load_pairs(pairs)
        indptr = arrays["outcome_indptr"].tolist()
        states = arrays["outcome_states"].tolist()
        counts = arrays["outcome_counts"].tolist()
        for i, (key, n, r) in enumerate(zip(pairs, arrays["count"].tolist(), arrays["reward"].tolist())):
            if n < 1:
                raise ValueError(f"pair {key} is listed as tried with a count of {n}")
            self.count[key] = n
            self.reward[key] = r
            lo, hi = indptr[i], indptr[i + 1]
            self.outcomes[key] = dict(zip(states[lo:hi], counts[lo:hi]))
            self._refresh_successors(key)
        self._load_predecessors(arrays)


def make_world_model(kind: str, n_states: int, n_actions: int, gamma: float) -> WorldModel:
    """The world model named ``kind`` (one of :data:`MODEL_KINDS`)."""
    if kind == "deterministic":
        return DeterministicModel(n_states, n_actions, gamma)
    if kind == "counts":
        return CountsModel(n_states, n_actions, gamma)
    raise ValueError(f"model must be one of {', '.join(repr(k) for k in MODEL_KINDS)}, got {kind!r}")
