"""Icarus' default bins on every Pharos/R id, against the bins each id gave (as its env's
``default_discretizer``) before the bins moved from ``envs`` to the agent: recorded known answers for the
default config and a few others (lanes_count 2/4, a 300 ft sensor range, the street presets, v1 with and
without ``fine_gap_bins``, the opt-in closing-speed percepts)."""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym
import pytest

import envs  # noqa: F401

CASES = json.loads((Path(__file__).with_name("default_bins_known_answers.json")).read_text())


def default_bins(env) -> dict:
    return env.unwrapped.default_discretizer


@pytest.mark.parametrize(("env_id", "config", "bins"), CASES, ids=[f"{c[0]}-{json.dumps(c[1])}" for c in CASES])
def test_default_bins_are_the_recorded_known_answers(env_id, config, bins):
    assert default_bins(gym.make(env_id, config=config)) == bins


def test_the_known_answers_cover_every_registered_pharos_id():
    assert {case[0] for case in CASES} == set(envs.ENV_IDS) - {"pharos-remote-v0"}
