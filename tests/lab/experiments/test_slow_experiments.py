"""The README's experiment claims, re-run in full. Minutes each: `python -m pytest -m slow`."""

import json
from pathlib import Path

import pytest

from lab.cli import main

pytestmark = pytest.mark.slow


def test_bias_reduction_at_100_runs_excludes_zero(tmp_path):
    assert main(["reproduce", "--runs", "100", "--out", str(tmp_path), "--set", "plots_per_condition=0"]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    reduction = summary["reductions"]["with bias"]
    assert reduction["reduction"] > 0 and reduction["ci95"][0] > 0
    committed = json.loads((Path(__file__).resolve().parents[3] / "results/reproduce/100/summary.json").read_text())
    assert reduction == committed["reductions"]["with bias"]  # same seeds, same code: the same numbers


def test_icarus_needs_fewer_steps_than_dqn_to_drive_well(tmp_path):
    config = Path(__file__).resolve().parents[3] / "configs/compare_accel.yaml"
    assert main(["compare", str(config), "--seeds", "3", "--out", str(tmp_path)]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    icarus, dqn = summary["methods"]["icarus"], summary["methods"]["dqn"]
    assert icarus["reached_good"] == 3
    assert dqn["steps_to_good"] is None or dqn["steps_to_good"]["mean"] > 2 * icarus["steps_to_good"]["mean"]
