"""Icarus' default bins on every Pharos/R id (``icarus.default_bins``), against the bins each id gave as
its env's ``default_discretizer`` before the bins moved from ``envs`` to the agent: known answers recorded
then (default_bins_known_answers.json) for the default config and a few others (lanes_count 2/4, a 300 ft
sensor range, the street presets, v1 with and without ``fine_gap_bins``, the opt-in closing-speed
percepts, the active ids with ``fine_gap_bins``)."""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym
import pytest

import envs
from icarus.default_bins import TASK_FACTS, pharos_default_bins
from icarus.interface import default_discretizer_of

CASES = json.loads((Path(__file__).with_name("default_bins_known_answers.json")).read_text())


@pytest.mark.parametrize(("env_id", "config", "bins"), CASES, ids=[f"{c[0]}-{json.dumps(c[1])}" for c in CASES])
def test_default_bins_are_the_recorded_known_answers(env_id, config, bins):
    assert default_discretizer_of(gym.make(env_id, config=config)) == bins


def test_the_known_answers_cover_every_registered_pharos_id():
    assert {case[0] for case in CASES} == set(envs.ENV_IDS) - {"pharos-remote-v0"}


def test_an_env_with_no_road_kind_has_no_pharos_default_bins():
    assert pharos_default_bins({"road_kind": None, "percept_names": ("speed",), "sensor_range_ft": 500.0}) is None


def test_an_envs_own_default_discretizer_wins_over_the_pharos_table():
    env = gym.make("pharos-accel-v0")
    env.unwrapped.default_discretizer = {"speed": [0, 66, 121]}
    assert default_discretizer_of(env) == {"speed": [0, 66, 121]}


def test_the_env_exposes_task_facts_not_bins():
    env = gym.make("pharos-multilane-active-v0").unwrapped
    assert not hasattr(env, "default_discretizer")
    facts = {name: getattr(env, name) for name in TASK_FACTS}
    assert facts["road_kind"] == "highway" and facts["lane_changes"] is True and facts["none_reading"] == -1000.0
    assert facts["sensor_range_ft"] == 500.0 and facts["fine_gap_bins"] is False
    assert set(facts["sensed_percepts"]) < set(facts["percept_names"])
