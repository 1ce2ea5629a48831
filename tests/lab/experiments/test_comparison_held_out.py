"""`icarus compare` on varied traffic: held-out laps, per-lap good driving, the generalisation gap."""

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from lab.cli import main
from lab.measure.evaluation import generalisation_gap, good_laps
from lab.run import seeding

ROOT = Path(__file__).resolve().parents[3]

TINY_V1 = f"""\
name: tiny_v1
env: {{id: pharos-accel-v1, config: {{}}}}
budget_timesteps: 300
seeds: 2
evaluation_interval: 150
evaluation_episodes: 3
final_episodes: 20
workers: 1
methods:
  slow:
    experiment: {ROOT / "configs/rule_based_accel.yaml"}
    set: [agent.desired_speed_ftps=50]
  rule_based:
    experiment: {ROOT / "configs/rule_based_accel.yaml"}
"""


def test_v1_compare_reports_held_out_laps_per_lap_good_driving_and_the_gap(tmp_path):
    path = tmp_path / "tiny.yaml"
    path.write_text(TINY_V1)
    out = tmp_path / "out"
    assert main(["compare", str(path), "--out", str(out)]) == 0
    table = (out / "table.md").read_text()
    assert "Final figures on 20 held-out laps per run" in table and "fixed traffic" not in table
    assert "Generalisation gap" in table and "Held-out traffic (40 laps" in table
    sweep = json.loads((out / "sweep.json").read_text())
    for r in sweep:
        assert r["final_seeds"] == seeding.lap_seeds(r["seed"], "final_evaluation", 20)
        assert len(r["final_laps"]) == len(r["training_laps"]) == len(r["final_traffic"]) == 20
        counts = [t["count"] for t in r["final_traffic"]]
        assert 0 < sum(counts) < 20  # a leader in some of the held-out laps, not all
    # the same seed drives the same held-out laps for every method
    by = {(r["group"], r["seed"]): r for r in sweep}
    assert by[("slow", 0)]["final_traffic"] == by[("rule_based", 0)]["final_traffic"]
    assert by[("slow", 0)]["final_traffic"] != by[("slow", 1)]["final_traffic"]
    summary = json.loads((out / "summary.json").read_text())
    methods = summary["methods"]
    # the reference is good on its own laps; a driver aiming for 50 ft/s is >5% slower where the road is free
    assert methods["rule_based"]["held_out_good_share"]["mean"] == 1.0
    assert methods["slow"]["held_out_good_share"]["mean"] < 0.8
    assert methods["rule_based"]["reached_good"] == 2 and methods["slow"]["reached_good"] == 0
    # rule-based drivers do not learn: training laps are laps like any other, so the gap is small
    assert abs(methods["rule_based"]["gap_mean_lap_time_s"]["mean"]) < 3.0
    rows = list(csv.DictReader((out / "comparison.csv").open()))
    assert {"held_out_good_share", "gap_mean_lap_time_s", "training_lap_time_s", "lap_time_se_s"} <= set(rows[0])
    with np.load(out / "runs/slow/seed_0/evaluations.npz") as ev:
        assert ev["seeds"].tolist() == [seeding.lap_seeds(0, "evaluation", 3)] * 2  # recorded, every round
    assert (out / "traffic.png").stat().st_size > 5_000


def test_v1_compare_needs_20_held_out_laps(tmp_path, capsys):
    path = tmp_path / "tiny.yaml"
    path.write_text(TINY_V1.replace("final_episodes: 20", "final_episodes: 3"))
    assert main(["compare", str(path)]) == 2
    err = capsys.readouterr().err
    assert "final_episodes must be at least 20 on pharos-accel-v1" in err and "Traceback" not in err


def test_good_laps_are_judged_per_lap_and_a_collision_is_never_good():
    ref = [{"lap_time_s": 60.0}, {"lap_time_s": 80.0}, {"lap_time_s": None}, {"lap_time_s": 60.0}]
    laps = [
        {"lap_time_s": 62.9, "collisions": 0},  # within 5% of 60
        {"lap_time_s": 85.0, "collisions": 0},  # 6.25% slower than 80 on that lap: not good
        {"lap_time_s": 50.0, "collisions": 0},  # the reference did not finish: no verdict
        {"lap_time_s": 55.0, "collisions": 1},  # a collision is never good
    ]
    assert good_laps(laps, ref, 0.05) == [True, False, None, False]
    with pytest.raises(ValueError, match="not the same laps"):
        good_laps(laps, ref[:2], 0.05)


def test_gap_is_held_out_minus_training():
    held = {"mean_lap_time_s": 70.0, "mean_speed_ftps": 50.0, "collisions_per_lap": 0.1, "filtered_per_lap": 2.0}
    train = {"mean_lap_time_s": 65.0, "mean_speed_ftps": 54.0, "collisions_per_lap": 0.0, "filtered_per_lap": 1.0}
    gap = generalisation_gap({**held, "laps_completed_share": 0.9}, {**train, "laps_completed_share": None})
    assert gap == {
        "mean_lap_time_s": 5.0,
        "mean_speed_ftps": -4.0,
        "collisions_per_lap": pytest.approx(0.1),
        "filtered_per_lap": 1.0,
        "laps_completed_share": None,
    }
