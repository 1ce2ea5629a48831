"""The Icarus save file: one versioned ``.npz`` (a zip of ``.npy`` arrays), no pickle.

Layout: a ``header`` member (UTF-8 JSON as a uint8 array) with ``format == "icarus-agent"``,
``version`` and everything scalar (hyperparameters, interface, counters, RNG states), plus one
member per array (Q-table, world model, queue, last observation). The file is written through
:func:`icarus_common.atomic.atomic_write`, so a run killed mid-save leaves the previous file intact, and
read with ``allow_pickle=False``; zip CRCs catch corrupted members. Any unreadable, truncated,
foreign or wrong-version file raises ``ValueError`` naming the file (without NumPy's advice about
``allow_pickle``: a save file never holds pickled data, so one that does is simply not a save).
:func:`check_arrays` refuses non-finite values and out-of-range indices before they reach the
tables, where a NaN or a negative index would fail far from the file (or silently wrap).
"""

from __future__ import annotations

import contextlib
import json
import os
import zipfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from icarus_common.atomic import atomic_write

#: the suffix ``save`` appends to a path without one, and ``load`` tries (SB3 does so with .zip)
SUFFIX = ".npz"
FORMAT = "icarus-agent"
VERSION = 2
#: versions this code reads: 1 (before VecEnvs: one episode position) and 2 (one per sub-env)
READABLE_VERSIONS = (1, 2)
HEADER = "header"


def save_path(path: str | os.PathLike, *, reading: bool = False) -> Path:
    """Where a save of ``path`` goes: ``path`` with :data:`SUFFIX` appended when it has no suffix;
    ``reading``: ``path`` itself when it exists, else ``path`` + :data:`SUFFIX` when that exists."""
    path = Path(path)
    if reading:
        other = Path(f"{path}{SUFFIX}")
        return other if not path.exists() and path.suffix != SUFFIX and other.exists() else path
    return path if path.suffix else path.with_name(path.name + SUFFIX)


def write_agent_file(path: str | os.PathLike, header: dict[str, Any], arrays: dict[str, np.ndarray]) -> None:
    """Atomically write ``header`` (JSON-able) and ``arrays`` to ``path``."""
    if HEADER in arrays:
        raise ValueError(f"array name {HEADER!r} is reserved")
    text = json.dumps({"format": FORMAT, "version": VERSION, **header}, allow_nan=False)
    members = {HEADER: np.frombuffer(text.encode("utf-8"), dtype=np.uint8), **arrays}
    with atomic_write(path, "wb") as handle:
        np.savez(handle, **members)


def read_agent_file(path: str | os.PathLike) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """``(header, arrays)`` of an Icarus save file; ``ValueError`` naming ``path`` if it is not one."""
    name = os.fspath(path)
    if not os.path.exists(name):
        raise FileNotFoundError(f"{name}: no such Icarus save file")
    try:
        loaded = np.load(name, allow_pickle=False)
        if not isinstance(loaded, np.lib.npyio.NpzFile):
            raise ValueError("a single array, not an archive")
        with loaded as npz:
            members = {key: npz[key] for key in npz.files}
    except (zipfile.BadZipFile, ValueError, OSError, EOFError, KeyError) as error:
        detail = str(error)
        if "allow_pickle" in detail:  # numpy's advice to allow pickle is wrong advice here
            detail = "it holds pickled Python objects, which an Icarus save never does"
        raise ValueError(f"{name}: not a readable Icarus save file (truncated or corrupt?): {detail}") from None
    if HEADER not in members:
        raise ValueError(f"{name}: not an Icarus save file (no {HEADER!r} member)")
    try:
        header = json.loads(members.pop(HEADER).tobytes().decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as error:
        raise ValueError(f"{name}: corrupt Icarus save file header: {error}") from None
    if not isinstance(header, dict) or header.get("format") != FORMAT:
        raise ValueError(f"{name}: not an Icarus save file (format {header.get('format')!r})")
    if header.get("version") not in READABLE_VERSIONS:
        raise ValueError(
            f"{name}: Icarus save file version {header.get('version')!r} cannot be read by this "
            f"Icarus, which reads versions {', '.join(map(str, READABLE_VERSIONS))}"
        )
    return header, members


#: integer members holding (state, action) keys, and those holding states
_KEY_MEMBERS = ("model.pairs", "model.pred_keys", "queue.keys")
_STATE_MEMBERS = ("model.next_state", "model.outcome_states")
#: members whose values are the env's business (the last observation may be non-finite or negative)
_NON_FINITE_ALLOWED = ("last_obs",)


#: members that must have one entry per member of the first of the group
_SAME_LENGTH = (
    ("model.pairs", "model.next_state", "model.reward", "model.terminal", "model.count"),
    ("model.outcome_states", "model.outcome_counts"),
    ("queue.keys", "queue.priorities"),
)
#: CSR offset arrays -> the array they index (``indptr[0] == 0``, nondecreasing, ends at its length)
_INDPTR = {"model.pred_indptr": "model.pred_keys", "model.outcome_indptr": "model.outcome_states"}


def check_arrays(arrays: dict[str, np.ndarray], *, n_states: int, n_actions: int) -> None:
    """``ValueError`` for a member that no save of an ``n_states`` x ``n_actions`` agent holds:
    a non-number dtype, a non-finite float, a negative integer, a key or state out of range, a
    wrong number of dimensions, lengths that do not match, offsets that do not fit."""
    for key, array in arrays.items():
        if array.dtype.kind not in "biuf":
            raise ValueError(f"member {key!r} has dtype {array.dtype}, not a number type")
        if key in _NON_FINITE_ALLOWED:
            continue
        expected_ndim = 2 if key == "q" else 1
        if array.ndim != expected_ndim:
            raise ValueError(f"member {key!r} has {array.ndim} dimensions, expected {expected_ndim}")
    for group in _SAME_LENGTH:
        lengths = {key: len(arrays[key]) for key in group if key in arrays}
        if len(set(lengths.values())) > 1:
            raise ValueError("members of different lengths: " + ", ".join(f"{k} {n}" for k, n in lengths.items()))
    for key, target in _INDPTR.items():
        if key not in arrays:
            continue
        offsets = arrays[key].astype(np.int64, copy=False)
        size = len(arrays.get(target, ()))
        if not len(offsets) or offsets[0] != 0 or offsets[-1] != size or np.any(np.diff(offsets) < 0):
            raise ValueError(f"member {key!r} is not a valid offset table into {target!r} ({size} entries)")
    if "model.outcome_indptr" in arrays and "model.pairs" in arrays:
        if len(arrays["model.outcome_indptr"]) != len(arrays["model.pairs"]) + 1:
            raise ValueError("member 'model.outcome_indptr' does not have one entry per pair plus one")
    if "model.pairs" in arrays and len(np.unique(arrays["model.pairs"])) != len(arrays["model.pairs"]):
        raise ValueError("member 'model.pairs' lists a pair twice")
    for key, array in arrays.items():
        kind = array.dtype.kind
        if kind == "f" and key not in _NON_FINITE_ALLOWED and not np.isfinite(array).all():
            raise ValueError(f"member {key!r} holds values that are not finite numbers")
        if kind in "iu" and array.size and key not in _NON_FINITE_ALLOWED:
            low, high = int(array.min()), int(array.max())
            limit = n_states * n_actions if key in _KEY_MEMBERS else n_states if key in _STATE_MEMBERS else None
            if low < 0 or (limit is not None and high >= limit):
                bound = f"0..{limit - 1}" if limit is not None else ">= 0"
                raise ValueError(f"member {key!r} holds {low if low < 0 else high}, outside {bound}")


@contextlib.contextmanager
def rebuilding(name: str, kind: str) -> Iterator[None]:
    """Around the rebuild of an agent from a file's contents: a missing member, a wrong type or a
    refused value becomes one ``ValueError`` naming the file ``name`` (of kind ``kind``)."""
    try:
        yield
    except (KeyError, TypeError, IndexError, json.JSONDecodeError) as error:
        raise ValueError(f"{name}: incomplete or inconsistent {kind}: {error!r}") from None
    except ValueError as error:
        raise ValueError(f"{name}: invalid {kind}: {error}") from None
