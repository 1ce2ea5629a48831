"""The subsumption stack save file: one versioned zip, no pickle.

Members: ``header.json`` (UTF-8 JSON: ``format == "icarus-subsumption-stack"``, ``version``, the
stack config, seed, spaces, counters, position in the episode, and the member name of each saved
learner) and ``layers/<name>.npz``, each a learning module's own Icarus save
(:mod:`icarus.save_file`), byte for byte. Hand-written layers have no member: they are rebuilt
from the config. Written through :func:`icarus_common.atomic.atomic_write`; zip CRCs catch corruption.
An unreadable, truncated, foreign or wrong-version file raises ``ValueError`` naming the file.
"""

from __future__ import annotations

import io
import json
import os
import zipfile
from typing import Any

from icarus_common.atomic import atomic_write

FORMAT = "icarus-subsumption-stack"
VERSION = 1
HEADER = "header.json"
LAYER_PREFIX = "layers/"


def write_stack_file(path: str | os.PathLike, header: dict[str, Any], learners: dict[str, bytes]) -> None:
    """Atomically write ``header`` and each layer's learner bytes (``layer name -> bytes``) to ``path``."""
    full = {
        "format": FORMAT,
        "version": VERSION,
        **header,
        "members": {name: f"{LAYER_PREFIX}{name}.npz" for name in learners},
    }
    text = json.dumps(full, allow_nan=False, indent=1)
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", compression=zipfile.ZIP_STORED) as archive:
        archive.writestr(HEADER, text)
        for name, data in learners.items():
            archive.writestr(full["members"][name], data)
    with atomic_write(path, "wb") as handle:
        handle.write(buffer.getvalue())


def read_stack_file(path: str | os.PathLike) -> tuple[dict[str, Any], dict[str, bytes]]:
    """``(header, layer name -> learner bytes)``; ``ValueError`` naming ``path`` if it is not a stack file."""
    name = os.fspath(path)
    if not os.path.exists(name):
        raise FileNotFoundError(f"{name}: no such subsumption stack file")
    try:
        with zipfile.ZipFile(name) as archive:
            if HEADER not in archive.namelist():
                raise ValueError(f"{name}: not a subsumption stack file (no {HEADER} member)")
            header = json.loads(archive.read(HEADER).decode("utf-8"))
            if not isinstance(header, dict) or header.get("format") != FORMAT:
                found = header.get("format") if isinstance(header, dict) else None
                raise ValueError(f"{name}: not a subsumption stack file (format {found!r})")
            if header.get("version") != VERSION:
                raise ValueError(
                    f"{name}: subsumption stack file version {header.get('version')!r} cannot be read "
                    f"by this version, which reads version {VERSION}"
                )
            members = header.get("members")
            if not isinstance(members, dict):
                raise ValueError(f"{name}: corrupt subsumption stack file header (no member list)")
            learners = {layer: archive.read(member) for layer, member in members.items()}
    except (
        zipfile.BadZipFile,
        zipfile.LargeZipFile,
        OSError,
        EOFError,
        KeyError,
        UnicodeDecodeError,
        json.JSONDecodeError,
    ) as error:
        raise ValueError(f"{name}: not a readable subsumption stack file (truncated or corrupt?): {error}") from None
    return header, learners
