"""The layout holds: one-way dependencies between the packages, and no torch behind ``import icarus``."""

from __future__ import annotations

import ast
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("icarus_common", "icarus", "lab", "envs", "pharos_remote", "baselines", "subsumption")
#: package -> the project packages it may import (the arrows of docs/CONTRACTS.md)
ALLOWED = {
    "icarus_common": set(),
    "envs": {"icarus_common"},
    "pharos_remote": {"icarus_common", "envs"},  # envs' ids and lap rule, never the env classes
    "icarus": {"icarus_common"},
    "baselines": {"icarus_common", "icarus", "envs"},
    "subsumption": {"icarus_common", "icarus", "envs"},
    "lab": {"icarus_common", "icarus", "envs", "pharos_remote", "baselines", "subsumption"},
}
#: gymnasium entry points: the one table of env ids names the remote env's class lazily, by string
NAMED_BY_STRING = {"envs": {"pharos_remote"}}


def imported_packages(path: Path) -> set[str]:
    """Top-level project packages a module imports, at any depth of the module (lazy imports too)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {alias.name.split(".")[0] for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module.split(".")[0])
    return names & set(PACKAGES)


@pytest.mark.parametrize("package", PACKAGES)
def test_each_package_imports_only_the_packages_below_it(package):
    wrong = {
        str(path.relative_to(ROOT)): sorted(found - ALLOWED[package] - {package})
        for path in (ROOT / package).rglob("*.py")
        if (found := imported_packages(path)) - ALLOWED[package] - {package}
    }
    assert not wrong, f"{package} imports packages it must not: {wrong}"


def modules_named_by_string(path: Path) -> set[str]:
    """Project packages a module names in a string constant as a module path (``"baselines.dqn:ALGORITHM"``)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    pattern = re.compile(rf"^({'|'.join(PACKAGES)})(\.\w+)+(:\w+)?$")
    return {
        match.group(1)
        for node in ast.walk(tree)
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and (match := pattern.match(node.value))
    }


@pytest.mark.parametrize("package", PACKAGES)
def test_no_package_names_another_by_string(package):
    """The algorithm registry is a table of objects, not of "module:attribute" strings to import."""
    wrong = {
        str(path.relative_to(ROOT)): sorted(named - {package})
        for path in (ROOT / package).rglob("*.py")
        if (named := modules_named_by_string(path)) - {package} - NAMED_BY_STRING.get(package, set())
    }
    assert not wrong, wrong


def test_the_checks_can_fail(tmp_path):
    module = tmp_path / "m.py"
    module.write_text(
        "import lab.run.training\nfrom subsumption.stack import SubsumptionStack\ndef f():\n    import envs\n"
        "REGISTRY = {'dqn': 'baselines.dqn:ALGORITHM'}\n"
    )
    assert imported_packages(module) == {"lab", "subsumption", "envs"}
    assert modules_named_by_string(module) == {"baselines"}


def test_import_icarus_imports_neither_torch_nor_stable_baselines3():
    code = (
        "import icarus, sys; assert 'torch' not in sys.modules and 'stable_baselines3' not in sys.modules, "
        "sorted(m for m in sys.modules if m.startswith(('torch', 'stable_baselines3')))"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert result.returncode == 0, result.stderr


def test_predicting_with_a_loaded_icarus_needs_no_torch(tmp_path):
    """The tabular agent alone (load, predict) never pays for torch; learning on an env uses SB3's VecEnv."""
    import gymnasium as gym

    from icarus import Icarus

    Icarus(gym.make("FrozenLake-v1"), seed=0).learn(50).save(tmp_path / "agent.npz")
    code = (
        "import sys, numpy as np; from icarus import Icarus; "
        f"a = Icarus.load({str(tmp_path / 'agent.npz')!r}); a.predict(np.int64(3), deterministic=True); "
        "assert 'torch' not in sys.modules and 'stable_baselines3' not in sys.modules"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert result.returncode == 0, result.stderr


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _under_type_checking(node: ast.AST, parents: dict) -> bool:
    """True inside ``if TYPE_CHECKING:`` (annotations only: never imported at run time)."""
    while node in parents:
        node = parents[node]
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            return True
    return False


def imported_modules(path: Path, known: set[str]) -> set[str]:
    """Project modules ``path`` imports anywhere in it (function-level imports too; not under
    ``TYPE_CHECKING``): ``from a.b import c`` is ``a.b.c`` if that is a module, else ``a.b``."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    parents = {child: node for node in ast.walk(tree) for child in ast.iter_child_nodes(node)}
    found = set()
    for node in ast.walk(tree):
        if _under_type_checking(node, parents):
            continue
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            for alias in node.names:
                found.add(f"{node.module}.{alias.name}" if f"{node.module}.{alias.name}" in known else node.module)
    return found & known


def import_graph(root: Path = ROOT, packages=PACKAGES) -> dict[str, set[str]]:
    paths = [path for package in packages for path in (root / package).rglob("*.py")]
    known = {
        _module_name(path) if root == ROOT else ".".join(path.relative_to(root).with_suffix("").parts) for path in paths
    }
    graph = {}
    for path in paths:
        name = ".".join(path.relative_to(root).with_suffix("").parts).removesuffix(".__init__")
        graph[name] = imported_modules(path, known) - {name}
    return graph


def import_cycles(graph: dict[str, set[str]]) -> set[frozenset[str]]:
    """Each pair of modules that import each other, directly or through others (Tarjan's strongly
    connected components of more than one module, reported as their member pairs)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    components = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for child in sorted(graph.get(node, ())):
            if child not in index:
                visit(child)
                low[node] = min(low[node], low[child])
            elif child in on_stack:
                low[node] = min(low[node], index[child])
        if low[node] == index[node]:
            component = set()
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.add(member)
                if member == node:
                    break
            if len(component) > 1:
                components.append(component)

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return {frozenset((a, b)) for component in components for a in component for b in graph[a] & component}


#: a cycle being broken elsewhere; strict, so the marker fails the day it is gone
def test_no_module_imports_one_that_imports_it_back():
    cycles = import_cycles(import_graph())
    assert not cycles, sorted(sorted(pair) for pair in cycles)


def test_the_cycle_check_can_fail(tmp_path):
    package = tmp_path / "pkg"
    package.mkdir()
    (package / "__init__.py").write_text("")
    (package / "a.py").write_text("from pkg import b\n")
    (package / "b.py").write_text("def f():\n    from pkg.a import g\n")  # a function-level import counts
    (package / "c.py").write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from pkg import a\n")
    graph = import_graph(tmp_path, ("pkg",))
    assert import_cycles(graph) == {frozenset({"pkg.a", "pkg.b"})}
