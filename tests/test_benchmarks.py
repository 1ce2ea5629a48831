"""The benchmarks import what exists: a moved name breaks CI here, not a benchmark run weeks later."""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BENCHMARKS = sorted((ROOT / "benchmarks").glob("*.py"))


def imported_names(path: Path) -> list[tuple[str, str | None]]:
    """(module, name) for every ``from module import name`` and (module, None) for every ``import module``
    of a project package, at any depth of the file."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found += [(node.module, alias.name) for alias in node.names]
        elif isinstance(node, ast.Import):
            found += [(alias.name, None) for alias in node.names]
    project = ("envs", "icarus", "icarus_common", "lab", "baselines", "subsumption", "pharos_remote", "tools")
    return [(m, n) for m, n in found if m.split(".")[0] in project]


@pytest.mark.parametrize("path", BENCHMARKS, ids=[p.name for p in BENCHMARKS])
def test_every_project_name_a_benchmark_imports_exists(path):
    missing = []
    for module, name in imported_names(path):
        loaded = importlib.import_module(module)
        if name is not None and not hasattr(loaded, name):
            try:
                importlib.import_module(f"{module}.{name}")
            except ImportError:
                missing.append(f"{module}.{name}")
    assert not missing, f"{path.name} imports names that do not exist: {missing}"


def test_the_check_can_fail(tmp_path):
    bad = tmp_path / "b.py"
    bad.write_text("from envs.env_config import NO_SUCH_NAME\n")
    assert imported_names(bad) == [("envs.env_config", "NO_SUCH_NAME")]
    assert not hasattr(importlib.import_module("envs.env_config"), "NO_SUCH_NAME")
