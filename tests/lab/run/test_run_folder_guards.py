"""Run folders guard themselves: one trainer at a time (a lock), no resume of a config edited by hand
(the budget and a remote env's address aside), output.folder templates that cannot fail or escape,
damaged logs as one-line errors, and a job retried into a killed attempt's folder (Ray) that resumes."""

from __future__ import annotations

import zipfile
from pathlib import Path

import numpy as np
import pytest
from stable_baselines3.common.callbacks import BaseCallback

from lab.cli import main
from lab.run.experiment import load_experiment_config, validate_experiment
from lab.run.run_folder import RunFolder
from lab.run.sweep import Job, run_job
from lab.run.training import train
from lab.run.trajectory_log import read_trajectory

BASE = """\
name: base
env: {id: pharos-accel-v0, config: {}}
agent: {algorithm: icarus, alpha: 0.5, discretizer: {speed: [0, 20, 40, 60, 80, 121]}}
budget: {timesteps: 300}
seed: 1
evaluation: {interval: 100, episodes: 1}
output: {checkpoint_interval: 100, plot: false}
"""


@pytest.fixture
def base(tmp_path) -> Path:
    path = tmp_path / "base.yaml"
    path.write_text(BASE)
    return path


def _train(base: Path, run: Path, *extra: str) -> int:
    return main(["train", str(base), "--out", str(run), "--no-progress", *extra])


def _one_line(capsys) -> str:
    err = capsys.readouterr().err
    assert err.startswith("icarus: error: ") and err.count("\n") == 1, err
    return err.removeprefix("icarus: error: ").rstrip("\n")


# --- the lock ------------------------------------------------------------------------------------


def test_a_run_folder_in_use_is_refused_to_a_second_trainer(tmp_path, base, capsys):
    run = tmp_path / "run"
    assert _train(base, run) == 0
    before = sorted(p.name for p in run.rglob("*"))
    with RunFolder(run).lock():  # another process training it (a flock is per open file: same effect)
        assert main(["train", "--resume", str(run), "--set", "budget.timesteps=600", "--no-progress"]) == 2
        assert _one_line(capsys) == (
            f"run folder {run} is in use by another process (its lock .lock is held): wait for that process to "
            "finish or stop it"
        )
        assert sorted(p.name for p in run.rglob("*") if p.name != ".lock") == before
    assert not (run / ".lock").exists()  # released and removed
    assert main(["train", "--resume", str(run), "--set", "budget.timesteps=600", "--no-progress"]) == 0


def test_a_new_run_into_a_folder_being_created_is_refused(tmp_path, base, capsys):
    run = tmp_path / "run"
    with RunFolder(run).lock():
        assert _train(base, run) == 2
        assert "is in use by another process" in _one_line(capsys)
    assert sorted(p.name for p in run.iterdir()) == []


# --- an edited config ------------------------------------------------------------------------------


def test_a_config_edited_before_resume_is_refused_but_the_budget_may_change(tmp_path, base, capsys):
    run = tmp_path / "run"
    assert _train(base, run) == 0
    config = run / "config.yaml"
    original = config.read_text()
    config.write_text(original.replace("alpha: 0.5", "alpha: 0.3"))
    assert main(["train", "--resume", str(run), "--set", "budget.timesteps=600", "--no-progress"]) == 2
    assert _one_line(capsys) == (
        f"{config} was edited since the run started: a resumed run keeps its settings (only --set "
        "budget.timesteps=N, budget.laps=N or env.kwargs.address=HOST:PORT may change); start a new run for new "
        "settings"
    )
    config.write_text(original.replace("timesteps: 300", "timesteps: 400"))  # the budget, by hand: accepted
    assert main(["train", "--resume", str(run), "--no-progress"]) == 0
    assert read_trajectory(run)["step"].tolist() == list(range(1, 401))
    assert load_experiment_config(config).budget.timesteps == 400


def test_the_settings_digest_is_the_first_line_and_the_config_still_reloads(tmp_path, base):
    run = tmp_path / "run"
    assert _train(base, run) == 0
    first = (run / "config.yaml").read_text().splitlines()[0]
    assert first.startswith("# settings digest: ") and len(first.split()[-1]) == 64
    assert load_experiment_config(run / "config.yaml").to_dict() == load_experiment_config(base).to_dict()


# --- output.folder templates --------------------------------------------------------------------


@pytest.mark.parametrize(
    ("setting", "message"),
    [
        ("output.folder=runs/{nme}", "output.folder 'runs/{nme}': only {name} and {seed} are filled in, got {nme}"),
        ("output.folder=runs/{0}", "output.folder 'runs/{0}': only {name} and {seed} are filled in, got {0}"),
        (
            "output.folder=runs/{name.__class__}",
            "output.folder 'runs/{name.__class__}': only {name} and {seed} are filled in, got {name.__class__}",
        ),
        ("output.folder=runs/{name!r}", "output.folder 'runs/{name!r}': only {name} and {seed} are filled in"),
        ("output.folder=runs/{seed:>5}", "output.folder 'runs/{seed:>5}': only {name} and {seed} are filled in"),
        ("output.folder=runs/{name", "output.folder 'runs/{name': "),
        ("name=../../x", "name '../../x' is used in output.folder 'runs/{name}-{seed}': it must be a plain file name"),
        ("output.folder=../outside/{name}", "output.folder '../outside/{name}' gives ../outside/base, which climbs"),
        ("name=" + "n" * 300, "output.folder: the name nnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnnn... is 302 bytes long"),
    ],
)
def test_a_bad_run_folder_template_is_one_line_and_writes_nothing(
    tmp_path, base, capsys, monkeypatch, setting, message
):
    monkeypatch.chdir(tmp_path)
    assert main(["train", str(base), "--set", setting, "--no-progress"]) == 2
    assert message in _one_line(capsys)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["base.yaml"]


def test_out_a_dangling_symlink_is_one_line(tmp_path, base, capsys):
    link = tmp_path / "link"
    link.symlink_to(tmp_path / "nowhere")
    assert _train(base, link) == 2
    assert _one_line(capsys) == f"run folder {link} is a symbolic link to {tmp_path / 'nowhere'}, which does not exist"


# --- damaged logs --------------------------------------------------------------------------------------


def test_plot_of_a_trajectory_with_a_non_numeric_row_or_missing_columns_is_one_line(tmp_path, base, capsys):
    run = tmp_path / "run"
    assert _train(base, run) == 0
    lines = (run / "trajectory.csv").read_text().splitlines(keepends=True)
    fields = lines[2].split(",")
    fields[4] = "abc"
    (run / "trajectory.csv").write_text("".join([lines[0], lines[1], ",".join(fields), *lines[3:]]))
    assert main(["plot", str(run)]) == 2
    assert _one_line(capsys) == f"{run / 'trajectory.csv'}: line 3, column 'speed_ftps' is not a number: 'abc'"
    header = lines[0].replace("speed_ftps,", "")
    (run / "trajectory.csv").write_text(header + "".join(lines[1:]))
    assert main(["plot", str(run)]) == 2
    assert _one_line(capsys) == f"{run / 'trajectory.csv'}: not a trajectory log: no column 'speed_ftps' in its header"


def test_resume_with_a_truncated_evaluations_file_is_one_line(tmp_path, base, capsys):
    run = tmp_path / "run"
    assert _train(base, run) == 0
    data = (run / "evaluations.npz").read_bytes()
    (run / "evaluations.npz").write_bytes(data[: len(data) // 2])
    assert main(["train", "--resume", str(run), "--set", "budget.timesteps=600", "--no-progress"]) == 2
    message = _one_line(capsys)
    assert message.startswith(f"{run / 'evaluations.npz'} is damaged (BadZipFile: ")
    assert message.endswith("; cannot resume its evaluations")
    with pytest.raises(zipfile.BadZipFile):
        zipfile.ZipFile(run / "evaluations.npz")  # left as it was


def test_resume_of_a_finished_run_with_a_header_only_trajectory_keeps_the_final_model(tmp_path, base, capsys):
    run = tmp_path / "run"
    assert _train(base, run) == 0
    header = (run / "trajectory.csv").read_text().splitlines(keepends=True)[0]
    (run / "trajectory.csv").write_text(header)
    model = (run / "model.npz").read_bytes()
    assert main(["train", "--resume", str(run), "--set", "budget.timesteps=600", "--no-progress"]) == 2
    assert _one_line(capsys) == (
        f"{run / 'trajectory.csv'} logs no step, yet the run has its final model model.npz: the log is damaged, so "
        "the step count to resume from is unknown; start a new run"
    )
    assert (run / "model.npz").read_bytes() == model
    assert not (run / "checkpoints" / "model_0_steps.npz").exists()


# --- a retried job -------------------------------------------------------------------------------------


class _Die(BaseCallback):
    """Ends the training at step 150 as a killed worker would (no final model, the logs half-way)."""

    def _on_step(self) -> bool:
        if self.model.num_timesteps == 150:
            raise SystemExit("killed")
        return True


def test_a_job_retried_into_the_folder_of_a_killed_attempt_resumes_it_to_the_same_numbers(tmp_path, base):
    from lab.run.yaml_io import load_yaml_file

    # A sweep's jobs keep no checkpoints (compare and reproduce set checkpoint_interval 0), so the resume
    # starts the run again from step 0 and the retried job gives the numbers of an uninterrupted one.
    experiment = {**load_yaml_file(base), "output": {"checkpoint_interval": 0, "plot": False}}
    first, again = (
        Job("icarus", 1, experiment, str(tmp_path / "a"), 2),
        Job("icarus", 1, experiment, str(tmp_path / "b"), 2),
    )
    with pytest.raises(SystemExit):
        train(validate_experiment(experiment), tmp_path / "a", progress=False, extra_callbacks=[_Die()])
    assert RunFolder(tmp_path / "a").is_run() and not (tmp_path / "a" / "model.npz").exists()
    retried, clean = run_job(first), run_job(again)
    assert retried.final == clean.final and retried.final_laps == clean.final_laps
    assert retried.wall_time_s is None and clean.wall_time_s > 0  # a resumed run's time is not the whole run's
    np.testing.assert_array_equal(
        read_trajectory(tmp_path / "a")["speed_ftps"], read_trajectory(tmp_path / "b")["speed_ftps"]
    )
    with np.load(tmp_path / "a" / "evaluations.npz") as a, np.load(tmp_path / "b" / "evaluations.npz") as b:
        assert a["timesteps"].tolist() == b["timesteps"].tolist() == [100, 200, 300]
        np.testing.assert_array_equal(a["results"], b["results"])


def test_evaluate_refuses_a_negative_seed_and_unplayable_speed_ups(tmp_path, base, capsys):
    run = tmp_path / "run"
    assert _train(base, run) == 0
    assert main(["evaluate", str(run), "--seed", "-1"]) == 2
    assert _one_line(capsys) == "--seed must be 0 or more (gymnasium's reset seeds are non-negative), got -1"
    for value in ("inf", "1e-300", "nan", "0", "-2"):
        assert main(["evaluate", str(run), "--video", str(tmp_path / "v"), "--speed-up", value]) == 2
        assert _one_line(capsys).startswith("--speed-up must be between 0.01 and 50 (a GIF frame lasts 10 ms to 655 s)")
    assert not (tmp_path / "v").exists() and not (run / "evaluation.json").exists()


def test_the_trajectory_log_does_not_import_the_run_folder():
    """run_folder imports trajectory_log (the state after a cut); the reverse would be a cycle."""
    import ast

    import lab.run.trajectory_log as module

    tree = ast.parse(Path(module.__file__).read_text())
    imported = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)} | {
        a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names
    }
    assert not {name for name in imported if name and name.startswith("lab.")}, imported
