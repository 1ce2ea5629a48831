"""Sweeps resume: a comparison killed with SIGINT, SIGTERM or SIGKILL, run again into the same --out,
keeps the runs that finished, trains the others, stops its workers when told to, and ends with the
numbers of a sweep that was never interrupted (the wall-clock columns of resumed runs aside)."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from lab.cli import main
from lab.run.run_folder import RunFolder

ROOT = Path(__file__).resolve().parents[3]
GATE_HOOK = Path(__file__).resolve().parent / "gates"

TINY = f"""\
name: tiny_resume
env: {{id: pharos-accel-v0, config: {{}}}}
budget_timesteps: 400
seeds: 3
evaluation_interval: 200
final_episodes: 1
workers: 2
methods:
  icarus:
    experiment: {ROOT / "configs/accel.yaml"}
  rule_based:
    experiment: {ROOT / "configs/rule_based_accel.yaml"}
"""
TIMING = ("wall_time_s", "steps_per_s")


def _config(tmp_path: Path) -> Path:
    path = tmp_path / "compare.yaml"
    path.write_text(TINY)
    return path


@pytest.fixture(scope="module")
def clean(tmp_path_factory):
    """The same comparison, never interrupted."""
    folder = tmp_path_factory.mktemp("clean")
    assert main(["compare", str(_config(folder)), "--out", str(folder / "out")]) == 0
    return folder / "out"


def _recorded(out: Path) -> list[dict]:
    try:
        return json.loads((out / "sweep.json").read_text())
    except (FileNotFoundError, ValueError):
        return []


def _interrupt(tmp_path: Path, kill_signal: int) -> tuple[Path, list[dict]]:
    """Start the comparison with the gate, wait until seed 0 of icarus finished and two runs are
    blocked half-way, send ``kill_signal``; the out folder and what sweep.json held."""
    out, gate = tmp_path / "out", tmp_path / "gate"
    gate.mkdir()
    env = {
        **os.environ,
        "ICARUS_TEST_SWEEP_GATE": str(gate),
        "PYTHONPATH": os.pathsep.join([str(GATE_HOOK), os.environ.get("PYTHONPATH", "")]),
    }
    proc = subprocess.Popen(
        [sys.executable, "-m", "lab.cli", "compare", str(_config(tmp_path)), "--out", str(out), "--no-progress"],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    deadline = time.monotonic() + 600  # a bound for a stuck test only: nothing below depends on speed
    while time.monotonic() < deadline and proc.poll() is None:
        if len(_recorded(out)) == 1 and len(list(gate.glob("blocked-*"))) == 2:
            break
        time.sleep(0.05)
    assert proc.poll() is None, proc.stderr.read()
    if kill_signal == signal.SIGINT:
        os.killpg(proc.pid, signal.SIGINT)  # Ctrl-C in a terminal: the whole process group
    else:
        os.kill(proc.pid, kill_signal)
    _, err = proc.communicate(timeout=120)
    recorded = _recorded(out)
    if kill_signal == signal.SIGKILL:
        assert proc.returncode == -signal.SIGKILL
        for folder in (out / "runs").glob("*/seed_*"):  # the parent-death signal ends the workers
            RunFolder(folder).lock(wait=True).release()
    else:
        assert proc.returncode == 130, err
        assert "interrupted: 1 of 6 runs finished, recorded in" in err and err.rstrip().endswith("icarus: interrupted")
        for folder in (out / "runs").glob("*/seed_*"):  # no worker is left training: every lock is free
            RunFolder(folder).lock().release()
    return out, recorded


def _rows(out: Path) -> list[dict]:
    with (out / "comparison.csv").open() as handle:
        return [{k: v for k, v in row.items() if k not in TIMING} for row in csv.DictReader(handle)]


def _methods(out: Path) -> dict:
    summary = json.loads((out / "summary.json").read_text())
    return {m: {k: v for k, v in e.items() if k not in TIMING} for m, e in summary["methods"].items()}, summary


@pytest.mark.parametrize("kill_signal", [signal.SIGINT, signal.SIGTERM, signal.SIGKILL], ids=["INT", "TERM", "KILL"])
def test_a_killed_comparison_resumes_to_the_numbers_of_an_uninterrupted_one(tmp_path, clean, capsys, kill_signal):
    out, recorded = _interrupt(tmp_path, kill_signal)
    assert [(r["group"], r["seed"]) for r in recorded] == [("icarus", 0)]
    assert recorded[0]["run_dir"] == "runs/icarus/seed_0"  # relative to the sweep folder
    assert not (out / "runs" / "rule_based").exists()  # the jobs not started were not run by an orphan

    assert main(["compare", str(_config(tmp_path)), "--out", str(out), "--no-progress"]) == 0
    err = capsys.readouterr().err
    assert f"resuming the comparison in {out}: 1 of 6 runs already finished, 5 to run" in err
    after = _recorded(out)
    assert after[0] == recorded[0]  # the finished run kept as it was, its wall time too
    assert len(after) == 6
    assert _rows(out) == _rows(clean)
    methods, summary = _methods(out)
    clean_methods, clean_summary = _methods(clean)
    assert methods == clean_methods
    assert summary["rliable"] == clean_summary["rliable"]
    # the runs that were resumed have no wall time of their own (their time is not the whole run's)
    assert [r["wall_time_s"] is None for r in after] == [False, True, True, False, False, False]


def test_a_finished_comparison_run_again_trains_nothing_and_gives_the_same_table(tmp_path, clean, capsys):
    import shutil

    out = tmp_path / "copy"
    shutil.copytree(clean, out)
    assert main(["compare", str(_config(tmp_path)), "--out", str(out), "--no-progress", "--workers", "100000"]) == 0
    err = capsys.readouterr().err
    assert "6 runs (2 methods x 3 seeds, 400 steps each) on 6 workers" in err  # no more workers than runs
    assert "6 of 6 runs already finished, 0 to run" in err
    assert (out / "table.md").read_text() == (clean / "table.md").read_text()
    assert _recorded(out) == _recorded(clean)


def test_the_progress_bar_counts_the_runs_and_is_off_on_a_pipe(tmp_path, clean, capsys):
    import shutil

    out = tmp_path / "copy"
    shutil.copytree(clean, out)
    assert main(["compare", str(_config(tmp_path)), "--out", str(out), "--progress"]) == 0
    err = capsys.readouterr().err
    assert "runs: 100%" in err and "6/6" in err
    assert main(["compare", str(_config(tmp_path)), "--out", str(out)]) == 0  # stderr is no terminal here
    assert "runs: " not in capsys.readouterr().err


REPRODUCE = f"""\
experiment: {ROOT / "configs/accel.yaml"}
runs: 3
workers: 2
plots_per_condition: 0
overrides: [budget.laps=null, budget.timesteps=400]
"""


def test_a_reproduction_stopped_with_sigterm_resumes_to_the_numbers_of_an_uninterrupted_one(tmp_path, capsys):
    config = tmp_path / "reproduce.yaml"
    config.write_text(REPRODUCE)
    assert main(["reproduce", "--config", str(config), "--out", str(tmp_path / "clean")]) == 0
    out, gate = tmp_path / "out", tmp_path / "gate"
    gate.mkdir()
    env = {
        **os.environ,
        "ICARUS_TEST_SWEEP_GATE": str(gate),
        "PYTHONPATH": os.pathsep.join([str(GATE_HOOK), os.environ.get("PYTHONPATH", "")]),
    }
    command = [sys.executable, "-m", "lab.cli", "reproduce", "--config", str(config), "--out", str(out)]
    proc = subprocess.Popen(command, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 600
    while time.monotonic() < deadline and proc.poll() is None:
        if len(_recorded(out)) == 1 and len(list(gate.glob("blocked-*"))) == 2:
            break
        time.sleep(0.05)
    assert proc.poll() is None, proc.stderr.read()
    proc.terminate()
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130 and "interrupted: 1 of 6 runs finished" in err, err
    capsys.readouterr()
    assert main(["reproduce", "--config", str(config), "--out", str(out)]) == 0
    assert "1 of 6 runs already finished, 5 to run" in capsys.readouterr().err
    clean, resumed = (json.loads((tmp_path / f / "summary.json").read_text()) for f in ("clean", "out"))
    assert resumed["conditions"] == clean["conditions"] and resumed["reductions"] == clean["reductions"]
    settling = []
    for folder in (out, tmp_path / "clean"):
        with (folder / "settling.csv").open() as handle:
            settling.append([{k: v for k, v in row.items() if k != "run_dir"} for row in csv.DictReader(handle)])
    assert settling[0] == settling[1] and len(settling[0]) == 6


def test_a_smaller_sweep_into_a_larger_ones_folder_keeps_the_other_records(tmp_path, clean, capsys):
    import shutil

    out = tmp_path / "copy"
    shutil.copytree(clean, out)
    assert main(["compare", str(_config(tmp_path)), "--out", str(out), "--seeds", "2", "--no-progress"]) == 0
    assert "4 of 4 runs already finished, 0 to run" in capsys.readouterr().err
    assert sorted((r["group"], r["seed"]) for r in _recorded(out)) == sorted(
        (r["group"], r["seed"]) for r in _recorded(clean)
    )  # the seed-2 runs stay recorded
    assert {row["seed"] for row in _rows(out)} == {"0", "1"}


def _drop_key(config: Path, key: str) -> None:
    """Remove ``key: ...`` from every mapping of a run's config.yaml, as a run made before the key existed."""
    import yaml

    def drop(node):
        if isinstance(node, dict):
            return {k: drop(v) for k, v in node.items() if k != key}
        if isinstance(node, list):
            return [drop(v) for v in node]
        return node

    config.write_text(yaml.safe_dump(drop(yaml.safe_load(config.read_text()))))


def test_a_run_made_before_a_key_with_a_default_existed_is_still_resumed(tmp_path, clean, capsys):
    import shutil

    out = tmp_path / "copy"
    shutil.copytree(clean, out)
    config = out / "runs" / "icarus" / "seed_0" / "config.yaml"
    _drop_key(config, "pessimism")
    assert "pessimism" not in config.read_text()
    assert main(["compare", str(_config(tmp_path)), "--out", str(out), "--no-progress"]) == 0
    assert "6 of 6 runs already finished, 0 to run" in capsys.readouterr().err
    assert (out / "table.md").read_text() == (clean / "table.md").read_text()


def test_a_run_with_another_setting_is_refused(tmp_path, clean, capsys):
    import shutil

    out = tmp_path / "copy"
    shutil.copytree(clean, out)
    config = out / "runs" / "icarus" / "seed_0" / "config.yaml"
    text = config.read_text()
    assert "alpha: 0.5" in text
    config.write_text(text.replace("alpha: 0.5", "alpha: 0.3", 1))
    assert main(["compare", str(_config(tmp_path)), "--out", str(out), "--no-progress"]) == 2
    line = capsys.readouterr().err.splitlines()[-1]
    assert line == (
        f"icarus: error: {out} holds another comparison: {config} has other settings than icarus seed 0 here; "
        "choose another --out"
    )
