"""The queue rules of Figure 1: threshold, promotion without duplicates, the update limit,
predecessors re-queued, and the real step's update going through the queue."""

from __future__ import annotations

import gymnasium as gym
import pytest
from gymnasium import spaces

from icarus import Icarus
from icarus.prioritized_sweeping import PriorityQueue


class Chain(gym.Env):
    """Spaces only: ``observe`` is driven by hand."""

    def __init__(self, n_states: int = 8, n_actions: int = 2) -> None:
        self.observation_space = spaces.Discrete(n_states)
        self.action_space = spaces.Discrete(n_actions)


def agent(**kwargs) -> Icarus:
    settings = dict(alpha=0.5, gamma=0.9, delta=0.0, seed=0)
    settings.update(kwargs)
    return Icarus(Chain(), **settings)


def test_queue_promotes_without_duplicating_and_never_demotes():
    queue = PriorityQueue()
    assert queue.push(7, 1.0)
    assert not queue.push(7, 0.5)  # lower: no demotion
    assert not queue.push(7, 1.0)  # equal: nothing changes
    assert queue.priority(7) == 1.0 and len(queue) == 1
    assert queue.push(7, 3.0)  # higher: promoted, still one entry
    assert queue.priority(7) == 3.0 and len(queue) == 1
    queue.push(2, 2.0)
    queue.push(9, 2.0)
    assert [queue.pop() for _ in range(3)] == [(7, 3.0), (2, 2.0), (9, 2.0)]
    assert len(queue) == 0
    with pytest.raises(IndexError, match="pop from an empty priority queue"):
        queue.pop()


def test_queue_items_and_restore_keep_pop_order():
    queue = PriorityQueue()
    for key, priority in [(4, 0.25), (1, 2.0), (3, 2.0), (4, 5.0), (0, 1.0)]:
        queue.push(key, priority)
    items = queue.items()
    assert items == [(4, 5.0), (1, 2.0), (3, 2.0), (0, 1.0)]
    other = PriorityQueue()
    other.restore(items)
    assert [other.pop() for _ in range(4)] == items


def test_a_real_step_is_queued_only_when_its_difference_exceeds_delta():
    a = agent(delta=0.5, planning_limit=0)
    a.observe(0, 0, 0.5, 1, False, False)  # e = |0.5 + 0.9 * 0 - 0| = 0.5: not above delta
    assert len(a.learner.queue) == 0
    a.observe(0, 1, 0.75, 1, False, False)  # e = 0.75 > 0.5
    assert a.learner.queue.items() == [(1, 0.75)]


def test_the_real_update_happens_through_the_queue():
    a = agent(planning_limit=0)
    a.observe(0, 0, 1.0, 1, False, False)
    assert a.q_table.values[0] == 0.0 and a.num_updates == 0  # queued, not yet updated
    a.learner.planning_limit = 1
    assert a.observe(2, 0, 0.0, 3, False, False) == 1  # this step's sweep pops the queued pair
    assert a.q_table.values[0] == 0.5 and a.num_updates == 1


def test_repeated_real_steps_promote_the_queued_pair():
    a = agent(planning_limit=0)
    a.observe(0, 0, 1.0, 1, False, False)
    a.observe(0, 0, 2.0, 1, False, False)  # the model now says reward 2: e = 2, promoted
    a.observe(0, 0, 0.25, 1, False, False)  # e = 0.25 < 2: not demoted
    assert a.learner.queue.items() == [(0, 2.0)]
    # Backed up with the model's current (last) outcome: 0.5 * 0.25.
    a.learner.sweep(1)
    assert a.q_table.values[0] == 0.125


def test_planning_stops_at_the_limit_and_pops_the_highest_priorities_first():
    a = agent(planning_limit=0, alpha=1.0)
    rewards = {0: 0.1, 1: 0.5, 2: 0.3, 3: 0.9, 4: 0.7}
    for state, reward in rewards.items():
        a.observe(state, 0, reward, 7, True, False)  # terminal: no predecessor links
    a.learner.planning_limit = 3
    assert a.observe(6, 0, 0.0, 6, True, False) == 0 + 3  # e = 0: not queued; 3 queued pairs popped
    updated = {s for s in rewards if a.q_table.values[s * 2] != 0.0}
    assert updated == {3, 4, 1}
    assert [key for key, _ in a.learner.queue.items()] == [2 * 2, 0]
    assert a.num_updates == 3


def test_predecessors_are_requeued_after_an_update():
    a = agent(planning_limit=1, alpha=0.5, gamma=0.9)
    a.observe(0, 1, 0.0, 1, False, False)  # e = 0: not queued; (0, 1) is now a predecessor of 1
    a.observe(1, 0, 1.0, 2, True, False)  # popped: Q(1, 0) = 0.5; V(1) = 0.5
    assert a.q_table.values[2] == 0.5
    # (0, 1) re-prioritised: e = |0 + 0.9 * 0.5 - 0| = 0.45
    assert a.learner.queue.items() == [(1, 0.45)]
    a.observe(5, 0, 0.0, 5, True, False)
    assert a.q_table.values[1] == pytest.approx(0.5 * 0.45)


def test_predecessors_are_requeued_even_when_the_updated_value_is_not_the_maximum():
    # Figure 1 re-prioritises every predecessor after every update, whether or not V(x') moved.
    a = agent(planning_limit=10, alpha=0.5, gamma=1.0, delta=0.01)
    a.observe(1, 0, 4.0, 2, True, False)  # popped once: Q(1, 0) = 2 (no predecessors yet)
    assert a.q_table.values[2] == 2.0
    a.observe(0, 0, 0.0, 1, False, False)  # (0, 0) -> 1: e = 2, popped: Q(0, 0) = 1
    assert a.q_table.values[0] == 1.0
    # A lower-valued action of state 1 is updated: V(1) stays 2, yet predecessor (0, 0), whose
    # difference is still 1 after its own half-step, is queued again and updated.
    a.observe(1, 1, -1.0, 3, True, False)
    assert a.q_table.values[3] == -0.5
    assert a.q_table.values[0] == 1.5
