"""`icarus train` / `--resume` / `evaluate` / `plot`: the run folder, end to end."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from stable_baselines3.common.monitor import load_results

from lab.cli import main
from lab.run.experiment import load_experiment_config
from lab.run.training import train
from lab.run.trajectory_log import read_trajectory

CONFIG = """\
name: runfolder
env: {{id: pharos-accel-v0, config: {{}}}}
agent:
  algorithm: icarus
  alpha: 0.5
  gamma: 0.95
  discretizer:
    speed: [0, 10, 20, 30, 40, 50, 58.75, 63.75, 66, 71.25, 80, 100, 121]
budget: {{timesteps: {steps}}}
seed: 3
evaluation: {{interval: {eval_interval}, episodes: 2}}
output: {{checkpoint_interval: {checkpoint}, plot: true}}
"""


def config_file(tmp_path, steps=600, eval_interval=200, checkpoint=200):
    path = tmp_path / "exp.yaml"
    path.write_text(CONFIG.format(steps=steps, eval_interval=eval_interval, checkpoint=checkpoint))
    return path


def test_train_writes_every_file_of_the_run_folder(tmp_path):
    run = tmp_path / "run"
    assert main(["train", str(config_file(tmp_path)), "--out", str(run), "--no-progress"]) == 0
    names = {p.name for p in run.iterdir()}
    assert {
        "config.yaml",
        "monitor.csv",
        "trajectory.csv",
        "evaluations.npz",
        "checkpoints",
        "model.npz",
        "speed_vs_distance.png",
    } <= names
    assert sorted(p.name for p in (run / "checkpoints").iterdir()) == [
        "model_200_steps.npz",
        "model_400_steps.npz",
        "model_600_steps.npz",
    ]
    # The resolved config reloads to the same experiment.
    assert (
        load_experiment_config(run / "config.yaml").to_dict() == load_experiment_config(tmp_path / "exp.yaml").to_dict()
    )
    # One trajectory row per real step, cumulative distance never decreasing.
    columns = read_trajectory(run)
    assert columns["step"].tolist() == list(range(1, 601))
    assert np.all(np.diff(columns["cumulative_distance_ft"]) >= 0)
    assert {"reward.progress", "reward.speed_limit", "reward.collision"} <= set(columns)
    # SB3 reads monitor.csv; its episode lengths add up to the steps of completed laps.
    monitor = load_results(str(run))
    done = np.flatnonzero(columns["truncated"] + columns["terminated"])
    assert monitor["l"].sum() == columns["step"][done[-1]]
    assert len(monitor) == len(done)
    # evaluations.npz with SB3's EvalCallback keys.
    with np.load(run / "evaluations.npz") as ev:
        assert ev["timesteps"].tolist() == [200, 400, 600]
        assert ev["results"].shape == (3, 2) and ev["ep_lengths"].shape == (3, 2)
        assert ev["lap_times"].shape == (3, 2)


def test_same_seed_same_run(tmp_path):
    config = load_experiment_config(config_file(tmp_path, eval_interval=0, checkpoint=0))
    train(config, tmp_path / "a", progress=False)
    train(config, tmp_path / "b", progress=False)
    a, b = read_trajectory(tmp_path / "a"), read_trajectory(tmp_path / "b")
    for key in ("speed_ftps", "action", "reward"):
        np.testing.assert_array_equal(a[key], b[key])


def test_existing_run_folder_is_not_overwritten(tmp_path, capsys):
    path = config_file(tmp_path, eval_interval=0, checkpoint=0)
    run = tmp_path / "run"
    assert main(["train", str(path), "--out", str(run), "--no-progress"]) == 0
    before = (run / "trajectory.csv").read_bytes()
    assert main(["train", str(path), "--out", str(run), "--no-progress"]) == 2
    assert "already exists and is not empty; continue it with 'icarus train --resume" in capsys.readouterr().err
    assert (run / "trajectory.csv").read_bytes() == before


@pytest.mark.parametrize("kill_signal", [signal.SIGKILL, signal.SIGINT])
def test_a_killed_run_resumes_with_the_step_count_and_without_losing_lines(tmp_path, kill_signal):
    steps = 30_000
    path = config_file(tmp_path, steps=steps, eval_interval=0, checkpoint=1000)
    run, gate = tmp_path / "run", tmp_path / "gate"
    gate.mkdir()
    # The training waits after its second checkpoint until the signal (tests/lab/run/gates): the kill
    # lands mid-run however loaded the machine is, never after the run has finished.
    env = {
        **os.environ,
        "ICARUS_TEST_TRAIN_GATE": str(gate),
        "PYTHONPATH": os.pathsep.join(
            [str(Path(__file__).resolve().parent / "gates"), os.environ.get("PYTHONPATH", "")]
        ),
    }
    proc = subprocess.Popen(
        [sys.executable, "-m", "lab.cli", "train", str(path), "--out", str(run), "--no-progress"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        env=env,
    )
    deadline = time.monotonic() + 600  # a bound for a stuck test only
    while time.monotonic() < deadline and proc.poll() is None and not list(gate.glob("blocked-*")):
        time.sleep(0.05)
    assert proc.poll() is None, proc.stderr.read()
    os.kill(proc.pid, kill_signal)
    proc.wait(timeout=120)
    # SIGKILL ends the process at once; SIGINT is a KeyboardInterrupt: "interrupted", status 130.
    assert proc.returncode == (-signal.SIGKILL if kill_signal == signal.SIGKILL else 130), proc.stderr.read()
    before = read_trajectory(run)["step"]
    checkpoints = sorted(int(p.name.split("_")[1]) for p in (run / "checkpoints").glob("model_*_steps.npz"))
    last = checkpoints[-1]
    assert len(before) >= last  # every completed step up to the kill was logged
    assert before.tolist()[:last] == list(range(1, last + 1))

    assert main(["train", "--resume", str(run), "--no-progress"]) == 0
    after = read_trajectory(run)
    assert after["step"].tolist() == list(range(1, steps + 1))  # one history, no gap, no repeat
    assert np.all(np.diff(after["cumulative_distance_ft"]) >= 0)
    # Rows after the checkpoint were moved aside, not deleted.
    discarded = run / "discarded" / f"trajectory-after-step-{last}.csv"
    if len(before) > last:
        assert discarded.exists()
        assert len(discarded.read_text().splitlines()) - 1 == len(before) - last
    from icarus import Icarus

    assert Icarus.load(run / "model.npz").num_timesteps == steps


def test_evaluate_a_run_and_a_checkpoint(tmp_path, capsys):
    run = tmp_path / "run"
    assert main(["train", str(config_file(tmp_path)), "--out", str(run), "--no-progress"]) == 0
    assert main(["evaluate", str(run), "--episodes", "2"]) == 0
    report = json.loads((run / "evaluation.json").read_text())
    assert len(report["episodes"]) == 2
    for episode in report["episodes"]:
        assert episode["steps"] > 0 and episode["collisions"] == 0
        assert set(episode) >= {"lap_time_s", "mean_speed_ftps", "time_above_limit_s", "filtered_commands"}
    checkpoint = run / "checkpoints" / "model_400_steps.npz"
    assert main(["evaluate", str(checkpoint), "--episodes", "1", "--out", str(tmp_path / "e.json")]) == 0
    assert json.loads((tmp_path / "e.json").read_text())["model"] == str(checkpoint)
    out = capsys.readouterr().out
    assert "mean lap time" in out


def test_evaluate_refuses_a_truncated_model_with_one_line(tmp_path, capsys):
    run = tmp_path / "run"
    assert main(["train", str(config_file(tmp_path)), "--out", str(run), "--no-progress"]) == 0
    model = run / "model.npz"
    model.write_bytes(model.read_bytes()[:100])
    assert main(["evaluate", str(run)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"icarus: error: cannot load {model}: ") and err.count("\n") == 1


def test_evaluate_video_writes_gifs(tmp_path):
    from PIL import Image

    run = tmp_path / "run"
    assert main(["train", str(config_file(tmp_path, steps=200)), "--out", str(run), "--no-progress"]) == 0
    assert main(["evaluate", str(run), "--episodes", "1", "--video", str(tmp_path / "video")]) == 0
    gif = Image.open(tmp_path / "video" / "video-episode-0.gif")
    assert gif.n_frames > 10
    frame = np.asarray(gif.convert("RGB"))
    assert frame.std() > 10  # a real frame, not a blank one


def test_plot_is_written_and_not_blank(tmp_path):
    from PIL import Image

    run = tmp_path / "run"
    assert main(["train", str(config_file(tmp_path, eval_interval=0)), "--out", str(run), "--no-progress"]) == 0
    out = tmp_path / "figure.png"
    assert main(["plot", str(run), "--out", str(out)]) == 0
    image = np.asarray(Image.open(out).convert("L"), dtype=float)
    assert image.shape[0] > 200 and image.shape[1] > 500
    assert (image < 128).mean() > 0.01  # axes, curve and labels drawn on the white background


@pytest.mark.parametrize("command", ["train", "evaluate", "plot", "reproduce", "compare", "serve-env"])
def test_every_subcommand_help_shows_examples(command, capsys):
    with pytest.raises(SystemExit) as info:
        main([command, "--help"])
    assert info.value.code == 0
    assert "examples:" in capsys.readouterr().out


def test_default_run_folders_are_numbered_not_overwritten(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    path = config_file(tmp_path, steps=100, eval_interval=0, checkpoint=0)
    config = load_experiment_config(path)
    first = train(config, progress=False)
    second = train(config, progress=False)
    assert first.run_dir == Path("runs/runfolder-3") and second.run_dir == Path("runs/runfolder-3_2")
    assert (first.run_dir / "model.npz").exists() and (second.run_dir / "model.npz").exists()


def test_resume_of_a_lap_budget_counts_only_finished_laps(tmp_path):
    # Kill (in effect) a 3-lap run in the middle of lap 1: keep its logs up to a mid-lap checkpoint.
    path = tmp_path / "exp.yaml"
    path.write_text(
        CONFIG.format(steps=1, eval_interval=0, checkpoint=150).replace("budget: {timesteps: 1}", "budget: {laps: 3}")
    )
    run = tmp_path / "run"
    assert main(["train", str(path), "--out", str(run), "--no-progress"]) == 0
    full = read_trajectory(run)
    lap_ends = np.flatnonzero(full["truncated"] + full["terminated"])
    mid_lap_1 = [c for c in range(150, len(full["step"]), 150) if full["lap"][c - 1] == 1 and c - 1 not in lap_ends]
    assert mid_lap_1, "no checkpoint fell inside lap 1"
    keep = mid_lap_1[0]
    for p in (run / "checkpoints").glob("*.npz"):
        if int(p.name.split("_")[1]) > keep:
            p.unlink()
    (run / "model.npz").unlink()
    assert main(["train", "--resume", str(run), "--no-progress"]) == 0
    after = read_trajectory(run)
    done = after["truncated"] + after["terminated"]
    # Lap 0 finished before the checkpoint, lap 1 was abandoned by the resume: laps 2 and 3 complete
    # the 3-lap budget (only finished laps count).
    assert int(done.sum()) == 3
    assert sorted(set(after["lap"].astype(int).tolist())) == [0, 1, 2, 3]
    assert after["step"].tolist() == list(range(1, len(after["step"]) + 1))


def test_progress_on_a_pipe_is_plain_lines_ending_with_the_total(tmp_path, capsys):
    # Not a terminal (pytest captures stderr): no tqdm bar, one closing line with the count.
    assert (
        main(
            [
                "train",
                str(config_file(tmp_path, steps=300, eval_interval=0, checkpoint=0)),
                "--out",
                str(tmp_path / "run"),
            ]
        )
        == 0
    )
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("300/300 steps (100%), 300 steps, ")
    assert "\r" not in "".join(err)


def test_evaluation_counts_the_envs_seconds_above_the_limit():
    import gymnasium as gym

    import envs  # noqa: F401
    from lab.measure.evaluation import run_episode

    class Script:
        """+20 to 60 ft/s, +10 to 65, +5 to 67.5 (0.3 s above 66), hold 4 decisions, -10 to 62.5."""

        def __init__(self):
            self.k = 0

        def predict(self, obs, state=None, episode_start=None, deterministic=True):
            plan = [6] * 6 + [5, 4] + [3] * 4 + [1]
            action = plan[self.k] if self.k < len(plan) else 3
            self.k += 1
            return action, None

    env = gym.make("pharos-accel-v0", config={"max_lap_time_s": 10.0})
    summary = run_episode(Script(), env, seed=0)
    # 65 -> 67.5 crosses 66 at 0.2 s into the step (0.3 s above), four whole steps (2.0 s), then
    # braking 67.5 -> 62.5 spends 0.15 s above: 2.45 s (docs of info["rewards"]["speed_limit"]).
    assert summary.time_above_limit_s == pytest.approx(0.3 + 2.0 + 0.15)
    assert summary.steps == 20 and not summary.lap_completed  # the 10 s lap-time limit
