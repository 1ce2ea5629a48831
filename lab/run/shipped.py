"""The config files shipped with the package (``configs/``), found by name from any working directory.

In a source checkout or an editable install they are the checkout's ``configs/`` beside the
``lab`` package; a wheel installs them as data files under ``<prefix>/share/icarus-rl/configs``
(``[tool.setuptools.data-files]`` in pyproject.toml), with their ``tuned/`` and ``ablations/``
folders, so the relative references between files (``base: ../accel.yaml``, a comparison's
``experiment: dqn_accel.yaml``) hold in both. A name is the file's path below ``configs/`` with or
without its suffix: ``accel``, ``accel.yaml``, ``tuned/icarus_accel``, ``configs/tuned/icarus_accel.yaml``.
"""

from __future__ import annotations

import difflib
import os
import shutil
import sys
import sysconfig
from pathlib import Path, PurePosixPath
from typing import Any

from icarus_common.errors import UserError

#: where a wheel installs ``configs/`` under its prefix (pyproject.toml's data-files)
DATA_DIR = Path("share") / "icarus-rl" / "configs"
#: suffixes of a shipped config file
SUFFIXES = (".yaml", ".yml")


class ShippedConfigNotFound(UserError, FileNotFoundError):
    """No shipped config of that name (a :class:`UserError`, and a ``FileNotFoundError`` as before)."""


def config_dirs() -> list[Path]:
    """The folders a shipped config may be in, the checkout's first."""
    prefixes = dict.fromkeys([sysconfig.get_path("data"), sys.prefix, sys.base_prefix])
    return [Path(__file__).resolve().parents[2] / "configs", *(Path(p) / DATA_DIR for p in prefixes)]


def config_root() -> Path | None:
    """The first of :func:`config_dirs` that exists (``None`` if the package ships none here)."""
    return next((folder for folder in config_dirs() if folder.is_dir()), None)


def shipped_names(root: Path | None = None) -> list[str]:
    """Every shipped config's name (its path below ``configs/``, suffix kept), sorted."""
    root = config_root() if root is None else root
    if root is None:
        return []
    files = (path for path in root.rglob("*") if path.suffix in SUFFIXES and path.is_file())
    return sorted(path.relative_to(root).as_posix() for path in files)


def _candidates(name: str) -> list[str]:
    """``name`` as written, then with each suffix; a leading ``configs/`` dropped."""
    posix = PurePosixPath(name.replace("\\", "/"))
    parts = posix.parts[1:] if posix.parts[:1] == ("configs",) else posix.parts
    stem = PurePosixPath(*parts) if parts else posix
    if stem.suffix in SUFFIXES:
        return [stem.as_posix()]
    return [stem.as_posix() + suffix for suffix in SUFFIXES]


def find_shipped(name: str | Path) -> Path | None:
    """The shipped config called ``name``, or ``None``; never a path outside ``configs/``."""
    for folder in config_dirs():
        for candidate in _candidates(str(name)):
            path = folder / candidate
            if ".." not in PurePosixPath(candidate).parts and os.path.isfile(path):  # no OSError for long names
                return path
    return None


def shipped_config(name: str | Path) -> Path:
    """The shipped config ``name`` (``reproduce.yaml``, ``accel``); :class:`ShippedConfigNotFound` names close ones."""
    path = find_shipped(name)
    if path is not None:
        return path
    stems = {str(PurePosixPath(known).with_suffix("")): known for known in shipped_names()}
    wanted = str(PurePosixPath(_candidates(str(name))[0]).with_suffix(""))
    close = [stems[stem] for stem in difflib.get_close_matches(wanted, list(stems), n=3, cutoff=0.6)]
    hint = f"; did you mean {', '.join(close)}?" if close else "; `icarus configs list` lists them"
    raise ShippedConfigNotFound(f"{name}: not among the package's configs{hint}")


def _referenced_names(data: Any) -> list[str]:
    """The strings of a parsed config that name another YAML file (``base``, ``experiment``, ...)."""
    if isinstance(data, dict):
        return [name for value in data.values() for name in _referenced_names(value)]
    if isinstance(data, list):
        return [name for value in data for name in _referenced_names(value)]
    return [data] if isinstance(data, str) and data.endswith(SUFFIXES) else []


def with_references(path: Path, root: Path) -> list[Path]:
    """``path`` and every shipped file it refers to (its ``base`` chain, a comparison's methods...), once each."""
    from lab.run.yaml_io import load_yaml_file

    found: list[Path] = []
    pending = [path.resolve()]
    root = root.resolve()
    while pending:
        current = pending.pop()
        if current in found:
            continue
        found.append(current)
        for name in _referenced_names(load_yaml_file(current)):
            target = (current.parent / name).resolve()
            if target.is_file() and target.is_relative_to(root):
                pending.append(target)
    return found


def copy_shipped(name: str, destination: Path, *, overwrite: bool = False) -> list[Path]:
    """Copy the shipped config ``name`` and the files it refers to into ``destination``, keeping their layout.

    The copies keep the paths they have below ``configs/`` (``tuned/icarus_accel.yaml`` and its
    ``../accel.yaml``), so their relative references still hold. An existing file is never
    overwritten unless ``overwrite``: the copy stops first with a :class:`UserError` naming it.
    """
    source = shipped_config(name)
    root = next(folder for folder in config_dirs() if source.resolve().is_relative_to(folder.resolve()))
    files = with_references(source, root)
    targets = [destination / file.relative_to(root.resolve()) for file in files]
    taken = [target for target in targets if target.exists()]
    if taken and not overwrite:
        raise UserError(f"{taken[0]}: already exists (pass --force to overwrite)")
    for file, target in zip(files, targets):
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(file, target)
    return targets


def first_comment(path: Path) -> str:
    """The first comment line of a config file, without ``#`` (what ``icarus configs list`` shows)."""
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.startswith("#"):
            return line.lstrip("#").strip()
        if line.strip():
            break
    return ""
