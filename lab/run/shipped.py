"""The config files shipped with the package (``configs/``), found from any working directory.

In a source checkout or an editable install they are the checkout's ``configs/`` beside the
``lab`` package; a wheel installs them as data files under ``<prefix>/share/icarus-rl/configs``
(``[tool.setuptools.data-files]`` in pyproject.toml). A command's default config (``icarus
reproduce``'s ``configs/reproduce.yaml``) is looked up here, never relative to the cwd.
"""

from __future__ import annotations

import sys
import sysconfig
from pathlib import Path

#: where a wheel installs ``configs/*.yaml`` under its prefix (pyproject.toml's data-files)
DATA_DIR = Path("share") / "icarus-rl" / "configs"


def config_dirs() -> list[Path]:
    """The folders a shipped config may be in, the checkout's first."""
    prefixes = dict.fromkeys([sysconfig.get_path("data"), sys.prefix, sys.base_prefix])
    return [Path(__file__).resolve().parents[2] / "configs", *(Path(p) / DATA_DIR for p in prefixes)]


def shipped_config(name: str) -> Path:
    """The shipped config file ``name`` (e.g. ``reproduce.yaml``); ``FileNotFoundError`` naming the places looked in."""
    for folder in config_dirs():
        if (folder / name).is_file():
            return folder / name
    raise FileNotFoundError(f"{name}: not among the package's configs (looked in {', '.join(map(str, config_dirs()))})")
