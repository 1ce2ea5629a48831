"""`icarus tune` on a shared study: no repeated draws between processes, each counts only its own
trials, a failing trial is FAIL and the study goes on, a killed trial does not stay RUNNING, a
search range is checked at both ends, and a bad --storage or --out is one line."""

from __future__ import annotations

import csv
import os
import socket
import subprocess
import sys
from pathlib import Path

import pytest

from lab.cli import main
from lab.experiments import tuning
from lab.experiments.tuning import TuneWorker, default_storage, load_tune_spec, open_study, optimize_worker

optuna = pytest.importorskip("optuna")

ROOT = Path(__file__).resolve().parents[3]
TINY = f"""\
base: {ROOT / "configs/accel.yaml"}
name: tiny_tune
budget: {{laps: null, timesteps: 400}}
evaluation: {{interval: 200, episodes: 1}}
output: {{checkpoint_interval: 0, plot: false}}
search:
  agent.alpha: {{low: 0.05, high: 1.0, log: true}}
  agent.planning_limit: {{choices: [1, 5, 10, 50]}}
tune: {{trials: 2, final_episodes: 1, sampler: random}}
"""


def _spec(tmp_path: Path, text: str = TINY):
    path = tmp_path / "tune.yaml"
    path.write_text(text)
    return load_tune_spec(path)


def _study(spec, out: Path):
    out.mkdir(parents=True, exist_ok=True)
    storage = default_storage(out)
    open_study(spec, storage, sampler_seed=0, create=True)
    return storage


def _quick_trial(trial, spec, out):
    """The objective without training: the sampled values, scored by alpha."""
    params = {key: rng.suggest(trial, key) for key, rng in spec.search.items()}
    return float(params["agent.alpha"])


def test_two_processes_on_one_study_draw_different_values_and_count_only_their_own(tmp_path, monkeypatch):
    spec = _spec(tmp_path)
    out = tmp_path / "study"
    storage = _study(spec, out)
    # Two `icarus tune` started on the same study at the same moment have the same trial count and the
    # same sampler seed; the second is run from inside the first's first trial, so they interleave.
    other: list[int] = []
    started = []

    def interleaved(trial, spec, out):
        if not started:
            started.append(trial.number)
            other.append(optimize_worker(TuneWorker(spec, storage, str(out), 2, 0)))
        return _quick_trial(trial, spec, out)

    monkeypatch.setattr(tuning, "run_trial", interleaved)
    assert optimize_worker(TuneWorker(spec, storage, str(out), 2, 0)) == 2
    assert other == [2]  # each ran 2, and says 2, though 4 were added meanwhile
    trials = open_study(spec, storage, sampler_seed=0).trials
    assert [t.state.name for t in trials] == ["COMPLETE"] * 4
    alphas = [t.params["agent.alpha"] for t in trials]
    assert len(set(alphas)) == 4, alphas  # no trial repeats another's draws


def test_the_draws_of_a_trial_depend_on_its_number_not_on_the_worker(tmp_path, monkeypatch):
    monkeypatch.setattr(tuning, "run_trial", _quick_trial)
    spec = _spec(tmp_path)
    one, two = tmp_path / "one", tmp_path / "two"
    optimize_worker(TuneWorker(spec, _study(spec, one), str(one), 3, 0))
    storage = _study(spec, two)
    for _ in range(3):  # three workers of one trial each
        optimize_worker(TuneWorker(spec, storage, str(two), 1, 0))
    params = [[t.params for t in open_study(spec, default_storage(f), sampler_seed=0).trials] for f in (one, two)]
    assert params[0] == params[1]


def test_a_failing_trial_is_recorded_as_fail_and_the_worker_goes_on(tmp_path, monkeypatch, capsys):
    spec = _spec(tmp_path)
    out = tmp_path / "study"
    storage = _study(spec, out)

    def first_fails(trial, spec, out):
        value = _quick_trial(trial, spec, out)
        if trial.number == 0:
            raise RuntimeError("no such thing")
        return value

    monkeypatch.setattr(tuning, "run_trial", first_fails)
    assert optimize_worker(TuneWorker(spec, storage, str(out), 2, 0)) == 2
    trials = open_study(spec, storage, sampler_seed=0).trials
    assert [t.state.name for t in trials] == ["FAIL", "COMPLETE"]
    assert trials[0].user_attrs["error"].startswith("RuntimeError: no such thing at ")
    err = capsys.readouterr().err.splitlines()
    assert err[0].startswith("  trial 0: FAIL (agent.alpha=") and "RuntimeError: no such thing" in err[0]
    assert err[1].startswith("  trial 1: COMPLETE, objective ")
    assert "Traceback" not in "\n".join(err)


def test_a_killed_trial_is_marked_fail_when_the_study_resumes(tmp_path, capsys):
    spec = _spec(tmp_path)
    out = tmp_path / "study"
    storage = _study(spec, out)
    study = open_study(spec, storage, sampler_seed=0)
    gone = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    trial = study.ask()  # what a worker killed mid-trial leaves: RUNNING, its process gone
    trial.set_user_attr("worker", f"{socket.gethostname()}:{int(gone.stdout)}")
    alive = study.ask()  # a trial another live process is running is left alone
    alive.set_user_attr("worker", f"{socket.gethostname()}:{os.getpid()}")
    assert tuning.fail_dead_trials(study) == [0]
    states = [t.state.name for t in open_study(spec, storage, sampler_seed=0).trials]
    assert states == ["FAIL", "RUNNING"]


def test_a_resumed_tune_reports_the_killed_trial_as_fail(tmp_path, capsys):
    path = tmp_path / "tune.yaml"
    path.write_text(TINY)
    spec = load_tune_spec(path)
    out = tmp_path / "study"
    study = open_study(spec, _study(spec, out), sampler_seed=0)
    gone = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    study.ask().set_user_attr("worker", f"{socket.gethostname()}:{int(gone.stdout)}")
    assert main(["tune", str(path), "--out", str(out), "--trials", "1"]) == 0
    assert "trials 0 were killed mid-trial (their worker is gone): marked FAIL" in capsys.readouterr().err
    with (out / "trials.csv").open() as handle:
        assert [row["state"] for row in csv.DictReader(handle)] == ["FAIL", "COMPLETE"]


def test_a_search_range_is_checked_at_both_ends(tmp_path, capsys):
    path = tmp_path / "tune.yaml"
    path.write_text(TINY.replace("agent.alpha: {low: 0.05, high: 1.0, log: true}", "agent.alpha: {low: 0.5, high: 50}"))
    assert main(["tune", str(path), "--out", str(tmp_path / "study")]) == 2
    err = capsys.readouterr().err
    assert err == (
        f"icarus: error: {path} [search.agent.alpha = 50]: agent.alpha must be in (0, 1], got 50\n"
    )
    path.write_text(TINY.replace("choices: [1, 5, 10, 50]", "choices: [1, 5, -3]"))
    assert main(["tune", str(path), "--out", str(tmp_path / "study")]) == 2
    assert "[search.agent.planning_limit = -3]" in capsys.readouterr().err
    assert not (tmp_path / "study").exists()


def test_an_out_that_holds_another_studys_trials_is_refused(tmp_path, capsys):
    path = tmp_path / "tune.yaml"
    path.write_text(TINY)
    out = tmp_path / "study"
    (out / "runs" / "trial_0000" / "seed_1000").mkdir(parents=True)
    other = load_tune_spec(path)
    open_study(other, default_storage(out), sampler_seed=0, create=True)  # tiny_tune is there ...
    path.write_text(TINY.replace("name: tiny_tune", "name: another"))  # ... and this is a new study
    assert main(["tune", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"icarus: error: --out {out} holds the trials of another study ") and err.count("\n") == 1


@pytest.mark.parametrize(
    ("storage", "message"),
    [
        ("bogus://x", "--storage 'bogus://x': cannot open the study's database: Can't load plugin: "),
        ("sqlite:////", "is a folder, not a database file"),
        ("sqlite:////nonexistent-folder/db", "--storage 'sqlite:////nonexistent-folder/db': the folder "),
        ("not a url", "--storage 'not a url' is not a database URL (Could not parse SQLAlchemy URL"),
        ("mysql://user@host/db", "--storage 'mysql://user@host/db': cannot open the study's database: "),
        ("", "--storage is empty: give an RDB URL"),
        ("NOT_A_DB", "cannot open the study's database: (sqlite3.DatabaseError) file is not a database"),
    ],
)
def test_storage_errors_are_one_line(tmp_path, capsys, storage, message):
    if storage == "NOT_A_DB":
        (tmp_path / "junk.db").write_bytes(b"not a database, " * 100)
        storage = f"sqlite:///{tmp_path / 'junk.db'}"
    path = tmp_path / "tune.yaml"
    path.write_text(TINY)
    assert main(["tune", str(path), "--out", str(tmp_path / "study"), "--storage", storage]) == 2
    err = capsys.readouterr().err
    assert err.startswith("icarus: error: ") and message in err and err.count("\n") == 1
    assert not (tmp_path / "study").exists()


def test_importances_from_fewer_than_three_trials_are_flagged(tmp_path, capsys):
    path = tmp_path / "tune.yaml"
    path.write_text(TINY)
    assert main(["tune", str(path), "--out", str(tmp_path / "study")]) == 0
    err = capsys.readouterr().err
    assert "warning: 2 complete trial(s): parameter importances from fewer than 3 trials mean nothing" in err
    assert err.count("  trial ") == 2  # one line per finished trial
