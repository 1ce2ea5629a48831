"""Headless rendering without SDL's noise: a private ``XDG_RUNTIME_DIR`` where none is set.

Kept apart from :mod:`lab.measure.video` (which imports gymnasium) so that every ``icarus`` command can
call it first at no cost: ``evaluate --video`` and ``serve-env`` (which renders for its clients) both
draw frames through pygame.
"""

from __future__ import annotations

import atexit
import os
import shutil
import tempfile


def quiet_headless_rendering() -> None:
    """Give SDL (pygame, under highway-env's renderer) a private runtime folder when
    ``XDG_RUNTIME_DIR`` is unset or not a folder, as in containers and CI: without one SDL prints
    "error: XDG_RUNTIME_DIR is invalid or not set in the environment" on the first frame.
    The offscreen renderer itself is untouched (no ``SDL_VIDEODRIVER=dummy``)."""
    current = os.environ.get("XDG_RUNTIME_DIR")
    if current and os.path.isdir(current):
        return
    folder = tempfile.mkdtemp(prefix="icarus-xdg-")  # mode 0700, as the XDG spec asks
    os.environ["XDG_RUNTIME_DIR"] = folder
    atexit.register(shutil.rmtree, folder, ignore_errors=True)
