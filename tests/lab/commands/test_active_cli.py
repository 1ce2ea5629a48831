"""configs/active_perception.yaml trains from the CLI, saves, resumes and evaluates."""

from pathlib import Path

import numpy as np

from icarus.active_agent import ActiveIcarus
from lab.cli import main

CONFIG = Path(__file__).resolve().parents[3] / "configs" / "active_perception.yaml"


def test_the_shipped_config_trains_at_a_tiny_budget_and_evaluates(tmp_path, capsys):
    run = tmp_path / "run"
    args = ["train", str(CONFIG), "--out", str(run), "--no-progress", "--set", "budget.timesteps=400"]
    assert main([*args, "--set", "evaluation.interval=200"]) == 0
    agent = ActiveIcarus.load(run / "model.npz")
    assert agent.num_timesteps == 400 and agent.aliasing == "suppress"
    assert agent.perceptual_actions == (21, 22, 23, 24, 25)
    assert np.any(agent.q_table.to_array()[:, 21:] != 0)  # it learned values of looking
    assert main(["evaluate", str(run), "--episodes", "1"]) == 0


def test_a_bad_aliasing_value_is_a_one_line_error(tmp_path, capsys):
    assert main(["train", str(CONFIG), "--out", str(tmp_path / "r"), "--set", "agent.aliasing=lion"]) == 2
    err = capsys.readouterr().err.strip()
    assert "agent.aliasing" in err and "lion" in err and "\n" not in err
