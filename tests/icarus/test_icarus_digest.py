"""Bit-for-bit learning: SHA-256 digests of what Icarus has learned after fixed runs.

Each case trains a seeded agent for a few thousand steps on a Pharos/R env and hashes the Q-table,
the world model's arrays, the priority queue, the update count and the actions ``predict`` then
gives (random and greedy) along a fixed observation sequence. The known answers were computed on
the code before the learner settings (``initial_q``, ``untried_actions``,
``learning_rate_schedule``), the ``allowed_actions`` hook and the merged sweep loop were added, so
with every setting at its default nothing any agent learns or does may change by a single bit.
"""

from __future__ import annotations

import hashlib

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401 - registers the Pharos/R ids
from icarus import Icarus
from icarus.active_agent import ActiveIcarus

STEPS = 5_000
PROBES = 200
#: world-model members added after the known answers were computed: left out of the digest (the
#: deterministic model's tries per pair; the test checks them on their own)
ADDED_MEMBERS = {"deterministic": {"count"}, "counts": set()}


def learned_digest(agent: Icarus, env_id: str) -> str:
    h = hashlib.sha256()
    h.update(agent.q_table.to_array().tobytes())
    added = ADDED_MEMBERS[agent.world_model.kind]
    for name, array in sorted(agent.world_model.to_arrays().items()):
        if name in added:
            continue
        h.update(name.encode())
        h.update(np.ascontiguousarray(array).tobytes())
    queue = getattr(agent.learner, "queue", None)
    if queue is not None:
        h.update(repr(queue.items()).encode())
    h.update(str(agent.num_updates).encode())
    probe = gym.make(env_id)
    obs, _ = probe.reset(seed=123)
    for i in range(PROBES):
        action, _ = agent.predict(obs)
        greedy, _ = agent.predict(obs, deterministic=True)
        h.update(np.array([action, greedy], dtype=np.int64).tobytes())
        obs, _, terminated, truncated, _ = probe.step(int(action) if i % 2 else int(greedy))
        if terminated or truncated:
            obs, _ = probe.reset()
    probe.close()
    return h.hexdigest()


CASES = {
    "accel-default": (Icarus, "pharos-accel-v0", {}),
    "accel-counts": (Icarus, "pharos-accel-v0", {"model": "counts"}),
    "accel-dyna": (Icarus, "pharos-accel-v0", {"planning": "dyna"}),
    "accel-none": (Icarus, "pharos-accel-v0", {"planning": "none"}),
    "accel-bias-alpha": (Icarus, "pharos-accel-v0", {"bias_from_past_experience": True, "alpha": 0.5}),
    "accel-counts-bias": (Icarus, "pharos-accel-v0", {"model": "counts", "bias_from_past_experience": True}),
    "active-suppress": (ActiveIcarus, "pharos-multilane-active-v0", {"aliasing_threshold": 0.1}),
    "active-counts": (ActiveIcarus, "pharos-multilane-active-v0", {"model": "counts"}),
    "active-bias": (ActiveIcarus, "pharos-multilane-active-v0", {"bias_from_past_experience": True}),
}

KNOWN = {
    "accel-bias-alpha": "f48d514a43f0928262fcdb2311c5540db4f9368483dc5d49480f6131fa70af78",
    "accel-counts": "e2d1d85e8af6ba37fdd83efdd1dc75b682ec1df637d3baba52e554f6eb0ee510",
    "accel-counts-bias": "172a239ae8f199e9344b5f183bcb061088d6e39630cc0edb0cd2d0fbaeb779be",
    "accel-default": "5cad6a4fedc60327df90bcd898ca8d8dae6ceb60c3d36490697e47fc62180b81",
    "accel-dyna": "c2f05b71244b09d89d3f23cb0de5ae0adb46beabe5553fb7704df273139dfe25",
    "accel-none": "fc9abf46030f402a4fdcc07e2396013753d63d5a100c6596242f8b48152c0bdb",
    "active-bias": "7d29a2696fb74749c012e0cf45291530c8b2f22d793b152c37f071644bd71fc5",
    "active-counts": "3ef1e5c843d48dad5b0fc833195d01f540fb5495b4a3d4a2dd5e1fe6adf2f263",
    "active-suppress": "29cc52c52b8d42ae0b93a0f81768a60fedd42085cf4f96394a6cbeb811ee9522",
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_learning_is_unchanged_bit_for_bit(case):
    cls, env_id, kwargs = CASES[case]
    agent = cls(gym.make(env_id), seed=7, **kwargs).learn(STEPS)
    assert learned_digest(agent, env_id) == KNOWN[case]
    # Every real step is one try of one pair.
    assert sum(agent.world_model.count) == STEPS
