"""`icarus evaluate` on varied traffic: the run's held-out laps by default, the gap to its training laps,
and --traffic-summary."""

import json
from pathlib import Path

import gymnasium as gym

from lab.cli import main
from lab.run import seeding

ROOT = Path(__file__).resolve().parents[3]


def test_evaluate_drives_held_out_laps_reports_the_gap_and_the_traffic(tmp_path, capsys):
    run = tmp_path / "run"
    config = ROOT / "configs/rule_based_accel.yaml"
    args = ["train", str(config), "--out", str(run), "--no-progress", "--seed", "3"]
    assert main([*args, "--set", "env.id=pharos-accel-v1", "--set", "budget.laps=1"]) == 0
    capsys.readouterr()
    assert main(["evaluate", str(run), "--episodes", "12", "--traffic-summary"]) == 0
    out = capsys.readouterr().out
    assert "12 held-out laps of run seed 3 (never trained on)" in out and "gap" in out
    payload = json.loads((run / "evaluation.json").read_text())
    assert payload["held_out"] and payload["lap_seeds"] == seeding.lap_seeds(3, "final_evaluation", 12)
    assert len(payload["training_laps"]["episodes"]) == 12
    gap = payload["generalisation_gap"]
    assert (
        gap["mean_lap_time_s"]
        == payload["summary"]["mean_lap_time_s"] - payload["training_laps"]["summary"]["mean_lap_time_s"]
    )
    env = gym.make("pharos-accel-v1")  # the traffic reported is the traffic of those laps
    counts = [env.reset(seed=s)[1]["traffic"]["count"] for s in payload["lap_seeds"]]
    assert payload["traffic"]["counts"] == counts and 0 < sum(counts) < 12
    assert (run / "evaluation.traffic.png").stat().st_size > 5_000
    assert "zombies a lap" in out


def test_evaluate_on_fixed_traffic_says_so(tmp_path, capsys):
    run = tmp_path / "run"
    assert main(["train", str(ROOT / "configs/rule_based_accel.yaml"), "--out", str(run), "--no-progress"]) == 0
    capsys.readouterr()
    assert main(["evaluate", str(run), "--episodes", "2", "--traffic-summary", "--no-gap", "--seed", "5"]) == 0
    out = capsys.readouterr().out
    assert "traffic: fixed" in out and "held-out laps" not in out
    payload = json.loads((run / "evaluation.json").read_text())
    assert payload["lap_seeds"] == [5, 6] and "training_laps" not in payload
