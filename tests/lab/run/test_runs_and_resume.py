"""Issue 11, "Runs and resume": a finished run stays finished, a resume extends a budget, default
folders carry the seed, default configs are found from any directory, default discretisers."""

import numpy as np
import pytest

from lab.cli import main
from lab.run.trajectory_log import read_trajectory

CONFIG = """\
name: resumable
env: {{id: pharos-accel-v0, config: {{}}}}
agent:
  algorithm: icarus
  alpha: 0.5
  discretizer:
    speed: [0, 10, 20, 30, 40, 50, 58.75, 63.75, 66, 71.25, 80, 100, 121]
budget: {budget}
seed: 3
output: {{checkpoint_interval: 100, plot: false}}
"""


def config_file(tmp_path, budget="{timesteps: 300}"):
    path = tmp_path / "exp.yaml"
    path.write_text(CONFIG.format(budget=budget))
    return path


def snapshot(run):
    return {p.relative_to(run): p.read_bytes() for p in sorted(run.rglob("*")) if p.is_file()}


def test_resume_of_a_finished_run_says_complete_and_changes_nothing(tmp_path, capsys):
    run = tmp_path / "run"
    assert main(["train", str(config_file(tmp_path)), "--out", str(run), "--no-progress"]) == 0
    before = snapshot(run)
    capsys.readouterr()
    assert main(["train", "--resume", str(run), "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert "is complete (300 steps" in out and "nothing changed" in out
    assert snapshot(run) == before  # no rewind, nothing moved to discarded/
    # A smaller budget than the run has is complete too.
    assert main(["train", "--resume", str(run), "--set", "budget.timesteps=200", "--no-progress"]) == 0
    assert snapshot(run) == before


def test_resume_with_a_larger_step_budget_extends_a_finished_run(tmp_path):
    from icarus import Icarus
    from lab.run.experiment import load_experiment_config

    run = tmp_path / "run"
    assert main(["train", str(config_file(tmp_path)), "--out", str(run), "--no-progress"]) == 0
    old_q = Icarus.load(run / "model.npz").q_table.values.copy()
    assert main(["train", "--resume", str(run), "--set", "budget.timesteps=550", "--no-progress"]) == 0
    assert read_trajectory(run)["step"].tolist() == list(range(1, 551))  # one history, continued
    agent = Icarus.load(run / "model.npz")
    assert agent.num_timesteps == 550
    assert not np.array_equal(agent.q_table.values, old_q)  # it learned on from where it stopped
    assert load_experiment_config(run / "config.yaml").budget.timesteps == 550
    assert (run / "checkpoints" / "model_300_steps.npz").exists()
    # The old config is kept aside, not deleted.
    assert "timesteps: 300" in next((run / "discarded").glob("config-*.yaml")).read_text()


def test_resume_with_a_lap_budget_extends_a_lap_run(tmp_path):
    run = tmp_path / "run"
    path = config_file(tmp_path, budget="{laps: 1}")
    assert main(["train", str(path), "--out", str(run), "--no-progress"]) == 0
    assert main(["train", "--resume", str(run), "--set", "budget.laps=2", "--no-progress"]) == 0
    columns = read_trajectory(run)
    assert int((columns["terminated"] + columns["truncated"]).sum()) == 2
    assert columns["step"].tolist() == list(range(1, len(columns["step"]) + 1))


def test_resume_refuses_other_keys_with_the_usual_message(tmp_path, capsys):
    run = tmp_path / "run"
    assert main(["train", str(config_file(tmp_path)), "--out", str(run), "--no-progress"]) == 0
    before = snapshot(run)
    capsys.readouterr()
    assert main(["train", "--resume", str(run), "--set", "agent.alpha=0.3"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("icarus: error: --resume RUN takes no CONFIG, --seed, --out or --set: the run keeps its own")
    assert "agent.alpha" in err and err.count("\n") == 1
    assert snapshot(run) == before


@pytest.mark.parametrize("budget", ["budget.timesteps=0", "budget.laps=-1"])
def test_resume_checks_the_new_budget(tmp_path, capsys, budget):
    run = tmp_path / "run"
    assert main(["train", str(config_file(tmp_path)), "--out", str(run), "--no-progress"]) == 0
    before = snapshot(run)
    assert main(["train", "--resume", str(run), "--set", budget]) == 2
    assert capsys.readouterr().err.count("\n") == 1
    assert snapshot(run) == before


def test_default_run_folders_carry_the_seed_and_are_numbered_when_taken(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    path = config_file(tmp_path, budget="{timesteps: 50}")
    assert main(["train", str(path), "--seed", "7", "--no-progress"]) == 0
    assert main(["train", str(path), "--seed", "7", "--no-progress"]) == 0
    assert (tmp_path / "runs" / "resumable-7" / "model.npz").exists()
    assert (tmp_path / "runs" / "resumable-7_2" / "model.npz").exists()
    assert "seed: 7" in (tmp_path / "runs" / "resumable-7" / "config.yaml").read_text()


def test_reproduce_finds_its_default_config_from_another_directory(tmp_path, monkeypatch, capsys):
    from lab.run.shipped import shipped_config

    monkeypatch.chdir(tmp_path)  # no configs/ here
    assert shipped_config("reproduce.yaml").is_file()
    out = tmp_path / "out"
    assert main(["reproduce", "--runs", "1", "--workers", "1", "--out", str(out)]) == 0, capsys.readouterr().err
    assert (out / "table.md").is_file() and (out / "summary.json").is_file()


def test_a_missing_shipped_config_is_one_line(tmp_path):
    from lab.run.shipped import shipped_config

    with pytest.raises(FileNotFoundError, match="nothing.yaml: not among the package's configs"):
        shipped_config("nothing.yaml")


def _edges(bins, names):
    from icarus.interface import Discretizer

    return Discretizer(names, bins).to_spec()


@pytest.mark.parametrize(
    ("env_id", "shipped"), [("pharos-accel-v0", "accel.yaml"), ("pharos-multilane-v0", "icarus_multilane.yaml")]
)
def test_the_project_envs_default_discretizer_is_the_shipped_configs_bins(env_id, shipped):
    import gymnasium as gym

    import envs  # noqa: F401
    from icarus.interface import default_discretizer_of
    from lab.run.experiment import load_experiment_config
    from lab.run.shipped import shipped_config

    env = gym.make(env_id)
    names = env.unwrapped.percept_names
    config = load_experiment_config(shipped_config(shipped), check_env=False)
    assert _edges(default_discretizer_of(env), names) == _edges(config.agent["discretizer"], names)
    env.close()


def test_default_gap_bins_follow_the_sensor_range():
    from icarus.default_bins import highway_default_bins

    bins = highway_default_bins(["speed", "gap_ahead"], sensor_range_ft=150.0)
    assert bins["gap_ahead"] == [0, 25, 50, 100, 149.9, 151.0]


def test_icarus_without_a_discretizer_trains_on_a_project_env_with_its_default_bins(tmp_path):
    from icarus import Icarus

    path = tmp_path / "bare.yaml"
    path.write_text("name: bare\nagent: {algorithm: icarus}\nbudget: {timesteps: 120}\n")
    run = tmp_path / "run"
    assert main(["train", str(path), "--out", str(run), "--no-progress"]) == 0
    agent = Icarus.load(run / "model.npz")
    assert agent.discretizer.to_spec() == _edges(
        {"speed": {"low": -1.25, "high": 121.25, "bins": 49}, "gap_ahead": [0, 25, 50, 100, 200, 350, 499.9, 501]},
        ("speed", "gap_ahead"),
    )
    assert (agent.q_table.n_states, agent.q_table.n_actions) == (49 * 7, 7)


BOX_ENV_WITHOUT_BINS = "name: cartpole\nenv: {id: CartPole-v1}\nagent: {algorithm: icarus}\nbudget: {timesteps: 50}\n"


def test_icarus_on_a_box_env_without_a_default_discretizer_is_a_config_error_and_no_run_folder(tmp_path, capsys):
    path = tmp_path / "cartpole.yaml"
    path.write_text(BOX_ENV_WITHOUT_BINS)
    run = tmp_path / "run"
    assert main(["train", str(path), "--out", str(run), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"icarus: error: {path}: agent.discretizer: a Box observation needs a discretizer")
    assert err.count("\n") == 1
    assert not run.exists()


def test_resume_of_a_half_made_run_folder_is_one_line(tmp_path, capsys):
    run = tmp_path / "run"  # as main's train left it: the config written, then a traceback
    run.mkdir()
    (run / "config.yaml").write_text(BOX_ENV_WITHOUT_BINS)
    assert main(["train", "--resume", str(run), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "agent.discretizer: a Box observation needs a discretizer" in err and err.count("\n") == 1


def test_resume_with_a_larger_budget_extends_a_killed_run(tmp_path):
    from icarus import Icarus

    run = tmp_path / "run"
    assert main(["train", str(config_file(tmp_path)), "--out", str(run), "--no-progress"]) == 0
    # As a kill after the 200-step checkpoint leaves it: no final model, no later checkpoint.
    (run / "model.npz").unlink()
    (run / "checkpoints" / "model_300_steps.npz").unlink()
    assert main(["train", "--resume", str(run), "--set", "budget.timesteps=450", "--no-progress"]) == 0
    assert read_trajectory(run)["step"].tolist() == list(range(1, 451))
    assert Icarus.load(run / "model.npz").num_timesteps == 450
    assert (run / "discarded" / "trajectory-after-step-200.csv").exists()  # the cut rows, kept
