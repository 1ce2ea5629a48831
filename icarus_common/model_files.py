"""Reading model files defensively: every check runs before anything is allocated or parsed deeply.

The project's loaders (Icarus ``.npz``, rule-based ``.json``, subsumption ``.zip``, SB3 ``.zip``)
read files a user may have been sent. Each one first checks the path is a non-empty regular file,
bounds every zip member by the uncompressed size its zip entry declares (read before the member),
bounds JSON headers by size and nesting, and reads ``.npy`` members header first so that a declared
shape larger than the bytes behind it is refused before NumPy allocates it. Errors are one
``ValueError`` line naming the file; the loaders add what kind of file was expected.
"""

from __future__ import annotations

import json
import os
import zipfile
from typing import IO, Any

import numpy as np

#: largest JSON header or SB3 ``data`` member read [bytes]; real ones are a few KiB
MAX_HEADER_BYTES = 16 * 2**20
#: deepest JSON nesting accepted; saved headers nest at most 5 deep
MAX_JSON_DEPTH = 100


def check_regular_file(name: str) -> None:
    """``FileNotFoundError`` for a missing path, ``ValueError`` for a directory, a device or an empty file."""
    if not os.path.exists(name):
        raise FileNotFoundError("no such file")
    if os.path.isdir(name):
        raise ValueError("it is a directory, not a file")
    if not os.path.isfile(name):
        raise ValueError("it is not a regular file")
    if os.path.getsize(name) == 0:
        raise ValueError("the file is empty")


def _depth(value: Any, limit: int) -> None:
    """``ValueError`` if ``value`` nests more than ``limit`` containers deep (iterative: no recursion)."""
    stack = [(value, 1)]
    while stack:
        item, depth = stack.pop()
        if isinstance(item, (dict, list)):
            if depth > limit:
                raise ValueError(f"JSON nested more than {limit} deep")
            children = item.values() if isinstance(item, dict) else item
            stack.extend((child, depth + 1) for child in children)


def parse_json(data: bytes | str, *, what: str = "header") -> Any:
    """JSON of at most :data:`MAX_HEADER_BYTES` and :data:`MAX_JSON_DEPTH` levels, else one ``ValueError``."""
    if len(data) > MAX_HEADER_BYTES:
        raise ValueError(f"{what} of {len(data):,} bytes, more than the {MAX_HEADER_BYTES:,} a model file holds")
    try:
        text = data.decode("utf-8") if isinstance(data, bytes) else data
        value = json.loads(text)
    except RecursionError:  # deeper than the interpreter's stack: refused like any deep nesting
        raise ValueError(f"{what}: JSON nested more than {MAX_JSON_DEPTH} deep") from None
    except (UnicodeDecodeError, json.JSONDecodeError) as error:
        raise ValueError(f"{what} is not UTF-8 JSON: {error}") from None
    try:
        _depth(value, MAX_JSON_DEPTH)
    except ValueError as error:
        raise ValueError(f"{what}: {error}") from None
    return value


def read_member(archive: zipfile.ZipFile, member: str, limit: int) -> bytes:
    """The bytes of ``member``, refused by the size its entry declares when it exceeds ``limit``."""
    size = archive.getinfo(member).file_size
    if size > limit:
        raise ValueError(f"member {member!r} declares {size:,} bytes, more than the {limit:,} allowed")
    return archive.read(member)


def _read_npy(handle: IO[bytes], available: int) -> np.ndarray:
    """One ``.npy`` stream of ``available`` bytes, its header checked against them before any allocation."""
    version = np.lib.format.read_magic(handle)
    if version == (1, 0):
        shape, fortran, dtype = np.lib.format.read_array_header_1_0(handle)
    elif version in ((2, 0), (3, 0)):
        shape, fortran, dtype = np.lib.format.read_array_header_2_0(handle)
    else:
        raise ValueError(f"unsupported .npy version {version}")
    if dtype.hasobject:
        raise ValueError("it holds pickled Python objects")
    declared = int(np.prod(shape, dtype=object)) * dtype.itemsize
    if declared > available:
        raise ValueError(f"declares shape {shape} ({declared:,} bytes) but holds {available:,} bytes")
    array = np.empty(shape[::-1] if fortran else shape, dtype=dtype)  # at most the bytes the zip holds
    view = memoryview(array.reshape(-1).view(np.uint8))
    read = 0
    while read < declared:
        count = handle.readinto(view[read:])
        if not count:
            raise ValueError(f"truncated: {read:,} of the {declared:,} bytes its shape {shape} needs")
        read += count
    return array.transpose() if fortran else array


def read_npz(name: str) -> dict[str, np.ndarray]:
    """The arrays of an ``.npz`` (``allow_pickle=False``), each header checked before its data is read."""
    arrays = {}
    with zipfile.ZipFile(name) as archive:
        for info in archive.infolist():
            key = info.filename[:-4] if info.filename.endswith(".npy") else info.filename
            with archive.open(info) as handle:
                try:
                    arrays[key] = _read_npy(handle, info.file_size)
                except ValueError as error:
                    raise ValueError(f"member {key!r}: {error}") from None
    return arrays
