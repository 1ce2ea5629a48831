"""Issue 17 item 10: a read-only folder, a full disk (stood in for by ``ulimit -f``: RLIMIT_FSIZE)
or a path through a file is one line naming the file, exit 2, and leaves no temporary file behind
and no file changed, for every command that writes into a run folder."""

from __future__ import annotations

import os
import resource
import tempfile
from dataclasses import dataclass
from pathlib import Path

import pytest

from lab.cli import main

ROOT = Path(__file__).resolve().parents[3]

CONFIG = """\
name: fs
env: {id: pharos-accel-v0, config: {}}
agent: {algorithm: icarus, alpha: 0.5, discretizer: {speed: [0, 20, 40, 60, 80, 121]}}
budget: {timesteps: 400}
seed: 1
evaluation: {interval: 200, episodes: 1}
output: {checkpoint_interval: 100, plot: false}
"""


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    folder = tmp_path_factory.mktemp("fs")
    (folder / "exp.yaml").write_text(CONFIG)
    run = folder / "run"
    assert main(["train", str(folder / "exp.yaml"), "--out", str(run), "--no-progress"]) == 0
    return folder, run


def snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@dataclass
class Result:
    returncode: int
    stderr: str


@pytest.fixture
def icarus(capsys):
    """``icarus ARGS`` in this process, with RLIMIT_FSIZE (the soft limit only, restored after) set
    to ``file_size_limit`` bytes: pytest's capsys buffers in memory, so only the command's writes
    hit the limit (Python ignores SIGXFSZ: a write past the limit is an OSError, EFBIG)."""

    def run(*arguments: str, file_size_limit: int | None = None) -> Result:
        soft, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
        capsys.readouterr()
        if file_size_limit is not None:
            resource.setrlimit(resource.RLIMIT_FSIZE, (file_size_limit, hard))
        try:
            code = main(list(arguments))
        finally:
            resource.setrlimit(resource.RLIMIT_FSIZE, (soft, hard))
        # SDL (the renderer) may warn on stderr about XDG_RUNTIME_DIR: not ours, dropped
        err = "".join(line for line in capsys.readouterr().err.splitlines(True) if "XDG_RUNTIME_DIR" not in line)
        return Result(code, err)

    return run


def assert_one_line(result: Result, path: Path, reason: str) -> None:
    assert result.returncode == 2, result.stderr
    assert result.stderr == f"icarus: error: cannot write {path}: {reason}\n", result.stderr


def leftovers(folder: Path) -> list[str]:
    return [str(p) for p in folder.rglob("*") if p.name.startswith(".")]


#: (label, command arguments given the run folder, the file the error must name)
FULL_DISK_CASES = [
    ("evaluate", lambda run: ["evaluate", str(run), "--episodes", "1"], "evaluation.json"),
    ("evaluate --video", lambda run: ["evaluate", str(run), "--episodes", "1", "--video", str(run / "video")],
     "video/video-episode-0.gif"),
    ("plot", lambda run: ["plot", str(run)], "speed_vs_distance.png"),
    # a finished run is complete (nothing to write): extending it is what writes
    ("train --resume", lambda run: ["train", "--resume", str(run), "--set", "budget.timesteps=600", "--no-progress"],
     None),
]  # fmt: skip


@pytest.mark.parametrize(("label", "arguments", "name"), FULL_DISK_CASES, ids=[c[0] for c in FULL_DISK_CASES])
def test_a_full_disk_is_one_line_naming_the_file_and_changes_nothing(trained, icarus, label, arguments, name):
    _, run = trained
    before = snapshot(run)
    result = icarus(*arguments(run), file_size_limit=0)
    assert result.returncode == 2, result.stderr
    assert result.stderr.startswith(f"icarus: error: cannot write {run}/"), result.stderr
    assert result.stderr.endswith(": File too large\n") and result.stderr.count("\n") == 1, result.stderr
    if name is not None:
        assert_one_line(result, run / name, "File too large")
    assert leftovers(run) == []
    after = snapshot(run)
    if label == "train --resume":  # the logs are cut back to the checkpoint atomically or not at all
        assert set(after) == set(before)
    else:
        assert after == before


def test_a_full_disk_during_training_names_the_log_and_the_run_resumes(tmp_path, icarus):
    (tmp_path / "exp.yaml").write_text(CONFIG.replace("timesteps: 400", "timesteps: 1200"))
    run = tmp_path / "run"
    result = icarus("train", str(tmp_path / "exp.yaml"), "--out", str(run), "--no-progress",
                    file_size_limit=48 * 1024)  # fmt: skip
    assert result.returncode == 2, result.stderr
    assert result.stderr.count("\n") == 1 and result.stderr.endswith(": File too large\n"), result.stderr
    assert result.stderr.startswith(f"icarus: error: cannot write {run}/"), result.stderr
    assert leftovers(run) == []
    # with room again, the run continues from its newest checkpoint to the budget
    assert main(["train", "--resume", str(run), "--no-progress"]) == 0
    from lab.run.trajectory_log import read_trajectory

    assert read_trajectory(run)["step"].tolist() == list(range(1, 1201))


def test_a_run_folder_under_a_file_is_one_line(tmp_path, capsys):
    (tmp_path / "exp.yaml").write_text(CONFIG)
    (tmp_path / "afile").write_text("")
    code = main(["train", str(tmp_path / "exp.yaml"), "--out", str(tmp_path / "afile" / "run"), "--no-progress"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and err.startswith("icarus: error: "), err
    assert str(tmp_path / "afile") in err


def _chmod_takes_effect() -> bool:
    with tempfile.TemporaryDirectory() as folder:
        os.chmod(folder, 0o500)
        try:
            Path(folder, "probe").write_text("x")
        except PermissionError:
            return True
        finally:
            os.chmod(folder, 0o700)
        return False  # root (CAP_DAC_OVERRIDE) writes through a read-only mode


@pytest.mark.skipif(not _chmod_takes_effect(), reason="chmod has no effect for this user (root)")
@pytest.mark.parametrize(("label", "arguments", "name"), FULL_DISK_CASES, ids=[c[0] for c in FULL_DISK_CASES])
def test_a_read_only_run_folder_is_one_line_naming_the_file(trained, icarus, label, arguments, name):
    _, run = trained
    before = snapshot(run)
    modes = {p: p.stat().st_mode for p in [run, *run.rglob("*")] if p.is_dir()}
    for folder in modes:
        os.chmod(folder, 0o555)
    try:
        result = icarus(*arguments(run))
    finally:
        for folder, mode in modes.items():
            os.chmod(folder, mode)
    assert result.returncode == 2, result.stderr
    assert result.stderr.startswith(f"icarus: error: cannot write {run}/") and result.stderr.count("\n") == 1
    assert result.stderr.endswith(": Permission denied\n"), result.stderr
    assert snapshot(run) == before and leftovers(run) == []


def test_a_resume_removes_the_half_written_files_a_kill_left(tmp_path):
    from lab.run.run_folder import RunFolder

    run = RunFolder(tmp_path / "run")
    run.create("name: x\n")
    run.checkpoints.mkdir()
    (run.path / "trajectory.csv").write_text("step,lap,cumulative_distance_ft,terminated,truncated\n")
    stale = [run.path / ".model.partial.npz", run.path / "..model.partial.npz.k2j3.tmp",
             run.checkpoints / ".model_300_steps.npz.a8f.tmp", run.path / ".trajectory.csv.x1.tmp"]  # fmt: skip
    for path in stale:
        path.write_bytes(b"half")
    kept = [run.config, run.path / "trajectory.csv", run.path / ".hidden-notes"]
    kept[-1].write_text("mine")
    assert run.temporaries() == sorted(stale)
    run.truncate_to_step(0)
    assert not any(p.exists() for p in stale) and all(p.exists() for p in kept)


def test_atomic_writes_get_an_ordinary_file_mode(tmp_path):
    from icarus_common.atomic import atomic_write_text

    mask = os.umask(0o022)
    os.umask(mask)
    atomic_write_text(tmp_path / "f.txt", "x")
    assert (tmp_path / "f.txt").stat().st_mode & 0o777 == 0o666 & ~mask  # not mkstemp's 0600


@pytest.mark.parametrize(("label", "arguments", "name"), FULL_DISK_CASES, ids=[c[0] for c in FULL_DISK_CASES])
def test_a_refused_write_is_one_line_naming_the_file_also_as_root(trained, icarus, monkeypatch, label, arguments, name):
    """What a read-only folder does to a non-root user, done to every user: creating a file in the
    folder fails with EACCES (the chmod test above is skipped as root, whom modes do not stop)."""
    import errno
    import tempfile as tempfile_module

    _, run = trained
    before = snapshot(run)

    def refuse(*args, dir=None, **kwargs):
        if dir is not None and Path(dir).resolve().is_relative_to(run.resolve()):
            raise PermissionError(errno.EACCES, "Permission denied", str(Path(dir) / "tmpfile"))
        return original(*args, dir=dir, **kwargs)

    original = tempfile_module.mkstemp
    monkeypatch.setattr(tempfile_module, "mkstemp", refuse)
    result = icarus(*arguments(run))
    assert result.returncode == 2, result.stderr
    assert result.stderr.startswith(f"icarus: error: cannot write {run}/") and result.stderr.count("\n") == 1
    assert result.stderr.endswith(": Permission denied\n"), result.stderr
    if name is not None:
        assert_one_line(result, run / name, "Permission denied")
    assert snapshot(run) == before and leftovers(run) == []
