"""Issue 17 items 6 and 7, as a property: after any sequence of SIGKILLs at random moments (seeded),
each followed by ``icarus train --resume``, the run folder tells one consistent story:
``trajectory.csv`` holds every step of the budget once, ``monitor.csv`` one row per lap the
trajectory finishes (with that lap's length and reward), ``evaluations.npz`` every scheduled
evaluation exactly once, and the final model the whole budget.

The training runs in forked children of the test process (no interpreter start-up per resume), so
a kill lands anywhere: mid-step, mid-checkpoint, mid-evaluation, right after a checkpoint."""

from __future__ import annotations

import multiprocessing
import os
import signal
import time
from pathlib import Path

import numpy as np
import pytest
from stable_baselines3.common.monitor import load_results

from lab.run.trajectory_log import read_trajectory

BUDGET = 2400
CHECKPOINT = 300
EVALUATION = 600
CONFIG = f"""\
name: kills
env: {{id: pharos-accel-v0, config: {{}}}}
agent: {{algorithm: icarus, alpha: 0.5, discretizer: {{speed: [0, 20, 40, 60, 64, 66, 80, 121]}}}}
budget: {{timesteps: {BUDGET}}}
seed: 5
evaluation: {{interval: {EVALUATION}, episodes: 1}}
output: {{checkpoint_interval: {CHECKPOINT}, plot: false}}
"""


def _child(arguments: list[str]) -> None:
    import sys

    sys.stdout = sys.stderr = open(os.devnull, "w")
    from lab.cli import main

    os._exit(main(arguments))


def _start(arguments: list[str]) -> multiprocessing.Process:
    process = multiprocessing.get_context("fork").Process(target=_child, args=(arguments,))
    process.start()
    return process


def _rows(run: Path) -> int:
    try:
        with (run / "trajectory.csv").open("rb") as handle:
            return max(0, handle.read().count(b"\n") - 1)
    except FileNotFoundError:
        return 0


def _checkpoints(run: Path) -> set[str]:
    return (
        {p.name for p in (run / "checkpoints").glob("model_*_steps.npz")} if (run / "checkpoints").exists() else set()
    )


def _kill_at_random(process: multiprocessing.Process, run: Path, rng: np.random.Generator) -> str:
    """SIGKILL ``process`` at a moment drawn from ``rng``: once the trajectory reaches a random
    row count, or right after the next checkpoint file appears. Returns what it waited for."""
    after_checkpoint = rng.random() < 0.4
    target = int(rng.integers(min(_rows(run) + 1, BUDGET - 1), BUDGET))
    seen = _checkpoints(run)
    deadline = time.monotonic() + 120
    while process.is_alive() and time.monotonic() < deadline:
        if after_checkpoint and _checkpoints(run) - seen:
            break
        if not after_checkpoint and _rows(run) >= target:
            break
        time.sleep(float(rng.uniform(0.0, 0.004)))
    if process.is_alive():
        os.kill(process.pid, signal.SIGKILL)
    process.join(30)
    return "after a checkpoint" if after_checkpoint else f"at row {target}"


def _laps(trajectory: dict[str, np.ndarray]) -> tuple[list[int], list[float]]:
    """Length and reward of every lap the trajectory finishes, in order."""
    lengths, rewards = [], []
    done = (trajectory["terminated"] + trajectory["truncated"]) > 0
    lap = trajectory["lap"]
    for index in np.flatnonzero(done):
        rows = lap == lap[index]
        lengths.append(int(rows.sum()))
        rewards.append(float(trajectory["reward"][rows].sum()))
    return lengths, rewards


def check_run(run: Path) -> None:
    trajectory = read_trajectory(run)
    assert trajectory["step"].tolist() == list(range(1, BUDGET + 1)), "not every step exactly once"
    assert np.all(np.diff(trajectory["cumulative_distance_ft"]) >= 0)
    monitor = load_results(str(run))
    lengths, rewards = _laps(trajectory)
    assert monitor["l"].tolist() == lengths, "monitor.csv and trajectory.csv disagree on the finished laps"
    np.testing.assert_allclose(monitor["r"].to_numpy(), rewards, rtol=0, atol=1e-4)
    with np.load(run / "evaluations.npz") as evaluations:
        assert evaluations["timesteps"].tolist() == list(range(EVALUATION, BUDGET + 1, EVALUATION))
        assert evaluations["results"].shape == (BUDGET // EVALUATION, 1)
    from icarus import Icarus

    assert Icarus.load(run / "model.npz").num_timesteps == BUDGET
    assert not [p for p in run.rglob("*") if p.name.startswith(".")], "temporary files left behind"


def kill_and_resume(tmp_path: Path, seed: int, kills: int) -> list[str]:
    rng = np.random.default_rng(seed)
    (tmp_path / "exp.yaml").write_text(CONFIG)
    run = tmp_path / "run"
    moments = []
    process = _start(["train", str(tmp_path / "exp.yaml"), "--out", str(run), "--no-progress"])
    for _ in range(kills):
        moments.append(_kill_at_random(process, run, rng))
        process = _start(["train", "--resume", str(run), "--no-progress"])
    process.join(300)
    assert process.exitcode == 0, f"the last resume failed after kills {moments}"
    return moments


#: (seed, kills): the quick suite's case, and the count the issue's closing note reports
QUICK = (20261216, 4)


def test_random_kills_then_resume_leave_consistent_logs(tmp_path):
    moments = kill_and_resume(tmp_path, *QUICK)
    check_run(tmp_path / "run")
    assert len(moments) == QUICK[1]


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(6))
def test_many_random_kills_then_resume_leave_consistent_logs(tmp_path, seed):
    kill_and_resume(tmp_path, seed, 8)
    check_run(tmp_path / "run")


def test_a_kill_right_after_the_checkpoint_of_an_evaluation_step_keeps_that_evaluation(tmp_path):
    """Item 7: the checkpoint at step 6000 used to be saved before the evaluation at 6000, so a
    kill between them lost that evaluation for good."""
    (tmp_path / "exp.yaml").write_text(CONFIG)
    run = tmp_path / "run"
    process = _start(["train", str(tmp_path / "exp.yaml"), "--out", str(run), "--no-progress"])
    checkpoint = run / "checkpoints" / f"model_{EVALUATION}_steps.npz"
    deadline = time.monotonic() + 120
    while process.is_alive() and not checkpoint.exists() and time.monotonic() < deadline:
        time.sleep(0.001)
    os.kill(process.pid, signal.SIGKILL)
    process.join(30)
    with np.load(run / "evaluations.npz") as evaluations:
        assert EVALUATION in evaluations["timesteps"].tolist()  # written before the checkpoint
    process = _start(["train", "--resume", str(run), "--no-progress"])
    process.join(300)
    assert process.exitcode == 0
    check_run(run)
