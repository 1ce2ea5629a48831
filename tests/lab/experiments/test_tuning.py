"""`icarus tune`: a resumable Optuna study whose best.yaml `icarus train` accepts; the objective; bad input."""

import csv
import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from lab.cli import main
from lab.experiments.tuning import PruningCallback, TuneSection, lap_score, load_tune_spec
from lab.measure.evaluation import EpisodeSummary
from lab.run.experiment import load_experiment_config

pytest.importorskip("optuna")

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
tune: {{trials: 2, final_episodes: 1, curve_weight: 0.5}}
"""


def _trials(out: Path) -> list[dict]:
    with (out / "trials.csv").open() as handle:
        return list(csv.DictReader(handle))


def test_tune_writes_a_best_yaml_that_train_accepts_and_a_rerun_adds_trials(tmp_path, capsys):
    path = tmp_path / "tune.yaml"
    path.write_text(TINY)
    out = tmp_path / "study"
    assert main(["tune", str(path), "--out", str(out)]) == 0
    first = _trials(out)
    assert [(row["number"], row["state"]) for row in first] == [("0", "COMPLETE"), ("1", "COMPLETE")]
    summary = json.loads((out / "summary.json").read_text())
    best = min(first, key=lambda row: float(row["value"]))
    assert summary["best_trial"] == int(best["number"])
    # best.yaml is a complete experiment with the best trial's values; icarus train runs it.
    config = load_experiment_config(out / "best.yaml")
    assert config.name == "tiny_tune_tuned"
    assert config.agent_config.alpha == pytest.approx(float(best["params_agent.alpha"]))
    assert config.agent_config.planning_limit == int(best["params_agent.planning_limit"])
    assert config.budget.timesteps == 400
    assert main(["train", str(out / "best.yaml"), "--out", str(tmp_path / "run"), "--no-progress"]) == 0
    assert (out / "optimization_history.png").stat().st_size > 10_000
    # The objective of a trial: half the final laps' score, half the mean in-training evaluation lap.
    ev = np.load(out / "runs" / f"trial_{int(best['number']):04d}" / "seed_1000" / "evaluations.npz")
    assert ev["timesteps"].tolist() == [200, 400]
    # Same command, same --out: the same study, one more trial, the first two as they were.
    assert main(["tune", str(path), "--out", str(out), "--trials", "1"]) == 0
    again = _trials(out)
    assert [row["number"] for row in again] == ["0", "1", "2"]
    assert again[:2] == first
    assert "3 trials" in capsys.readouterr().out


def test_the_objective_is_the_lap_time_unfinished_at_the_limit_plus_penalties():
    def lap(time, collisions=0, above=0.0):
        return EpisodeSummary(110, 0.0, time is not None, time, 3500.0, 60.0, above, 0.0, collisions, 0)

    tune = TuneSection(collision_penalty_s=60, violation_penalty=5)
    assert lap_score([lap(56.0), lap(58.0)], lap_limit=300, tune=tune) == 57.0
    # A crash: the unfinished lap counts at the limit, plus 60 s; 2 s above the limit add 10 s.
    assert lap_score([lap(None, collisions=1), lap(56.0, above=2.0)], lap_limit=300, tune=tune) == (360 + 66) / 2


def test_the_street_objective_adds_the_rule_violation_penalty_per_violation():
    def lap(time, violations):
        return EpisodeSummary(110, 0.0, True, time, 3500.0, 60.0, 0.0, 0.0, 0, 0, violations)

    assert lap_score([lap(100.0, 2)], lap_limit=300, tune=TuneSection()) == 100.0  # off by default
    tune = TuneSection(rule_violation_penalty_s=60)
    assert lap_score([lap(100.0, 2), lap(110.0, 0)], lap_limit=300, tune=tune) == (220 + 110) / 2


def test_the_pruning_callback_reports_each_evaluation_and_stops_a_pruned_trial(tmp_path):
    path = tmp_path / "evaluations.npz"
    np.savez(path, lap_times=np.array([[np.nan], [58.0]]))
    reported = []
    trial = SimpleNamespace(report=lambda value, step: reported.append((value, step)), should_prune=lambda: True)
    callback = PruningCallback(trial, path, 200, offset=400, lap_limit=300.0)
    callback.model = SimpleNamespace(num_timesteps=199)
    assert callback._on_step() is True and reported == []
    callback.model = SimpleNamespace(num_timesteps=200)
    assert callback._on_step() is False and callback.pruned
    assert reported == [(58.0, 600)]  # the last evaluation, at the step offset by the earlier seeds' budgets


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (("agent.alpha:", "agent.alphaa:"), "search.agent.alphaa"),
        (
            ("log: true}", "log: true, choices: [1]}"),
            "search.agent.alpha: give either choices or low/high",
        ),
        (("trials: 2,", "trials: 0,"), "tune.trials"),
        (("budget: {laps: null, timesteps: 400}", "budget: {laps: 3}"), "budget.laps: tuning needs budget.timesteps"),
    ],
)
def test_tune_file_errors_are_one_line_and_make_no_folder(tmp_path, capsys, edit, message):
    path = tmp_path / "tune.yaml"
    path.write_text(TINY.replace(*edit))
    out = tmp_path / "study"
    assert main(["tune", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("icarus: error: ") and err.count("\n") == 1 and message in err
    assert not out.exists()


@pytest.mark.parametrize(
    ("name", "budget"),
    [
        ("tune_icarus_accel.yaml", 20000),
        ("tune_dqn_accel.yaml", 20000),
        ("tune_icarus_multilane_v1.yaml", 10000),
        ("tune_dqn_multilane_v1.yaml", 10000),
        ("tune_dqn_street_v1.yaml", 30000),
    ],
)
def test_shipped_tune_files_and_their_tuned_experiments_are_valid(name, budget):
    spec = load_tune_spec(ROOT / "configs" / name)
    assert spec.budget_steps == budget and spec.tune.trials == 8  # the same protocol for both methods
    tuned = load_experiment_config(ROOT / "configs" / "tuned" / name.removeprefix("tune_"))
    assert tuned.name == f"{spec.study_name}_tuned"
    for key in spec.search:  # every searched key holds the best trial's value
        assert key.split(".")[1] in tuned.agent
