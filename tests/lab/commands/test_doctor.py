"""`icarus doctor` and the start-up check: a top-level package of another project is reported, not used silently."""

from __future__ import annotations

import importlib.metadata
from pathlib import Path

from lab.cli import main
from lab.commands import doctor

ROOT = Path(__file__).resolve().parents[3]


class FakeDistribution:
    def __init__(self, name: str, files: list[str], top_level: str | None = None):
        self.metadata = {"Name": name}
        self.files = files
        self._top = top_level

    def read_text(self, filename):
        return self._top if filename == "top_level.txt" else None


def test_every_package_is_found_beside_lab_here():
    assert doctor.home() == ROOT
    assert doctor.foreign_packages() == {}


def test_a_package_from_another_folder_is_foreign(tmp_path, monkeypatch):
    (tmp_path / "elsewhere_pkg").mkdir()
    (tmp_path / "elsewhere_pkg" / "__init__.py").write_text("")
    monkeypatch.syspath_prepend(str(tmp_path))
    assert doctor.foreign_packages(("elsewhere_pkg", "lab")) == {"elsewhere_pkg": tmp_path / "elsewhere_pkg"}
    assert doctor.foreign_packages(("elsewhere_pkg",), root=tmp_path) == {}


def test_a_missing_package_is_reported():
    assert doctor.foreign_packages(("no_such_package_here",)) == {"no_such_package_here": None}


def test_distributions_that_ship_our_names_are_listed(monkeypatch):
    fakes = [
        FakeDistribution("icarus-rl", ["envs/__init__.py", "lab/cli.py"], "envs\nlab\n"),
        FakeDistribution("envs", ["envs/__init__.py", "envs-1.0.dist-info/RECORD"]),
        FakeDistribution("lab", [], "lab\n"),
        FakeDistribution("numpy", ["numpy/__init__.py"], "numpy\n"),
    ]
    assert doctor.claimed_elsewhere(distributions=fakes) == {"envs": ["envs"], "lab": ["lab"]}
    assert "icarus-rl" in {dist.metadata["Name"] for dist in importlib.metadata.distributions()}  # really installed


def test_doctor_exits_1_and_names_the_clash(monkeypatch, capsys):
    fakes = [FakeDistribution("baselines", ["baselines/a.py"])]
    real = doctor.claimed_elsewhere
    monkeypatch.setattr(doctor, "claimed_elsewhere", lambda: real(distributions=fakes))
    assert main(["doctor"]) == 1
    captured = capsys.readouterr()
    assert f"baselines      CLASH  {ROOT / 'baselines'}  (also shipped by baselines)\n" in captured.out
    assert f"envs           ok     {ROOT / 'envs'}\n" in captured.out
    assert captured.err == "icarus doctor: a clash: install icarus-rl in a virtual environment of its own\n"


def test_doctor_passes_here(monkeypatch, capsys):
    monkeypatch.setattr(doctor, "claimed_elsewhere", lambda: {})
    assert main(["doctor"]) == 0
    assert capsys.readouterr().out.endswith(f"icarus doctor: every package is icarus-rl's, from {ROOT}\n")


def test_every_command_warns_when_a_package_is_foreign(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(doctor, "foreign_packages", lambda: {"icarus": tmp_path / "icarus", "lab_x": None})
    assert main(["configs", "path", "accel"]) == 0
    assert capsys.readouterr().err == (
        f"icarus: warning: package 'icarus' is imported from {tmp_path / 'icarus'}, not from this installation "
        f"({ROOT}): another project of that name? Run `icarus doctor`\n"
        f"icarus: warning: package 'lab_x' cannot be found, not from this installation ({ROOT}): another project "
        "of that name? Run `icarus doctor`\n"
    )
