"""PPO (SB3's, second family of the comparison) through the ordinary machinery: run folder, evaluate, seeding."""

from __future__ import annotations

import json

import yaml

from baselines.ppo_config import PpoConfig
from lab.cli import main
from lab.run.trajectory_log import read_trajectory

SMALL = {"algorithm": "ppo", "n_steps": 64, "batch_size": 32, "n_epochs": 2, "policy_kwargs": {"net_arch": [16]}}


def write_config(tmp_path, agent=None, budget=None):
    data = {
        "name": "ppo_t",
        "env": {"id": "pharos-accel-v0"},
        "agent": agent or SMALL,
        "budget": budget or {"timesteps": 256},
        "seed": 3,
        "evaluation": {"interval": 128, "episodes": 1},
        "output": {"checkpoint_interval": 128, "plot": False},
    }
    path = tmp_path / "ppo.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_ppo_trains_into_a_run_folder_reproducibly_and_evaluates(tmp_path):
    config = write_config(tmp_path)
    runs = [tmp_path / "a", tmp_path / "b"]
    for run in runs:
        assert main(["train", str(config), "--out", str(run), "--no-progress"]) == 0
    first, second = (read_trajectory(run) for run in runs)
    assert first["step"].tolist() == list(range(1, 257))  # 256 = 4 whole rollouts of 64
    # Same seed, same actions: SB3 seeds torch, the env and the action space from the run's seed.
    assert first["action"].tolist() == second["action"].tolist()
    assert sorted(p.name for p in (runs[0] / "checkpoints").iterdir()) == ["model_128_steps.zip", "model_256_steps.zip"]
    out = tmp_path / "eval.json"
    assert main(["evaluate", str(runs[0]), "--episodes", "1", "--out", str(out)]) == 0
    assert json.loads(out.read_text())["episodes"][0]["steps"] > 0


def test_ppo_config_errors_name_the_key(tmp_path, capsys):
    assert PpoConfig().sb3_kwargs()["n_steps"] == 128
    for agent, message in (
        ({**SMALL, "n_step": 64}, "agent.n_step is an unknown key; did you mean 'n_steps'?"),
        ({**SMALL, "batch_size": 128}, "batch_size (128) is larger than a rollout (n_steps 64)"),
        ({**SMALL, "gamma": 1.5}, "agent.gamma must be in [0, 1]"),
    ):
        assert main(["train", str(write_config(tmp_path, agent)), "--out", str(tmp_path / "x")]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and message in err, err
    assert not (tmp_path / "x").exists()
