"""`icarus compare` on a tiny budget: every method on the same env, seeds and budget."""

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from lab.cli import main
from lab.experiments.comparison import load_compare_config, steps_ratios

ROOT = Path(__file__).resolve().parents[3]

TINY = f"""\
name: tiny_compare
env: {{id: pharos-accel-v0, config: {{}}}}
budget_timesteps: 400
seeds: 2
evaluation_interval: 200
final_episodes: 1
workers: 2
methods:
  icarus:
    experiment: {ROOT / "configs/accel.yaml"}
  dqn:
    experiment: {ROOT / "configs/dqn_accel.yaml"}
    set: [agent.learning_starts=50, "agent.policy_kwargs.net_arch=[16]"]
  rule_based:
    experiment: {ROOT / "configs/rule_based_accel.yaml"}
"""


def test_tiny_compare_writes_table_csv_and_plot_with_a_row_per_method(tmp_path, capsys):
    path = tmp_path / "compare.yaml"
    path.write_text(TINY)
    out = tmp_path / "out"
    assert main(["compare", str(path), "--out", str(out)]) == 0
    table = (out / "table.md").read_text()
    for method in ("icarus", "dqn", "rule_based"):
        assert f"| {method} | " in table
    with (out / "comparison.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    assert sorted((r["method"], r["seed"]) for r in rows) == [
        ("dqn", "0"),
        ("dqn", "1"),
        ("icarus", "0"),
        ("icarus", "1"),
        ("rule_based", "0"),
        ("rule_based", "1"),
    ]
    summary = json.loads((out / "summary.json").read_text())
    # The reference drives the same lap every time: 56 s (docs/baselines.md), so it is "good" at once.
    assert summary["reference_lap_time_s"] == pytest.approx(56.0)
    assert summary["methods"]["rule_based"]["reached_good"] == 2
    assert summary["methods"]["rule_based"]["steps_to_good"]["mean"] == 200.0
    # Every run trained the same budget with evaluations at the same steps.
    for row in rows:
        with np.load(Path(out / "runs" / row["method"] / f"seed_{row['seed']}" / "evaluations.npz")) as ev:
            assert ev["timesteps"].tolist() == [200, 400]
    assert (out / "learning_curves.png").stat().st_size > 10_000
    captured = capsys.readouterr()
    # The terminal gets a short summary (a line per method); the full table is in table.md.
    lines = captured.out.splitlines()
    assert lines[0] == (
        "tiny_compare: pharos-accel-v0, 400 steps per run, 2 seeds; good driving within 5% of "
        "rule_based's lap time (56.00 s)"
    )
    assert lines[3].startswith("  rule_based  good 2/2, steps to good 200 [") and len(lines) == 5
    assert lines[-1].startswith(f"full table in {out / 'table.md'}") and "| method |" not in captured.out
    assert max(len(line) for line in lines[:-1]) < 120
    assert (
        "warning: 2 runs per method at the fewest: the 95% bootstrap intervals from fewer than 3 seeds are not "
        "meaningful (use --seeds 3 or more for the table)"
    ) in captured.err


def test_compare_imposes_one_env_budget_and_schedule_on_every_method(tmp_path):
    path = tmp_path / "compare.yaml"
    path.write_text(TINY.replace("config: {}}", "config: {speed_limit_ftps: 60}}"))
    _config, methods = load_compare_config(path)
    for data in methods.values():
        assert data["env"] == {"id": "pharos-accel-v0", "config": {"speed_limit_ftps": 60}, "kwargs": {}}
        assert data["budget"] == {"timesteps": 400}
        assert data["evaluation"] == {"interval": 200, "episodes": 1}


def test_compare_config_errors(tmp_path, capsys):
    path = tmp_path / "compare.yaml"
    path.write_text(TINY + "reference: expert\n")
    assert main(["compare", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"icarus: error: {path}: ") and "reference 'expert' is not one of the methods" in err
    path.write_text(TINY.replace("agent.learning_starts=50", "agent.learning_stars=50"))
    assert main(["compare", str(path)]) == 2
    assert "agent.learning_stars is an unknown key; did you mean 'learning_starts'?" in capsys.readouterr().err


def test_ratio_of_dqn_to_icarus_steps():
    steps = {"icarus": [1000.0, 3000.0], "dqn": [15000.0, 25000.0], "icarus_bias": [None, None]}
    ratios = steps_ratios(steps, [("dqn", "icarus"), ("dqn", "icarus_bias")], 30000)
    assert ratios["dqn/icarus"] == {"ratio": 10.0}  # 20,000 / 2,000
    assert (
        ratios["dqn/icarus_bias"]["ratio"] is None and "icarus_bias never reached" in ratios["dqn/icarus_bias"]["note"]
    )


PAIR = [("dqn", "icarus")]


def test_ratio_counts_runs_that_never_reached_at_the_budget():
    # one DQN run of two reached (18,000); the other counts at 20,000: (18,000 + 20,000) / 2 / 2,000
    ratios = steps_ratios({"dqn": [18000.0, None], "icarus": [1000.0, 3000.0]}, PAIR, 20000)
    assert ratios["dqn/icarus"]["ratio"] == 9.5 and ratios["dqn/icarus"]["bound"] == "at least"
    assert ratios["dqn/icarus"]["note"] == (
        "runs that never reached good driving count at the 20,000-step budget: dqn 1 of 2"
    )
    both = steps_ratios({"dqn": [18000.0, None], "icarus": [None, 4000.0]}, PAIR, 20000)["dqn/icarus"]
    assert both["ratio"] == 19000 / 12000 and both["bound"] == "neither"
    assert both["note"].endswith("dqn 1 of 2, icarus 1 of 2")
    only_icarus = steps_ratios({"dqn": [8000.0, 6000.0], "icarus": [None, 2000.0]}, PAIR, 20000)["dqn/icarus"]
    assert only_icarus["bound"] == "at most" and only_icarus["ratio"] == 7000 / 11000


@pytest.mark.parametrize("name", ["compare_accel.yaml", "compare_multilane.yaml"])
def test_shipped_compare_files_load(name):
    config, methods = load_compare_config(ROOT / "configs" / name)
    assert config.reference in methods


def test_reanalyse_reproduces_the_table_without_training(tmp_path, capsys):
    path = tmp_path / "compare.yaml"
    lines = TINY.splitlines(keepends=True)
    start = lines.index("  dqn:\n")
    path.write_text("".join(lines[:start] + lines[start + 3 :]))  # Icarus and the reference only: quick
    out, again = tmp_path / "out", tmp_path / "again"
    assert main(["compare", str(path), "--out", str(out)]) == 0
    assert main(["compare", str(path), "--reanalyse", str(out), "--out", str(again)]) == 0
    assert (again / "table.md").read_text() == (out / "table.md").read_text()
    assert not (again / "runs").exists()
    summary = json.loads((again / "summary.json").read_text())
    assert summary["methods"]["rule_based"]["late_good_share"]["mean"] == 1.0
    # without its run folders (results/ commits none), a re-analysis is one line naming the first missing run
    import shutil

    shutil.rmtree(out / "runs")
    capsys.readouterr()
    assert main(["compare", str(path), "--reanalyse", str(out), "--out", str(tmp_path / "third")]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"icarus: error: cannot re-analyse {out}: ") and "have no evaluations.npz" in err
    assert err.count("\n") == 1
