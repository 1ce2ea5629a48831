"""Icarus' interface with the external environment (paper Figure 2): percepts in, commands out.

Icarus "requests information ... about the robot's speed and the distance to the next car"
(section 3) and its "learning module discretises these values and uses them to index an array of
Q-values". This module does both halves: :class:`Discretizer` turns a percept vector into a table
row, :class:`EnvironmentInterface` maps an env's spaces to table rows and columns. It reads only
the env's spaces (``observation_space``, ``action_space``, and ``percept_names`` when the env has
them), so it serves an env in another process (``pharos-remote-v0``) or inside a ``VecEnv``
exactly as a local one.

**Discretisation.** Each *listed* percept gets bins; percepts not listed are ignored, so that a
subsumption module can read only the percepts it needs. A bin spec is either

* a list of bin edges ``[e0, e1, ..., ek]`` (at least two, strictly increasing, finite): ``k`` bins
  ``[e0, e1), [e1, e2), ..., [e(k-1), ek]``; or
* a mapping ``{"low": lo, "high": hi, "bins": k}``: ``k`` equal-width bins between ``lo`` and
  ``hi`` (the edges are ``numpy.linspace(lo, hi, k + 1)``).

A value on an inner edge falls in the bin above it; values below ``e0`` fall in the first bin and
values above ``ek`` in the last one. The state index is mixed-radix over the listed percepts
taken in the environment's percept order, the first one most significant (row-major, as
:func:`numpy.ravel_multi_index`).

**Spaces.**

* Actions: a ``Discrete(n, start=s)`` space; action index ``i`` in ``0..n-1`` is the env action
  ``s + i``.
* ``Discrete(n, start=s)`` observations are table indices directly (``obs - s``).
* 1-D ``Box`` observations go through a :class:`Discretizer` with the bins given in config, or,
  when the config gives none, the env's own ``default_discretizer`` mapping if it has one, else
  Icarus' default bins for the Pharos/R envs, picked from their task facts (``icarus.default_bins``);
  percept names come from the env's
  ``percept_names`` when present, else the dimensions are named ``"0"``, ``"1"``, ...
"""

from __future__ import annotations

import itertools
import math
from bisect import bisect_right
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from gymnasium import spaces

from icarus.default_bins import TASK_FACTS, pharos_default_bins
from icarus_common.sb3_surface import env_attribute

BinSpec = Sequence[float] | Mapping[str, float | int]


def _is_number(value) -> bool:
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)


def bin_edges(name: str, spec: BinSpec) -> list[float]:
    """The explicit edges of one percept's bin spec; ``ValueError`` naming ``name`` if invalid."""
    if isinstance(spec, Mapping):
        if set(spec) != {"low", "high", "bins"}:
            raise ValueError(
                f"discretizer bins for percept {name!r}: a mapping needs exactly the keys "
                f"'low', 'high' and 'bins', got {sorted(map(str, spec))}"
            )
        low, high, bins = spec["low"], spec["high"], spec["bins"]
        if not all(_is_number(v) for v in (low, high)):
            raise ValueError(
                f"discretizer bins for percept {name!r}: 'low' and 'high' must be numbers, got "
                f"low={low!r}, high={high!r}"
            )
        if isinstance(bins, bool) or not isinstance(bins, (int, np.integer)) or bins < 1:
            raise ValueError(f"discretizer bins for percept {name!r}: 'bins' must be an integer >= 1, got {bins!r}")
        if not (math.isfinite(low) and math.isfinite(high) and low < high):
            raise ValueError(
                f"discretizer bins for percept {name!r}: need finite 'low' < 'high', got low={low!r}, high={high!r}"
            )
        return np.linspace(float(low), float(high), int(bins) + 1).tolist()
    if isinstance(spec, (str, bytes)) or not isinstance(spec, Sequence | np.ndarray):
        raise ValueError(
            f"discretizer bins for percept {name!r}: expected a list of bin edges or {{low, high, bins}}, got {spec!r}"
        )
    if not all(_is_number(e) for e in spec):
        raise ValueError(f"discretizer bins for percept {name!r}: edges must be numbers, got {list(spec)!r}")
    edges = [float(e) for e in spec]
    if len(edges) < 2:
        raise ValueError(f"discretizer bins for percept {name!r}: need at least 2 edges (1 bin), got {edges}")
    if not all(math.isfinite(e) for e in edges):
        raise ValueError(f"discretizer bins for percept {name!r}: edges must be finite, got {edges}")
    if any(b <= a for a, b in itertools.pairwise(edges)):
        raise ValueError(f"discretizer bins for percept {name!r}: edges must be strictly increasing, got {edges}")
    return edges


class Discretizer:
    """Maps a percept vector (a 1-D ``Box`` observation) to a state index.

    :param percept_names: the names of the observation's dimensions, in order
    :param bins: percept name -> bin spec (see the module docstring); at least one percept
    """

    def __init__(self, percept_names: Sequence[str], bins: Mapping[str, BinSpec]) -> None:
        names = [str(n) for n in percept_names]
        if not isinstance(bins, Mapping) or not bins:
            raise ValueError(
                "discretizer must map at least one percept name to its bins; percepts: " + ", ".join(names)
            )
        unknown = [str(n) for n in bins if str(n) not in names]
        if unknown:
            raise ValueError(
                f"discretizer names unknown percept {unknown[0]!r}; the environment's percepts are: " + ", ".join(names)
            )
        self.percept_names: tuple[str, ...] = tuple(names)
        by_name = {str(n): spec for n, spec in bins.items()}
        #: the listed percepts, in the environment's order
        self.names: tuple[str, ...] = tuple(n for n in names if n in by_name)
        self.dims: tuple[int, ...] = tuple(names.index(n) for n in self.names)
        self.edges: tuple[list[float], ...] = tuple(bin_edges(n, by_name[n]) for n in self.names)
        self._inner = [edges[1:-1] for edges in self.edges]
        #: number of bins of each listed percept
        self.sizes: tuple[int, ...] = tuple(len(edges) - 1 for edges in self.edges)
        self.n_states = math.prod(self.sizes)
        self._plan = list(zip(self.dims, self._inner, self.sizes, self.names))

    def bin_of(self, name: str, value: float) -> int:
        """The bin index of one percept value."""
        i = self.names.index(name)
        return bisect_right(self._inner[i], float(value))

    def index(self, observation) -> int:
        """The state index of one percept vector; ``ValueError`` on a wrong length or a NaN."""
        values = observation.tolist() if isinstance(observation, np.ndarray) else list(observation)
        if len(values) != len(self.percept_names):
            raise ValueError(
                f"observation has {len(values)} values, expected {len(self.percept_names)} percepts "
                f"({', '.join(self.percept_names)})"
            )
        index = 0
        for dim, inner, size, name in self._plan:
            x = values[dim]
            if x != x:
                raise ValueError(f"observation percept {name!r} is NaN; cannot discretise it")
            index = index * size + bisect_right(inner, x)
        return index

    def to_spec(self) -> dict[str, list[float]]:
        """The bins as explicit edges, JSON-able: ``Discretizer(percept_names, spec)`` rebuilds it."""
        return {name: list(edges) for name, edges in zip(self.names, self.edges)}


def percept_names_of(env) -> tuple[str, ...] | None:
    """The env's ``percept_names`` (through wrappers and VecEnvs) as a tuple of str, or None."""
    names = env_attribute(env, "percept_names")
    return None if names is None else tuple(str(n) for n in names)


def default_discretizer_of(env) -> dict[str, BinSpec] | None:
    """Icarus' bins for ``env`` when its config gives none (through wrappers and VecEnvs): the env's own
    ``default_discretizer`` mapping if it offers one, else Icarus' Pharos/R default bins from the env's
    task facts (``icarus.default_bins.pharos_default_bins``), else None."""
    bins = env_attribute(env, "default_discretizer")
    if not (isinstance(bins, Mapping) and bins):
        bins = pharos_default_bins({name: env_attribute(env, name) for name in TASK_FACTS})
    return dict(bins) if bins else None


class EnvironmentInterface:
    """State encoding and action decoding for one observation/action space pair.

    :param observation_space: ``Discrete`` or 1-D ``Box``
    :param action_space: ``Discrete``
    :param percept_names: names of a ``Box`` observation's dimensions (default ``"0"``, ``"1"``, ...)
    :param discretizer: percept name -> bin spec; required for ``Box`` observations, refused otherwise
    """

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        *,
        percept_names: Sequence[str] | None = None,
        discretizer: Mapping[str, BinSpec] | None = None,
    ) -> None:
        if not isinstance(action_space, spaces.Discrete):
            raise ValueError(
                "Icarus needs a Discrete action space (a finite set of commands, as the paper's seven "
                f"accelerations); got {action_space}. Discretise a continuous action space first."
            )
        self.observation_space = observation_space
        self.action_space = action_space
        self.n_actions = int(action_space.n)
        self.action_start = int(action_space.start)
        self.discretizer: Discretizer | None = None
        if isinstance(observation_space, spaces.Discrete):
            if discretizer:
                raise ValueError(
                    f"discretizer is only for Box observations; this environment's observations are "
                    f"{observation_space}, used as table indices directly (drop the discretizer)"
                )
            self.kind = "discrete"
            self.n_states = int(observation_space.n)
            self.observation_start = int(observation_space.start)
        elif isinstance(observation_space, spaces.Box):
            if len(observation_space.shape) != 1:
                raise ValueError(f"Box observations must be 1-D percept vectors, got shape {observation_space.shape}")
            dims = observation_space.shape[0]
            names = tuple(str(i) for i in range(dims)) if percept_names is None else tuple(percept_names)
            if len(names) != dims:
                raise ValueError(f"{len(names)} percept names for a {dims}-dimensional Box observation")
            if not discretizer:
                raise ValueError(
                    f"a Box observation needs a discretizer: map some of the percepts ({', '.join(names)}) "
                    "to bin edges [e0, e1, ...] or {low: ..., high: ..., bins: ...}"
                )
            self.kind = "box"
            self.discretizer = Discretizer(names, discretizer)
            self.n_states = self.discretizer.n_states
            self.observation_start = 0
        else:
            raise ValueError(f"Icarus needs Discrete or 1-D Box observations, got {observation_space}")

    @classmethod
    def from_env(cls, env, discretizer: Mapping[str, BinSpec] | None = None) -> EnvironmentInterface:
        """The interface for ``env``'s spaces; without ``discretizer``, a ``Box`` env's own
        default bins (:func:`default_discretizer_of`: Icarus' own for the Pharos/R envs, ``icarus.default_bins``)."""
        if not discretizer and isinstance(env.observation_space, spaces.Box):
            discretizer = default_discretizer_of(env)
        return cls(
            env.observation_space,
            env.action_space,
            percept_names=percept_names_of(env),
            discretizer=discretizer,
        )

    # Observations ---------------------------------------------------------------------------
    def state(self, observation) -> int:
        """The table row of one observation."""
        if self.discretizer is not None:
            return self.discretizer.index(observation)
        state = int(observation) - self.observation_start
        if not 0 <= state < self.n_states:
            raise ValueError(f"observation {observation!r} is outside {self.observation_space}")
        return state

    def is_batch(self, observation) -> bool:
        """Whether ``observation`` is a batch (one more leading dimension than a single one)."""
        single = 0 if self.kind == "discrete" else 1
        ndim = np.ndim(observation)
        if ndim == single:
            return False
        if ndim == single + 1:
            return True
        raise ValueError(
            f"observation has {ndim} dimensions; expected {single} (one observation) or {single + 1} (a batch) "
            f"for {self.observation_space}"
        )

    # Actions --------------------------------------------------------------------------------
    def env_action(self, action_index: int) -> int:
        """The environment's action for table column ``action_index``."""
        return action_index + self.action_start

    def action_index(self, env_action) -> int:
        """The table column of an environment action; ``ValueError`` if outside the space."""
        index = int(env_action) - self.action_start
        if not 0 <= index < self.n_actions:
            raise ValueError(f"action {env_action!r} is outside {self.action_space}")
        return index

    # Persistence ----------------------------------------------------------------------------
    def discretizer_spec(self) -> dict[str, list[float]] | None:
        """The bins as explicit edges (None for Discrete observations)."""
        return None if self.discretizer is None else self.discretizer.to_spec()

    def describe(self) -> dict[str, Any]:
        """A JSON-able description from which :meth:`from_description` rebuilds this interface."""
        description: dict[str, Any] = {
            "observation": self.kind,
            "n_actions": self.n_actions,
            "action_start": self.action_start,
        }
        if self.discretizer is None:
            description.update(n_states=self.n_states, observation_start=self.observation_start)
        else:
            space = self.observation_space
            description.update(
                percept_names=list(self.discretizer.percept_names),
                bins=self.discretizer.to_spec(),
                low=np.asarray(space.low, dtype=np.float64).tolist(),
                high=np.asarray(space.high, dtype=np.float64).tolist(),
                dtype=str(space.dtype),
            )
        return description

    @classmethod
    def from_description(cls, description: Mapping[str, Any]) -> EnvironmentInterface:
        action_space = spaces.Discrete(description["n_actions"], start=description["action_start"])
        if description["observation"] == "discrete":
            observation_space = spaces.Discrete(description["n_states"], start=description["observation_start"])
            return cls(observation_space, action_space)
        dtype = np.dtype(description["dtype"])
        observation_space = spaces.Box(
            low=np.array(description["low"], dtype=dtype),
            high=np.array(description["high"], dtype=dtype),
            dtype=dtype,
        )
        return cls(
            observation_space,
            action_space,
            percept_names=description["percept_names"],
            discretizer=description["bins"],
        )

    def check_env(self, env) -> None:
        """``ValueError`` unless ``env`` has the spaces (and percepts) this interface was built for."""
        other = EnvironmentInterface.from_env(env, self.discretizer.to_spec() if self.discretizer is not None else None)
        mine, theirs = self.describe(), other.describe()
        if mine != theirs:
            different = sorted(k for k in set(mine) | set(theirs) if mine.get(k) != theirs.get(k))
            raise ValueError(
                "the environment does not match the one the agent was trained on (different "
                + ", ".join(different)
                + f"): agent has observations {self.observation_space} and actions {self.action_space}, "
                f"the environment {env.observation_space} and {env.action_space}"
            )
