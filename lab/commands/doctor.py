"""``icarus doctor``: are the top-level packages imported this project's, and does another distribution claim them?

The project's top-level package names (``envs``, ``icarus``, ``lab``...) are its own choice, and some
are also names of unrelated PyPI projects: installed into the same environment, one of those would
overwrite this project's files or shadow them on ``sys.path``. Every command checks the cheap half
(:func:`foreign_packages`: each package found beside ``lab``) and warns; ``icarus doctor`` also reads
the other installed distributions' file lists (:func:`claimed_elsewhere`), as ``pip check`` reads
their requirements.
"""

from __future__ import annotations

import argparse
import importlib.metadata
import importlib.util
import sys
from pathlib import Path

#: this project's distribution and its top-level packages (pyproject.toml's packages.find)
DISTRIBUTION = "icarus-rl"
PACKAGES = ("envs", "icarus", "lab", "baselines", "subsumption", "icarus_common", "pharos_remote")


def home() -> Path:
    """The folder holding this ``lab`` package: every project package lies beside it."""
    return Path(__file__).resolve().parents[2]


def package_location(name: str) -> Path | None:
    """The folder of the importable package ``name`` (found, not imported), or ``None``."""
    try:
        spec = importlib.util.find_spec(name)
    except (ImportError, ValueError):
        return None
    if spec is None:
        return None
    if spec.submodule_search_locations:
        return Path(next(iter(spec.submodule_search_locations))).resolve()
    return Path(spec.origin).resolve() if spec.origin else None


def foreign_packages(packages: tuple[str, ...] = PACKAGES, root: Path | None = None) -> dict[str, Path | None]:
    """The packages that are missing or not found beside ``lab`` (name -> where they were found)."""
    root = home() if root is None else root
    found = {name: package_location(name) for name in packages}
    return {name: where for name, where in found.items() if where is None or where.parent != root}


def claimed_elsewhere(packages: tuple[str, ...] = PACKAGES, distributions=None) -> dict[str, list[str]]:
    """Installed distributions other than this one that ship a top-level package of ours (name -> dists)."""
    claims: dict[str, list[str]] = {}
    for dist in importlib.metadata.distributions() if distributions is None else distributions:
        name = dist.metadata["Name"] or ""
        if name.lower().replace("_", "-") == DISTRIBUTION:
            continue
        top = set((dist.read_text("top_level.txt") or "").split())
        top |= {Path(str(file)).parts[0] for file in dist.files or () if len(Path(str(file)).parts) > 1}
        for package in packages:
            if package in top:
                claims.setdefault(package, []).append(name)
    return claims


def warn_if_foreign() -> None:
    """One stderr line per package not found beside ``lab`` (every command runs this before its own work)."""
    for name, where in foreign_packages().items():
        found = f"is imported from {where}" if where else "cannot be found"
        print(
            f"icarus: warning: package {name!r} {found}, not from this installation ({home()}): another "
            "project of that name? Run `icarus doctor`",
            file=sys.stderr,
        )


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "doctor",
        help="check that the top-level packages are this project's",
        description=(
            "Check each of this project's top-level packages (" + ", ".join(PACKAGES) + "): that it is "
            "imported from this installation, and that no other installed distribution ships a package "
            "of that name (unrelated PyPI projects called envs, icarus, lab or baselines would clash). "
            "Exit status 1 on a clash."
        ),
    )
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    root = home()
    foreign = foreign_packages(root=root)
    claims = claimed_elsewhere()
    for name in PACKAGES:
        where = package_location(name)
        problems = []
        if name in foreign:
            problems.append("not from this installation" if where else "not importable")
        if name in claims:
            problems.append("also shipped by " + ", ".join(sorted(claims[name])))
        note = f"  ({'; '.join(problems)})" if problems else ""
        print(f"{name:<14} {'CLASH' if problems else 'ok':<5}  {where}{note}")
    if foreign or claims:
        print(f"icarus doctor: a clash: install {DISTRIBUTION} in a virtual environment of its own", file=sys.stderr)
        return 1
    print(f"icarus doctor: every package is {DISTRIBUTION}'s, from {root}")
    return 0
