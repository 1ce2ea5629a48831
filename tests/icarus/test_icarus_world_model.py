"""The internal world model: last outcomes, stale predecessor links, counts, known states."""

from __future__ import annotations

import numpy as np
import pytest

from icarus.q_table import QTable
from icarus.world_model import CountsModel, DeterministicModel, make_world_model


def test_deterministic_model_removes_the_stale_predecessor_when_an_outcome_changes():
    model = DeterministicModel(n_states=4, n_actions=2, gamma=0.9)
    key = 0 * 2 + 1
    model.record(key, 1, 0.5, False)
    assert model.predecessor_keys(1) == [key]
    model.record(key, 2, -1.0, False)  # the same pair now leads to 2
    assert model.predecessor_keys(1) == []
    assert model.predecessor_keys(2) == [key]
    assert model.outcome(key) == (2, -1.0, False)
    model.record(key, 3, 1.0, True)  # and now ends the episode: no link at all
    assert model.predecessor_keys(2) == [] and model.predecessor_keys(3) == []
    assert model.outcome(key) == (3, 1.0, True)
    assert model.pairs == [key]


def test_deterministic_model_with_gamma_zero_still_tracks_links():
    model = DeterministicModel(n_states=3, n_actions=1, gamma=0.0)
    model.record(0, 1, 0.0, False)
    model.record(0, 2, 0.0, False)
    assert model.predecessor_keys(1) == [] and model.predecessor_keys(2) == [0]


def test_counts_model_keeps_every_outcome_and_averages_rewards():
    model = CountsModel(n_states=3, n_actions=1, gamma=0.5)
    for nxt, reward, terminal in [(1, 1.0, False), (2, 3.0, False), (1, 2.0, False), (0, 6.0, True)]:
        model.record(0, nxt, reward, terminal)
    assert model.count[0] == 4
    assert model.reward[0] == pytest.approx(3.0)
    assert model.probabilities(0) == {1: 0.5, 2: 0.25}
    assert model.predecessor_keys(1) == [0] and model.predecessor_keys(2) == [0]
    assert model.predecessor_keys(0) == []  # the terminal outcome does not bootstrap: no link
    values = [0.0, 10.0, 20.0]
    assert model.target(0, values) == pytest.approx(3.0 + 0.5 * (0.5 * 10.0 + 0.25 * 20.0))


def test_known_states_are_the_ones_with_a_tried_action():
    model = DeterministicModel(n_states=3, n_actions=2, gamma=0.9)
    model.record(1 * 2 + 0, 2, 0.0, False)
    assert [model.is_known(s) for s in range(3)] == [False, True, False]


@pytest.mark.parametrize("kind", ["deterministic", "counts"])
def test_model_arrays_round_trip_with_order(kind):
    rng = np.random.default_rng(5)
    model = make_world_model(kind, 6, 3, 0.9)
    for _ in range(60):
        model.record(int(rng.integers(18)), int(rng.integers(6)), float(rng.normal()), bool(rng.random() < 0.2))
    copy = make_world_model(kind, 6, 3, 0.9)
    copy.load_arrays(model.to_arrays())
    assert copy.pairs == model.pairs
    assert [p or None for p in copy.predecessors] == [p or None for p in model.predecessors]
    assert list(copy.known) == list(model.known)
    values = rng.normal(size=6).tolist()
    assert [copy.target(k, values) for k in model.pairs] == [model.target(k, values) for k in model.pairs]


def test_unknown_model_kind_is_refused():
    with pytest.raises(ValueError, match=r"model must be one of 'deterministic', 'counts', got 'linear'"):
        make_world_model("linear", 2, 2, 0.9)


def test_q_table_keeps_v_exact_when_the_maximum_decreases():
    q = QTable(2, 3)
    q.update(0, 4.0, 1.0)
    q.update(1, 2.0, 1.0)
    assert q.state_values == [4.0, 0.0]
    q.update(0, -1.0, 1.0)  # the maximum falls: V rescans the row
    assert q.state_values == [2.0, 0.0]
    q.update(5, -3.0, 0.5)
    assert q.state_values == [2.0, 0.0] and q.row(1) == [0.0, 0.0, -1.5]


def test_q_table_refuses_an_empty_or_huge_table():
    with pytest.raises(ValueError, match="a Q-table needs at least 1 state and 1 action, got 0 x 4"):
        QTable(0, 4)
    with pytest.raises(ValueError, match="use fewer discretiser bins"):
        QTable(10**7, 21)
