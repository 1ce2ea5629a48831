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

from icarus_common import model_files
from icarus_common.atomic import atomic_write

FORMAT = "icarus-subsumption-stack"
VERSION = 1
HEADER = "header.json"
LAYER_PREFIX = "layers/"
#: largest learner member read [bytes] (a Q-table of 10^7 states x 8 actions is 640 MB)
MAX_LEARNER_BYTES = 2**31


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
    """``(header, layer name -> learner bytes)``; ``ValueError`` naming ``path`` if it is not a stack file.

    Read through :mod:`icarus_common.model_files`: a directory, an empty file, a header nested
    too deep or a member declaring more bytes than a model holds is refused before it is read.
    """
    name = os.fspath(path)
    if not os.path.exists(name):
        raise FileNotFoundError(f"{name}: no such subsumption stack file")
    try:
        model_files.check_regular_file(name)
        with zipfile.ZipFile(name) as archive:
            header = _read_header(name, archive)
            members = header["members"]
            learners = {
                layer: model_files.read_member(archive, member, MAX_LEARNER_BYTES) for layer, member in members.items()
            }
    except (zipfile.BadZipFile, zipfile.LargeZipFile, OSError, EOFError, KeyError, ValueError) as error:
        message = str(error)
        if message.startswith(f"{name}: "):
            raise ValueError(message) from None
        raise ValueError(f"{name}: not a readable subsumption stack file (truncated or corrupt?): {error}") from None
    return header, learners


def _read_header(name: str, archive: zipfile.ZipFile) -> dict[str, Any]:
    if HEADER not in archive.namelist():
        raise ValueError(f"{name}: not a subsumption stack file (no {HEADER} member)")
    header = model_files.parse_json(model_files.read_member(archive, HEADER, model_files.MAX_HEADER_BYTES))
    if not isinstance(header, dict) or header.get("format") != FORMAT:
        found = header.get("format") if isinstance(header, dict) else None
        raise ValueError(f"{name}: not a subsumption stack file (format {found!r})")
    if header.get("version") != VERSION:
        raise ValueError(
            f"{name}: subsumption stack file version {header.get('version')!r} cannot be read "
            f"by this version, which reads version {VERSION}"
        )
    members = header.get("members")
    if not isinstance(members, dict) or not all(isinstance(m, str) for m in members.values()):
        raise ValueError(f"{name}: corrupt subsumption stack file header (no member list)")
    return header
