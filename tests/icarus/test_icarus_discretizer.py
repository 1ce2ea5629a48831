"""The discretiser: edges, clipping, index order, bad specs, percept names."""

from __future__ import annotations

import numpy as np
import pytest

from icarus.interface import Discretizer, EnvironmentInterface

NAMES = ("speed", "gap_ahead", "lane")


def test_edges_inner_boundaries_and_clipping():
    d = Discretizer(NAMES, {"speed": [0, 10, 20, 40]})
    assert d.n_states == 3
    values = [-5, 0, 9.99, 10, 19.99, 20, 40, 1e9]
    assert [d.index([v, 0, 0]) for v in values] == [0, 0, 0, 1, 1, 2, 2, 2]


def test_uniform_bins_are_linspace_edges():
    d = Discretizer(NAMES, {"gap_ahead": {"low": 0, "high": 100, "bins": 4}})
    assert d.to_spec() == {"gap_ahead": [0.0, 25.0, 50.0, 75.0, 100.0]}
    assert d.index(np.array([999.0, 60.0, 1.0], dtype=np.float32)) == 2


def test_index_is_row_major_in_the_environments_percept_order():
    # listed out of order: the index still follows NAMES (speed most significant)
    d = Discretizer(NAMES, {"lane": [0, 1, 2, 3], "speed": [0, 10, 20]})
    assert d.names == ("speed", "lane") and d.sizes == (2, 3) and d.n_states == 6
    for speed, lane in [(0, 0), (15, 0), (5, 2.5), (15, 1)]:
        expected = np.ravel_multi_index((d.bin_of("speed", speed), d.bin_of("lane", lane)), d.sizes)
        assert d.index([speed, 123.0, lane]) == expected
    assert d.index([15, 0, 1]) == 1 * 3 + 1


def test_unlisted_percepts_are_ignored():
    d = Discretizer(NAMES, {"speed": [0, 10, 20]})
    assert d.index([5, 0, 0]) == d.index([5, 1e6, -7])


@pytest.mark.parametrize(
    ("bins", "message"),
    [
        (
            {"sped": [0, 1]},
            "discretizer names unknown percept 'sped'; the environment's percepts are: speed, gap_ahead, lane",
        ),
        ({}, "discretizer must map at least one percept name to its bins; percepts: speed, gap_ahead, lane"),
        ({"speed": [3]}, "discretizer bins for percept 'speed': need at least 2 edges (1 bin), got [3.0]"),
        (
            {"speed": [0, 2, 2]},
            "discretizer bins for percept 'speed': edges must be strictly increasing, got [0.0, 2.0, 2.0]",
        ),
        ({"speed": [0, float("inf")]}, "discretizer bins for percept 'speed': edges must be finite, got [0.0, inf]"),
        (
            {"speed": {"low": 0, "high": 10}},
            "discretizer bins for percept 'speed': a mapping needs exactly the keys 'low', 'high' and 'bins', got ['high', 'low']",
        ),
        (
            {"speed": {"low": 5, "high": 1, "bins": 2}},
            "discretizer bins for percept 'speed': need finite 'low' < 'high', got low=5, high=1",
        ),
        (
            {"speed": {"low": 0, "high": 1, "bins": 0}},
            "discretizer bins for percept 'speed': 'bins' must be an integer >= 1, got 0",
        ),
        (
            {"speed": "0,1,2"},
            "discretizer bins for percept 'speed': expected a list of bin edges or {low, high, bins}, got '0,1,2'",
        ),
        ({"speed": [0, "x"]}, "discretizer bins for percept 'speed': edges must be numbers, got [0, 'x']"),
    ],
)
def test_bad_specs_say_what_is_allowed(bins, message):
    with pytest.raises(ValueError) as error:
        Discretizer(NAMES, bins)
    assert str(error.value) == message


def test_bad_observations_are_refused():
    d = Discretizer(NAMES, {"speed": [0, 10, 20]})
    with pytest.raises(ValueError, match=r"observation has 2 values, expected 3 percepts \(speed, gap_ahead, lane\)"):
        d.index([1.0, 2.0])
    with pytest.raises(ValueError, match="observation percept 'speed' is NaN; cannot discretise it"):
        d.index([float("nan"), 0, 0])


def test_percept_names_come_from_the_env_or_default_to_indices():
    from gymnasium import spaces
    from test_icarus_agent import BoxEnv

    named = EnvironmentInterface.from_env(BoxEnv(), {"gap_ahead": [0, 50, 100]})
    assert named.discretizer.percept_names == ("speed", "gap_ahead")
    unnamed = EnvironmentInterface(spaces.Box(0, 1, shape=(3,)), spaces.Discrete(2), discretizer={"2": [0, 0.5, 1]})
    assert unnamed.discretizer.percept_names == ("0", "1", "2")
    assert unnamed.state(np.array([0.9, 0.9, 0.7])) == 1
