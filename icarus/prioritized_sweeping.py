"""Planning by prioritized sweeping: the reinforcement learner of the paper's Figure 1.

After each real step (steps 3.4-3.7 of Figure 1):

1. the world model has recorded the tuple (step 3.4, done by the caller);
2. the prediction difference ``e = |r + gamma V(y) - Q(x, a)|`` is computed (step 3.5) from the
   model's backup (the expected backup for the ``counts`` model);
3. the pair is queued when ``e`` *exceeds* the threshold ``delta`` (step 3.6). The paper prints
   "If e < delta", a typo: Moore & Atkeson (1993), Peng & Williams (1993) and Sutton & Barto
   (2018, section 8.4) all queue a pair when its priority is *above* the threshold, and queueing
   only the unsurprising transitions would never propagate a reward. If the pair is already
   queued it is promoted when ``e`` is higher than its priority: never duplicated, never demoted;
4. up to ``planning_limit`` updates follow (step 3.7), each popping the highest-priority pair,
   applying ``Q(x', a') += alpha (r' + gamma V(y') - Q(x', a'))`` and re-prioritising *every*
   predecessor of ``x'`` by the rule of step 3.6.

The real step's own Q update therefore happens through the queue, as in Figure 1: the real pair
is queued in step 3.6 and, being the most surprising, normally popped first in 3.7. A real
transition whose ``e`` does not exceed ``delta`` causes no update at all, and with
``planning_limit=0`` nothing is ever learned.

With ``one_over_n`` each update of a pair tried ``n`` times in the real environment uses the rate
``max(alpha, 1/n)`` instead of ``alpha`` (``IcarusConfig.learning_rate_schedule``).

The queue holds pair keys; a popped pair is backed up with the model's *current* outcome (for the
deterministic model that is the last tuple experienced, so a promotion by a newer tuple of the
same pair updates with the newer tuple).
"""

from __future__ import annotations

import heapq

from icarus.q_table import QTable
from icarus.world_model import CountsModel, DeterministicModel, WorldModel


class PriorityQueue:
    """A max-priority queue of pair keys under Figure 1's rules: insert, or promote, never demote.

    A binary heap (:mod:`heapq`) of ``(-priority, key)`` entries with lazy deletion: promoting a
    key pushes a new entry and points ``entries[key]`` at it, so the old entry becomes stale and is
    skipped when it surfaces (the identity test ``entries[key] is entry``). A key therefore has at
    most one live entry: it is never duplicated. Equal priorities pop lowest key first.
    :meth:`compact` drops stale entries; the planner calls it when they outnumber the live ones.

    ``heap`` and ``entries`` are read and written directly by :meth:`PrioritizedSweeping.sweep`,
    which inlines :meth:`push` and :meth:`pop` for speed (measured: 2-tuples push and pop
    about a third faster than 3-tuples with an insertion counter).
    """

    def __init__(self) -> None:
        self.heap: list[tuple[float, int]] = []
        #: key -> its live heap entry
        self.entries: dict[int, tuple[float, int]] = {}

    def __len__(self) -> int:
        return len(self.entries)

    def __contains__(self, key: int) -> bool:
        return key in self.entries

    def priority(self, key: int) -> float | None:
        """The key's priority, or None when it is not queued."""
        entry = self.entries.get(key)
        return None if entry is None else -entry[0]

    def push(self, key: int, priority: float) -> bool:
        """Queue ``key`` with ``priority``, or promote it if queued lower; True if anything changed."""
        current = self.entries.get(key)
        if current is not None and priority <= -current[0]:
            return False
        entry = (-priority, key)
        self.entries[key] = entry
        heapq.heappush(self.heap, entry)
        return True

    def pop(self) -> tuple[int, float]:
        """Remove and return ``(key, priority)`` of the highest-priority key."""
        heap, entries = self.heap, self.entries
        while heap:
            entry = heapq.heappop(heap)
            key = entry[1]
            if entries.get(key) is entry:
                del entries[key]
                return key, -entry[0]
        raise IndexError("pop from an empty priority queue")

    def items(self) -> list[tuple[int, float]]:
        """Live ``(key, priority)`` pairs in pop order."""
        return [(key, -neg) for neg, key in sorted(self.entries.values())]

    def restore(self, items: list[tuple[int, float]]) -> None:
        """Replace the contents by the output of :meth:`items`."""
        self.entries = {key: (-priority, key) for key, priority in items}
        self.heap = []
        self.compact()

    def compact(self) -> None:
        """Drop stale heap entries, in place (pop order is unchanged)."""
        self.heap[:] = self.entries.values()
        heapq.heapify(self.heap)


class PrioritizedSweeping:
    """Q-learning with planning by prioritized sweeping (Figure 1, steps 3.5-3.7).

    :param q_table: the Q-values it updates
    :param model: the world model it plans with (records are added by the caller)
    :param alpha: learning rate of every update (the floor of the ``one_over_n`` rate)
    :param delta: queueing threshold; a pair is queued when its prediction difference exceeds it
    :param planning_limit: maximum number of updates after each real step
    :param one_over_n: learning rate ``max(alpha, 1/n)``, n the pair's real tries (the model's ``count``)
    """

    def __init__(
        self,
        q_table: QTable,
        model: WorldModel,
        *,
        alpha: float,
        delta: float,
        planning_limit: int,
        one_over_n: bool,
    ) -> None:
        self.q_table = q_table
        self.model = model
        self.alpha = alpha
        self.delta = delta
        self.planning_limit = planning_limit
        self.one_over_n = one_over_n
        self.queue = PriorityQueue()
        if not isinstance(model, DeterministicModel | CountsModel):  # pragma: no cover - the only two kinds
            raise TypeError(f"no sweep for model {type(model).__name__}")

    def learn(self, key: int, next_state: int, reward: float, terminal: bool) -> int:
        """Steps 3.5-3.7 for the real pair ``key`` (already recorded); returns the updates made.

        ``next_state``, ``reward`` and ``terminal`` are unused: the model, which has just recorded
        them, supplies the backup.
        """
        q = self.q_table
        e = abs(self.model.target(key, q.state_values) - q.values[key])
        if e > self.delta:
            self.queue.push(key, e)
        return self.sweep(self.planning_limit)

    def sweep(self, limit: int) -> int:
        """Up to ``limit`` queue pops, each a backup of the popped pair and a re-prioritisation of
        its state's predecessors; returns the number of updates made.

        One loop for both models, with :class:`PriorityQueue`'s pop and :meth:`QTable.update`
        inlined for speed (``benchmarks/planning_speed.py``); the model's backup and the
        predecessors' re-queueing are one call per pop (closures bound once per sweep). The
        backups are the model's ``target`` written out: the deterministic model's
        ``r + discount * V(y)``, or the counts model's expectation. A
        deterministic predecessor link holds the transition's reward, so its backup is
        ``r + gamma * v`` (linked transitions are non-terminal); a counts predecessor is backed up
        in full.
        """
        q = self.q_table
        values, state_values, n_actions = q.values, q.state_values, q.n_actions
        model = self.model
        expected = isinstance(model, CountsModel)
        target_of = (_expected_target if expected else _sampled_target)(model, state_values)
        requeue = _expected_requeue(self) if expected else _deterministic_requeue(self)
        predecessors = model.predecessors
        queue = self.queue
        heap, entries = queue.heap, queue.entries
        get = entries.get
        heappop = heapq.heappop
        alpha = self.alpha
        counts = model.count if self.one_over_n else None  # the tries per pair, for max(alpha, 1/n)
        # Stale entries are dropped whenever they make up more than half the heap.
        cap = 2 * len(entries) + 1024
        done = 0
        while done < limit and entries:
            entry = heappop(heap)
            key = entry[1]
            if get(key) is not entry:
                continue  # stale: the key was promoted since this entry was pushed
            del entries[key]
            if len(heap) > cap:
                queue.compact()
                cap = 2 * len(heap) + 1024
            rate = alpha if counts is None else max(alpha, 1.0 / counts[key])
            old = values[key]
            new = old + rate * (target_of(key) - old)
            values[key] = new
            done += 1
            state = key // n_actions
            v = state_values[state]
            if new > v:
                state_values[state] = v = new
            elif old == v and new < old:
                start = state * n_actions
                state_values[state] = v = max(values[start : start + n_actions])
            preds = predecessors[state]
            if preds:
                requeue(preds, v)
        return done


def _sampled_target(model: DeterministicModel, state_values: list[float]):
    """``key -> r + discount * V(y)``, the deterministic model's backup."""
    reward, discount, next_state = model.reward, model.discount, model.next_state
    return lambda key: reward[key] + discount[key] * state_values[next_state[key]]


def _expected_target(model: CountsModel, state_values: list[float]):
    """``key -> r + sum_y w * V(y)``, the counts model's expected backup."""
    reward, successors = model.reward, model.successors

    def target(key: int) -> float:
        value = reward[key]
        for y, w in successors[key]:
            value += w * state_values[y]
        return value

    return target


def _deterministic_requeue(learner: PrioritizedSweeping):
    """``(preds, v) ->`` queue every predecessor ``p`` (link reward ``r``) whose backup
    ``r + gamma * v`` moved by more than delta; the lookups bound once per sweep."""
    values, delta = learner.q_table.values, learner.delta
    entries, heap = learner.queue.entries, learner.queue.heap
    get, heappush = entries.get, heapq.heappush
    gamma = learner.model.gamma

    def requeue(preds: dict[int, float], v: float) -> None:
        gv = gamma * v
        for p, r in preds.items():
            e = r + gv - values[p]
            if e < 0.0:
                e = -e
            if e > delta:
                current = get(p)
                if current is None or e > -current[0]:
                    entry = (-e, p)
                    entries[p] = entry
                    heappush(heap, entry)

    return requeue


def _expected_requeue(learner: PrioritizedSweeping):
    """``(preds, v) ->`` queue every predecessor whose full expected backup moved by more than
    delta (``v`` unused); the lookups bound once per sweep."""
    q = learner.q_table
    values, state_values, delta = q.values, q.state_values, learner.delta
    reward, successors = learner.model.reward, learner.model.successors
    entries, heap = learner.queue.entries, learner.queue.heap
    get, heappush = entries.get, heapq.heappush

    def requeue(preds, v: float) -> None:
        for p in preds:
            e = reward[p]
            for y, w in successors[p]:
                e += w * state_values[y]
            e -= values[p]
            if e < 0.0:
                e = -e
            if e > delta:
                current = get(p)
                if current is None or e > -current[0]:
                    entry = (-e, p)
                    entries[p] = entry
                    heappush(heap, entry)

    return requeue
