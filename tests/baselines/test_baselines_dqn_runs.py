"""DQN runs through the ordinary machinery: full run folder, icarus evaluate, resume, seeding."""

from __future__ import annotations

import csv
import json

import gymnasium as gym
import numpy as np
import pytest
import torch as th

import envs  # noqa: F401
from lab.cli import main
from lab.run.run_folder import RunFolder as rf
from lab.run.trajectory_log import read_trajectory

SMALL = {
    "algorithm": "dqn",
    "learning_starts": 100,
    "buffer_size": 1000,
    "target_update_interval": 50,
    "policy_kwargs": {"net_arch": [32, 32]},
}


def write_config(tmp_path, budget=300, checkpoint=100, evaluation=150, plot=False, agent=None):
    import yaml

    data = {
        "name": "dqn_t",
        "env": {"id": "pharos-accel-v0"},
        "agent": agent or SMALL,
        "budget": {"timesteps": budget},
        "seed": 5,
        "evaluation": {"interval": evaluation, "episodes": 1},
        "output": {"checkpoint_interval": checkpoint, "plot": plot},
    }
    path = tmp_path / "dqn.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_a_short_dqn_run_writes_the_full_run_folder(tmp_path):
    run = tmp_path / "run"
    assert main(["train", str(write_config(tmp_path, plot=True)), "--out", str(run), "--no-progress"]) == 0
    for name in (rf.CONFIG, rf.MONITOR, "trajectory.csv", rf.EVALUATIONS, "model.zip", rf.PLOT):
        assert (run / name).is_file(), name
    assert sorted(p.name for p in (run / rf.CHECKPOINTS).iterdir()) == [
        "model_100_steps.zip",
        "model_200_steps.zip",
        "model_300_steps.zip",
    ]
    trajectory = read_trajectory(run)
    assert trajectory["step"].tolist() == list(range(1, 301))
    laps_ended = int(np.sum(trajectory["terminated"] + trajectory["truncated"]))
    with open(run / rf.MONITOR) as handle:
        monitor = list(csv.DictReader(handle.readlines()[1:]))
    assert len(monitor) == laps_ended >= 1
    assert sum(int(row["l"]) for row in monitor) == int(
        trajectory["step"][trajectory["truncated"] + trajectory["terminated"] > 0][-1]
    )
    with np.load(run / rf.EVALUATIONS) as evaluations:
        assert evaluations["timesteps"].tolist() == [150, 300]
        assert evaluations["results"].shape == (2, 1)


def test_icarus_evaluate_on_a_dqn_run_drives_the_saved_model(tmp_path, capsys):
    from baselines.dqn import load
    from lab.measure.evaluation import run_episode

    run = tmp_path / "run"
    main(["train", str(write_config(tmp_path, checkpoint=0, evaluation=0)), "--out", str(run), "--no-progress"])
    capsys.readouterr()
    assert main(["evaluate", str(run), "--episodes", "2", "--seed", "7"]) == 0
    payload = json.loads((run / "evaluation.json").read_text())
    assert payload["model"] == str(run / "model.zip") and payload["summary"]["episodes"] == 2
    env = gym.make("pharos-accel-v0")
    expected = run_episode(load(run / "model.zip", env), env, seed=8)
    assert payload["episodes"][1] == expected.to_dict()


def test_resume_on_a_dqn_run_continues_the_step_count_from_the_newest_checkpoint(tmp_path):
    from baselines.dqn import load

    run = tmp_path / "run"
    config = write_config(tmp_path, budget=400, checkpoint=200, evaluation=0)
    assert main(["train", str(config), "--out", str(run), "--no-progress"]) == 0
    # As if killed after the checkpoint at 200: drop the newer checkpoint and the final model.
    (run / rf.CHECKPOINTS / "model_400_steps.zip").unlink()
    (run / "model.zip").unlink()
    assert load(run / rf.CHECKPOINTS / "model_200_steps.zip").num_timesteps == 200
    assert main(["train", "--resume", str(run), "--no-progress"]) == 0
    assert load(run / "model.zip").num_timesteps == 400
    steps = read_trajectory(run)["step"].tolist()
    assert steps == list(range(1, 401))  # rows 201..400 of the first attempt moved aside, then redone
    discarded = read_trajectory(run / rf.DISCARDED / "trajectory-after-step-200.csv")["step"]
    assert discarded.tolist() == list(range(201, 401))


def _train(seed: int):
    from baselines.dqn import build
    from baselines.dqn_config import DqnConfig

    env = gym.make("pharos-accel-v0")
    model = build(DqnConfig(learning_starts=100, buffer_size=1000, policy_kwargs={"net_arch": [16]}), env, seed)
    model.learn(300)
    observations = np.array([[0, 500], [30, 500], [64, 500], [50, 100], [10, 20]], dtype=np.float32)
    with th.no_grad():
        q = model.q_net(th.as_tensor(observations)).numpy()
    return q, model.predict(observations, deterministic=True)[0]


def test_dqn_seeded_twice_gives_identical_q_values_and_actions_and_another_seed_does_not():
    q1, a1 = _train(3)
    q2, a2 = _train(3)
    assert np.array_equal(q1, q2) and np.array_equal(a1, a2)
    q3, _ = _train(4)
    assert not np.allclose(q1, q3)


def test_loading_something_that_is_not_a_dqn_model_is_a_user_error(tmp_path):
    from baselines.dqn import load
    from icarus_common.errors import UserError

    path = tmp_path / "model.zip"
    path.write_text("not a zip")
    with pytest.raises(UserError, match="cannot load as a DQN model"):
        load(path, gym.make("pharos-accel-v0"))
