"""Every path argument of the CLI, given the wrong kind of thing: a file where a folder is wanted,
a folder where a file is wanted, a symbolic link to nothing, a name longer than a file system takes.
Each is one line on stderr naming the argument or the path, exit status 2, and nothing written."""

from __future__ import annotations

from pathlib import Path

import pytest

from lab.cli import main

ROOT = Path(__file__).resolve().parents[3]
LONG = "x" * 300

TRAIN = """\
name: paths
env: {id: pharos-accel-v0, config: {}}
agent: {algorithm: icarus, alpha: 0.5, discretizer: {speed: [0, 20, 40, 60, 80, 121]}}
budget: {timesteps: 300}
seed: 1
evaluation: {interval: 0, episodes: 1}
output: {checkpoint_interval: 100, plot: false}
"""
COMPARE = f"""\
name: paths_compare
env: {{id: pharos-accel-v0, config: {{}}}}
budget_timesteps: 200
seeds: 1
evaluation_interval: 100
final_episodes: 1
methods:
  icarus: {{experiment: {ROOT / "configs/accel.yaml"}}}
  rule_based: {{experiment: {ROOT / "configs/rule_based_accel.yaml"}}}
"""
TUNE = f"""\
base: {ROOT / "configs/accel.yaml"}
name: paths_tune
budget: {{laps: null, timesteps: 200}}
evaluation: {{interval: 100, episodes: 1}}
search:
  agent.alpha: {{low: 0.05, high: 1.0}}
tune: {{trials: 1, final_episodes: 1}}
"""


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """A trained run, and one config of each kind."""
    folder = tmp_path_factory.mktemp("paths")
    (folder / "train.yaml").write_text(TRAIN)
    (folder / "compare.yaml").write_text(COMPARE)
    (folder / "tune.yaml").write_text(TUNE)
    (folder / "reproduce.yaml").write_text(f"experiment: {ROOT / 'configs/accel.yaml'}\nruns: 1\n")
    assert main(["train", str(folder / "train.yaml"), "--out", str(folder / "run"), "--no-progress"]) == 0
    return folder


#: (argument, kind wanted, the command with {} where the path goes)
FOLDER_ARGUMENTS = [
    ("train --out", ["train", "{train}", "--out", "{}", "--no-progress"]),
    ("train --resume", ["train", "--resume", "{}", "--no-progress"]),
    ("evaluate --video", ["evaluate", "{run}", "--episodes", "1", "--video", "{}", "--no-gap"]),
    ("plot RUN", ["plot", "{}"]),
    ("compare --out", ["compare", "{compare}", "--out", "{}"]),
    ("compare --reanalyse", ["compare", "{compare}", "--reanalyse", "{}", "--out", "{tmp}/again"]),
    ("compare --reanalyse --out", ["compare", "{compare}", "--reanalyse", "{tmp}/none", "--out", "{}"]),
    ("reproduce --out", ["reproduce", "--config", "{reproduce}", "--out", "{}"]),
    ("reproduce --reanalyse", ["reproduce", "--config", "{reproduce}", "--reanalyse", "{}", "--out", "{tmp}/x"]),
    ("tune --out", ["tune", "{tune}", "--out", "{}"]),
]
FILE_ARGUMENTS = [
    ("train CONFIG", ["train", "{}", "--out", "{tmp}/new", "--no-progress"]),
    ("evaluate --config", ["evaluate", "{run}/model.npz", "--config", "{}", "--episodes", "1"]),
    ("evaluate --out", ["evaluate", "{run}", "--episodes", "1", "--no-gap", "--out", "{}"]),
    ("plot --out", ["plot", "{run}", "--out", "{}"]),
    ("compare CONFIG", ["compare", "{}", "--out", "{tmp}/new"]),
    ("reproduce --config", ["reproduce", "--config", "{}", "--out", "{tmp}/new"]),
    ("reproduce --ablation", ["reproduce", "--config", "{reproduce}", "--ablation", "{}"]),
    ("tune CONFIG", ["tune", "{}", "--out", "{tmp}/new"]),
]


def _wrong(tmp_path: Path, kind: str) -> Path:
    if kind == "file":
        path = tmp_path / "a_file"
        path.write_text("not a folder\n")
    elif kind == "folder":
        path = tmp_path / "a_folder"
        path.mkdir()
    elif kind == "dangling symlink":
        path = tmp_path / "link"
        path.symlink_to(tmp_path / "nowhere")
    else:
        path = tmp_path / LONG
    return path


def _run(command: list[str], path: Path, files: Path, tmp_path: Path) -> list[str]:
    names = {
        "train": files / "train.yaml",
        "compare": files / "compare.yaml",
        "tune": files / "tune.yaml",
        "reproduce": files / "reproduce.yaml",
        "run": files / "run",
        "tmp": tmp_path,
    }
    return [part.replace("{}", str(path)).format(**names) if "{" in part else part for part in command]


#: what the line says, per kind of wrong path
SAYS = {
    "file": "{path} is a file, not a folder",
    "folder": "{path} is a folder, not a file",
    "dangling symlink": "{path} is a symbolic link to {target}, which does not exist",
    "over-long name": "the name xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx... is 300 bytes long (at most 255)",
}


def _check(capsys, tmp_path: Path, argv: list[str], before: set[str], kind: str, path: Path) -> None:
    assert main(argv) == 2, argv
    err = capsys.readouterr().err
    assert err.startswith("icarus: error: ") and err.count("\n") == 1, err
    assert "Traceback" not in err
    assert SAYS[kind].format(path=path, target=tmp_path / "nowhere") in err, err
    assert {p.name for p in tmp_path.iterdir()} == before, "something was written"


@pytest.mark.parametrize("kind", ["file", "dangling symlink", "over-long name"])
@pytest.mark.parametrize(("argument", "command"), FOLDER_ARGUMENTS, ids=[a for a, _ in FOLDER_ARGUMENTS])
def test_a_folder_argument_given_the_wrong_thing_is_one_line(tmp_path, capsys, files, argument, command, kind):
    path = _wrong(tmp_path, kind)
    before = {p.name for p in tmp_path.iterdir()}
    _check(capsys, tmp_path, _run(command, path, files, tmp_path), before, kind, path)


@pytest.mark.parametrize("kind", ["folder", "dangling symlink", "over-long name"])
@pytest.mark.parametrize(("argument", "command"), FILE_ARGUMENTS, ids=[a for a, _ in FILE_ARGUMENTS])
def test_a_file_argument_given_the_wrong_thing_is_one_line(tmp_path, capsys, files, argument, command, kind):
    path = _wrong(tmp_path, kind)
    before = {p.name for p in tmp_path.iterdir()}
    _check(capsys, tmp_path, _run(command, path, files, tmp_path), before, kind, path)
