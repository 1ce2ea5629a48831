"""`icarus compare` refuses what would mix or lose work, before training anything: two methods sharing
a run folder, an --out that is a training run, a folder of committed results without its runs; it
warns on a partial sweep.json; and the committed results still re-analyse to their tables."""

from __future__ import annotations

import csv
import json
import shutil
from pathlib import Path

import pytest

from lab.cli import main
from lab.experiments.comparison import load_compare_config, markdown_table, steps_ratios
from lab.run.sweep import read_results

ROOT = Path(__file__).resolve().parents[3]
TINY = f"""\
name: tiny_guards
env: {{id: pharos-accel-v0, config: {{}}}}
budget_timesteps: 200
seeds: 1
evaluation_interval: 100
final_episodes: 1
methods:
  Icarus:
    experiment: {ROOT / "configs/accel.yaml"}
  icarus:
    experiment: {ROOT / "configs/accel.yaml"}
  rule_based:
    experiment: {ROOT / "configs/rule_based_accel.yaml"}
"""
#: committed comparison -> its config
COMMITTED = {
    "compare_accel": "configs/compare_accel.yaml",
    "compare_accel_v1": "configs/compare_accel_v1.yaml",
    "compare_accel_v1_learners": "configs/compare_accel_v1_learners.yaml",
    "compare_accel_tuned": "configs/tuned/compare_accel_tuned.yaml",
    "compare_multilane": "configs/compare_multilane.yaml",
    "compare_multilane_v1": "configs/compare_multilane_v1.yaml",
    "compare_multilane_v1_learners": "configs/compare_multilane_v1_learners.yaml",
    "compare_street": "configs/compare_street.yaml",
    "compare_street_v1": "configs/compare_street_v1.yaml",
    "compare_street_v1_intersection_no_traffic": "configs/compare_street_v1_intersection_no_traffic.yaml",
    "compare_street_v1_closely_spaced": "configs/compare_street_v1_closely_spaced.yaml",
    "street_stack_ablation": "configs/compare_street_stack_ablation.yaml",
    "learners_pilot/street_stack_pessimism": "configs/learners_pilot/compare_street_stack_pessimism.yaml",
    "active_perception": "configs/compare_active_perception.yaml",
    "active_perception_street": "configs/compare_active_perception_street.yaml",
}


def _one_line(capsys) -> str:
    err = capsys.readouterr().err
    line = err.splitlines()[-1]
    assert line.startswith("icarus: error: ") and "Traceback" not in err, err
    return line.removeprefix("icarus: error: ")


def test_two_methods_that_share_a_run_folder_are_refused_before_training(tmp_path, capsys):
    path = tmp_path / "compare.yaml"
    path.write_text(TINY)
    assert main(["compare", str(path), "--out", str(tmp_path / "out")]) == 2
    assert _one_line(capsys) == "'Icarus' and 'icarus' would share the run folder runs/icarus: rename one of them"
    assert not (tmp_path / "out").exists()


def test_an_out_that_is_a_training_run_folder_is_refused(tmp_path, capsys):
    path = tmp_path / "compare.yaml"
    path.write_text(TINY.replace("  Icarus:\n", "  icarus_2:\n"))
    run = tmp_path / "run"
    run.mkdir()
    (run / "config.yaml").write_text("name: x\n")
    assert main(["compare", str(path), "--out", str(run)]) == 2
    assert _one_line(capsys) == f"--out {run} is a training run folder (it has config.yaml): choose another folder"
    assert sorted(p.name for p in run.iterdir()) == ["config.yaml"]


def test_committed_results_without_their_runs_are_not_overwritten(tmp_path, capsys):
    out = tmp_path / "compare_accel"
    shutil.copytree(ROOT / "results" / "compare_accel", out)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    assert main(["compare", str(ROOT / "configs/compare_accel.yaml"), "--out", str(out)]) == 2
    assert _one_line(capsys) == (
        f"{out} holds the results of a comparison whose run folders are not there (runs/icarus/seed_0 is missing; "
        "committed results keep no run folders): it cannot be resumed; choose another --out"
    )
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before


def test_the_default_out_is_under_runs_not_results(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    path = tmp_path / "compare.yaml"
    path.write_text(TINY.replace("  Icarus:\n", "  icarus_2:\n").replace("name: tiny_guards", "name: compare_accel"))
    (tmp_path / "results" / "compare_accel").mkdir(parents=True)
    assert main(["compare", str(path)]) == 0
    assert (tmp_path / "runs" / "compare_accel" / "table.md").exists()
    assert not any((tmp_path / "results" / "compare_accel").iterdir())
    out = capsys.readouterr().out
    assert f"full table in {Path('runs') / 'compare_accel' / 'table.md'}" in out
    assert out.startswith("compare_accel: pharos-accel-v0, 200 steps per run, 1 seed; good driving")  # not "1 seeds"
    assert "200 real steps per run, 1 seed. " in (tmp_path / "runs" / "compare_accel" / "table.md").read_text()
    # a partial sweep.json re-analyses with a warning: the table covers fewer runs than the config asks
    sweep = tmp_path / "runs" / "compare_accel" / "sweep.json"
    sweep.write_text(json.dumps(json.loads(sweep.read_text())[1:]))
    assert main(["compare", str(path), "--reanalyse", "runs/compare_accel", "--out", str(tmp_path / "again")]) == 0
    err = capsys.readouterr().err
    assert (
        f"warning: {Path('runs/compare_accel/sweep.json')} holds 2 of the 3 runs the config asks for (an interrupted "
        "sweep?): the table covers those only" in err
    )


@pytest.mark.parametrize("folder", sorted(COMMITTED))
def test_committed_comparisons_read_back_and_give_their_tables_and_ratios(folder):
    """results/ commits sweep.json, summary.json and comparison.csv, not the run folders: their
    run_dir strings ("results/<folder>/runs/..." or absolute) are read as run folders of the sweep folder
    itself, the table regenerates from summary.json, and the config's explicit ratio pairs give the
    committed ratios from comparison.csv (summaries written before the ``ratios:`` key name them
    ``dqn_to_icarus_steps_ratio``)."""
    source = ROOT / "results" / folder
    results = read_results(source)
    assert all(Path(r.run_dir).parent.parent.parent == source for r in results)
    assert {Path(r.run_dir).parts[-3] for r in results} == {"runs"}
    summary = json.loads((source / "summary.json").read_text())
    assert markdown_table(summary) == (source / "table.md").read_text()
    config, _ = load_compare_config(ROOT / COMMITTED[folder])
    with (source / "comparison.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    steps = {
        m: [float(r["steps_to_good"]) if r["steps_to_good"] else None for r in rows if r["method"] == m]
        for m in config.methods
    }
    committed = summary.get("steps_to_good_ratios", summary.get("dqn_to_icarus_steps_ratio"))  # new key, or the old
    assert steps_ratios(steps, config.ratios, summary["budget_timesteps"]) == committed


def test_a_ratio_pair_names_two_methods_of_the_file(tmp_path, capsys):
    path = tmp_path / "compare.yaml"
    text = TINY.replace("  Icarus:\n", "  icarus_2:\n")
    path.write_text(text.replace("methods:\n", "ratios: [[icarus, dqn]]\nmethods:\n"))
    assert main(["compare", str(path), "--out", str(tmp_path / "out")]) == 2
    assert "ratios: 'dqn' is not one of the methods: icarus_2, icarus, rule_based" in _one_line(capsys)
    path.write_text(text.replace("methods:\n", "ratios: [[icarus, icarus]]\nmethods:\n"))
    assert main(["compare", str(path), "--out", str(tmp_path / "out")]) == 2
    assert "ratios: a pair names two different methods, got [icarus, icarus]" in _one_line(capsys)
