"""Atomic file writes: a reader, or a run killed mid-write, sees the old file or the new one.

Writes go to a temporary file in the same folder, are flushed and fsync'ed, then renamed over
the target with :func:`os.replace` (atomic on POSIX).
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO


def _current_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


#: read once at import (os.umask can only be read by setting it)
_UMASK = _current_umask()


@contextlib.contextmanager
def atomic_write(path: str | os.PathLike, mode: str = "wb", **open_kwargs) -> Iterator[IO]:
    """Open a temporary sibling of ``path`` for writing; rename it over ``path`` on success.

    On an exception the temporary file is removed and ``path`` is left untouched. An ``OSError``
    (a read-only folder, a full disk, a file-size limit) is re-raised naming ``path``, not the
    temporary file, so the command line can say which file could not be written.
    """
    if "w" not in mode:
        raise ValueError(f"atomic_write needs a write mode, got {mode!r}")
    target = Path(path)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    except OSError as error:
        raise _naming(error, target) from error
    try:
        os.fchmod(fd, 0o666 & ~_UMASK)  # mkstemp makes 0600; the file gets an ordinary file's mode
        with os.fdopen(fd, mode, **open_kwargs) as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp_name, target)
    except BaseException as error:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp_name)
        if isinstance(error, OSError) and error.errno is not None:
            raise _naming(error, target) from error
        raise


def _naming(error: OSError, path: Path) -> OSError:
    """The same error (same errno, so the same subclass) with ``filename`` = ``path``."""
    return OSError(error.errno, error.strerror, str(path))


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    with atomic_write(path, "w", encoding="utf-8") as handle:
        handle.write(text)


def atomic_write_csv(path: str | os.PathLike, rows: list[dict]) -> None:
    """Rows (dicts with the same keys) as a CSV with a header, written atomically, with Unix line
    endings (the csv module's default is CRLF), so a re-analysis rewrites a committed file only
    where a value changed."""
    import csv
    import io

    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(rows[0]) if rows else [], lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    atomic_write_text(path, buffer.getvalue())
