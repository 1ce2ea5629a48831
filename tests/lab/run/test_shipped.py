"""Shipped configs by name from any folder: the lookup, the copy with references, the wheel's data-files."""

from __future__ import annotations

import os
import shutil
import site
import subprocess
import sys
import tomllib
import venv
from pathlib import Path

import pytest

from icarus_common.errors import UserError
from lab.cli import main
from lab.run import shipped
from lab.run.shipped import copy_shipped, find_shipped, shipped_config, shipped_names

ROOT = Path(__file__).resolve().parents[3]
CONFIGS = ROOT / "configs"


def test_a_name_is_the_path_below_configs_with_or_without_its_suffix():
    expected = CONFIGS / "tuned" / "icarus_accel.yaml"
    for name in ("tuned/icarus_accel", "tuned/icarus_accel.yaml", "configs/tuned/icarus_accel.yaml"):
        assert find_shipped(name) == expected
    assert find_shipped("accel") == CONFIGS / "accel.yaml"
    assert find_shipped("rl_zoo3_dqn") == CONFIGS / "rl_zoo3_dqn.yml"
    assert find_shipped("ablations/reacceleration") == CONFIGS / "ablations" / "reacceleration.yaml"


def test_no_name_reaches_outside_configs():
    assert find_shipped("../pyproject.toml") is None
    assert find_shipped("tuned/../../README.md") is None
    assert find_shipped("nothing_here") is None


def test_an_unknown_name_is_a_user_error_naming_close_names():
    with pytest.raises(UserError) as error:
        shipped_config("acel")
    assert (
        str(error.value)
        == "acel: not among the package's configs; did you mean accel.yaml, ppo_accel.yaml, dqn_accel.yaml?"
    )
    with pytest.raises(FileNotFoundError, match="`icarus configs list` lists them"):  # callers catching it still do
        shipped_config("zzzzzz")


def test_every_file_under_configs_is_listed_and_shipped_by_the_wheel():
    on_disk = sorted(p.relative_to(CONFIGS).as_posix() for p in CONFIGS.rglob("*") if p.suffix in (".yaml", ".yml"))
    assert shipped_names() == on_disk
    data_files = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["data-files"]
    patterns = {target.removeprefix("share/icarus-rl/"): globs for target, globs in data_files.items()}
    shipped_by_wheel = set()
    for target, globs in patterns.items():
        for glob in globs:
            shipped_by_wheel |= {(Path(target) / p.name).relative_to("configs").as_posix() for p in ROOT.glob(glob)}
    assert sorted(shipped_by_wheel) == on_disk


def test_copy_keeps_the_layout_so_relative_references_hold(tmp_path):
    written = copy_shipped("tuned/compare_accel_tuned", tmp_path)
    names = sorted(p.relative_to(tmp_path).as_posix() for p in written)
    assert names == [
        "accel.yaml",
        "rule_based_accel.yaml",
        "tuned/compare_accel_tuned.yaml",
        "tuned/dqn_accel.yaml",
        "tuned/icarus_accel.yaml",
    ]
    assert (tmp_path / "accel.yaml").read_bytes() == (CONFIGS / "accel.yaml").read_bytes()
    from lab.experiments.comparison import load_compare_config

    _, methods = load_compare_config(tmp_path / "tuned" / "compare_accel_tuned.yaml")  # every reference resolves
    assert list(methods) == ["dqn_tuned", "icarus_tuned", "icarus", "rule_based"]


def test_copy_follows_the_base_chain_and_never_overwrites(tmp_path):
    assert sorted(p.name for p in copy_shipped("accel_bias", tmp_path)) == ["accel.yaml", "accel_bias.yaml"]
    with pytest.raises(UserError, match=r"accel_bias.yaml: already exists \(pass --force to overwrite\)$"):
        copy_shipped("accel_bias", tmp_path)
    (tmp_path / "accel.yaml").write_text("edited")
    copy_shipped("accel_bias", tmp_path, overwrite=True)
    assert (tmp_path / "accel.yaml").read_bytes() == (CONFIGS / "accel.yaml").read_bytes()


def test_the_wheel_prefix_is_searched_after_the_checkout(tmp_path, monkeypatch):
    """An installed wheel: lab/ in site-packages, configs under <prefix>/share/icarus-rl/configs."""
    prefix = tmp_path / "prefix"
    (prefix / shipped.DATA_DIR / "tuned").mkdir(parents=True)
    (prefix / shipped.DATA_DIR / "tuned" / "only_here.yaml").write_text("name: x\n")
    fake_module = tmp_path / "site-packages" / "lab" / "run" / "shipped.py"
    monkeypatch.setattr(shipped, "__file__", str(fake_module))
    monkeypatch.setattr(shipped.sys, "prefix", str(prefix))
    assert shipped.config_dirs()[0] == tmp_path / "site-packages" / "configs"
    assert find_shipped("tuned/only_here") == prefix / shipped.DATA_DIR / "tuned" / "only_here.yaml"
    assert shipped_names() == ["tuned/only_here.yaml"]


def test_cli_configs_list_path_copy_from_another_folder(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["configs", "list"]) == 0
    listing = capsys.readouterr().out
    assert "  tuned/icarus_accel.yaml" in listing and "  ablations/reacceleration.yaml" in listing
    assert main(["configs", "path", "accel"]) == 0
    assert capsys.readouterr().out == f"{CONFIGS / 'accel.yaml'}\n"
    assert main(["configs", "copy", "accel_bias"]) == 0
    assert capsys.readouterr().out == "wrote configs/accel_bias.yaml\nwrote configs/accel.yaml\n"
    assert main(["configs", "path", "nope"]) == 2
    assert (
        capsys.readouterr().err
        == "icarus: error: nope: not among the package's configs; `icarus configs list` lists them\n"
    )


def test_cli_a_config_argument_may_be_a_shipped_name(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["train", "accel", "--set", "budget.laps=1", "--no-progress", "--out", "run"]) == 0
    err = capsys.readouterr().err
    assert f"icarus: accel: using the shipped config {CONFIGS / 'accel.yaml'}\n" in err
    assert (tmp_path / "run" / "model.npz").is_file()


def test_cli_a_local_file_wins_over_a_shipped_name(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "accel").mkdir()  # a folder named accel here: the argument is left alone
    assert main(["train", "accel", "--no-progress"]) == 2
    assert capsys.readouterr().err == "icarus: error: CONFIG accel is a folder, not a file\n"


@pytest.mark.slow
def test_wheel_install_finds_the_configs_from_any_folder(tmp_path):
    """Build the wheel, install it (no editable path, no checkout on sys.path) into a venv and run from tmp."""
    wheels = tmp_path / "wheels"
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    source = tmp_path / "source"  # setuptools writes build/ and *.egg-info beside pyproject.toml: not in the checkout
    skip = shutil.ignore_patterns(".*", "build", "runs", "results", "*.egg-info", "__pycache__")
    shutil.copytree(ROOT, source, ignore=skip)
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-w", str(wheels), str(source)],
        check=True,
        capture_output=True,
        env=env,
        cwd=tmp_path,
    )
    venv.create(tmp_path / "venv", system_site_packages=True, with_pip=True)
    python = tmp_path / "venv" / "bin" / "python"
    # The dependencies without a download: this interpreter's site-packages (a venv's, which
    # --system-site-packages does not reach) appended by a .pth; its .pth files (an editable install
    # of the checkout) are not run from there, so only the wheel provides the project's packages.
    target = subprocess.run(
        [python, "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout.strip()
    Path(target, "zz_test_dependencies.pth").write_text("\n".join(site.getsitepackages()) + "\n")
    wheel = next(wheels.glob("icarus_rl-*.whl"))
    subprocess.run(
        [python, "-m", "pip", "install", "--no-deps", "--no-index", "--force-reinstall", str(wheel)],
        check=True,
        capture_output=True,
        env=env,
        cwd=tmp_path,
    )
    icarus = tmp_path / "venv" / "bin" / "icarus"
    work = tmp_path / "elsewhere"
    work.mkdir()

    def run(*args):
        return subprocess.run([icarus, *args], capture_output=True, text=True, env=env, cwd=work, check=False)

    data = tmp_path / "venv" / "share" / "icarus-rl" / "configs"
    listed = run("configs", "list")
    assert listed.returncode == 0, listed.stderr
    assert listed.stdout.startswith(f"shipped configs in {data}:\n")
    for name in (
        "accel.yaml",
        "tuned/icarus_accel.yaml",
        "tuned/compare_accel_tuned.yaml",
        "ablations/reacceleration.yaml",
    ):
        assert f"  {name}" in listed.stdout
    assert run("configs", "path", "tuned/icarus_accel").stdout == f"{data / 'tuned' / 'icarus_accel.yaml'}\n"
    trained = run("train", "tuned/icarus_accel", "--set", "budget.timesteps=300", "--no-progress", "--out", "run")
    assert trained.returncode == 0, trained.stderr
    assert "icarus: warning" not in trained.stderr
    assert (work / "run" / "model.npz").is_file()
    doctor = run("doctor")
    assert doctor.returncode == 0, doctor.stdout + doctor.stderr
    assert f"every package is icarus-rl's, from {tmp_path / 'venv' / 'lib'}" in doctor.stdout
