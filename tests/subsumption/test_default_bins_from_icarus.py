"""The subsumption stacks take their modules' default bins from Icarus' table (``icarus.default_bins``):
the numbers are the ones the stacks shipped with (known answers written out here)."""

from __future__ import annotations

from subsumption.stack_config import DEFAULT_DISCRETIZER, StackConfig
from subsumption.street_layers import street_stack


def test_the_default_stacks_bins_are_the_shipped_multilane_bins():
    assert DEFAULT_DISCRETIZER == {
        "speed": [0, 10, 20, 30, 40, 50, 58.75, 63.75, 66, 71.25, 80, 100, 121],
        "gap_ahead": [0, 25, 50, 100, 200, 350, 499.9, 501],
        "lane_index": [-0.5, 0.5, 1.5, 2.5],
        "gap_ahead_left": [0, 0.5, 50, 200, 501],
        "gap_behind_left": [0, 0.5, 30, 501],
        "gap_ahead_right": [0, 0.5, 50, 200, 501],
        "gap_behind_right": [0, 0.5, 30, 501],
    }
    assert StackConfig().discretizer["gap_ahead"] == [0, 25, 50, 100, 200, 350, 499.9, 501]


def test_the_street_stacks_bins_are_the_street_table():
    bins = street_stack(("speed", "gap_ahead", "distance_to_stop_line", "light_state"))["discretizer"]
    assert bins == {
        "speed": [-0.1, 1.25, 6.25, 13.75, 21.25, 28.75, 33.75, 38.75, 41.25, 43.75, 48.75, 60, 121],
        "gap_ahead": [0, 25, 50, 100, 200, 499.9, 501],
        "distance_to_stop_line": [0, 10, 20, 30, 50, 80, 120, 150, 499.9, 501],
        "light_state": [-0.5, 0.5, 1.5, 2.5, 3.5],
    }
