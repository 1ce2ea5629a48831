"""Every random stream of an experiment, from one ``np.random.SeedSequence`` per run.

A run's seed ``s`` (the experiment's ``seed``, ``--seed``, or ``first_seed + i`` in a sweep) is the
entropy of the run's tree, ``SeedSequence(s)``:

* the **training env** is seeded with ``s`` at the agent's first reset, as SB3 algorithms seed
  their env; gymnasium turns that into a generator on ``SeedSequence(s)`` itself, the root;
* the **agent's own streams** are the root's children, as each agent spawns them from ``s``
  (Icarus: ``policy``, ``planning``, ``predict``; the subsumption stack: one per layer; SB3's DQN
  seeds torch and its action space from ``s``), exactly what ``Icarus(env, seed=s)`` gives a
  library user;
* the **runner's streams** (:data:`STREAMS`: in-training evaluation laps, the final held-out
  laps of a comparison, the fresh lap after a resume, the bootstrap of an analysis) live under
  spawn key ``(RUNNER_KEY, stream)`` of the same tree, and lap ``k`` of a stream under
  ``(RUNNER_KEY, stream, k)``. ``RUNNER_KEY`` is far above any child index an agent spawns
  (they count from 0), so no two streams of any run can share numbers, and no stream of one run
  can be another run's: different seeds are different trees.

Lap seeds are handed to ``env.reset(seed=...)`` as 32-bit integers drawn from their node.

**Training laps and held-out laps.** On a task whose traffic varies (``pharos-*-v1``: drawn from the
env's generator at every reset) a lap is its reset's generator state. Training lap ``k`` of run ``s``
is the ``k``-th reset of the training env: the agent's first reset is seeded with ``s`` and later
ones continue that generator (gymnasium's generator on ``SeedSequence(s)``), so the training laps are
the stream of the root itself, and :func:`training_lap_seeds` replays them on a fresh env (``[s,
None, None, ...]``: the first reset seeded, the rest continuing; the env draws from its generator
only at reset). Evaluation laps (``evaluation``, ``final_evaluation``) are reset with seeds drawn from
the runner's nodes: each a fresh generator on another ``SeedSequence``, never the root's stream, so
no evaluation lap is a training lap (:func:`lap_seed` also refuses to hand out the run seed itself,
which would replay training lap 0; tests/lab/run/test_seeding.py checks the first 1000 runs).
"""

from __future__ import annotations

import numpy as np

#: the runner's branch of every run's SeedSequence tree ("ICAR" in ASCII)
RUNNER_KEY = 0x49434152
#: the runner's streams, by spawn key under RUNNER_KEY (append only: the index is the key)
STREAMS = ("evaluation", "final_evaluation", "resume", "analysis", "tuning")
#: streams whose laps must be held out (never a training lap)
HELD_OUT = ("evaluation", "final_evaluation")


def stream(seed: int, name: str) -> np.random.SeedSequence:
    """The node of runner stream ``name`` in run ``seed``'s tree."""
    return np.random.SeedSequence(int(seed), spawn_key=(RUNNER_KEY, STREAMS.index(name)))


def lap_seed(seed: int, name: str, index: int) -> int:
    """The ``env.reset`` seed of lap (or item) ``index`` of stream ``name`` of run ``seed``."""
    node = np.random.SeedSequence(int(seed), spawn_key=(RUNNER_KEY, STREAMS.index(name), int(index)))
    value = int(node.generate_state(1, dtype=np.uint32)[0])
    if name in HELD_OUT and value == int(seed):  # would replay training lap 0; never happens for seeds 0..999
        raise ValueError(f"held-out lap {index} of stream {name!r} of run {seed} would be training lap 0")
    return value


def lap_seeds(seed: int, name: str, count: int) -> list[int]:
    """Seeds of laps ``0 .. count - 1`` of stream ``name`` of run ``seed``."""
    return [lap_seed(seed, name, k) for k in range(count)]


def training_lap_seeds(seed: int, count: int) -> list[int | None]:
    """Reset seeds that replay training laps ``0 .. count - 1`` of run ``seed`` on a fresh env."""
    return [int(seed)] + [None] * (int(count) - 1) if count > 0 else []


def generator(seed: int, name: str) -> np.random.Generator:
    """A generator on stream ``name`` of run ``seed`` (e.g. an analysis's bootstrap)."""
    return np.random.default_rng(stream(seed, name))
