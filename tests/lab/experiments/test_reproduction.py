"""`icarus reproduce` end to end on a tiny budget, and the summary's treatment of unsettled runs."""

import csv
import json
from pathlib import Path

import pytest

from icarus_common.errors import ConfigError
from lab.cli import main
from lab.experiments.reproduction import ReproduceConfig, markdown_table, summarise

ROOT = Path(__file__).resolve().parents[3]


class _Nan:
    def __eq__(self, other):
        return isinstance(other, float) and other != other


ANY_NAN = _Nan()


def test_tiny_reproduction_writes_table_csv_and_figures(tmp_path, capsys):
    config = tmp_path / "reproduce.yaml"
    config.write_text(
        f"experiment: {ROOT / 'configs' / 'accel.yaml'}\n"
        "runs: 2\nworkers: 2\nplots_per_condition: 2\noverrides: [budget.laps=3]\n"
    )
    out = tmp_path / "out"
    assert main(["reproduce", "--config", str(config), "--out", str(out)]) == 0
    captured = capsys.readouterr()
    printed = captured.out
    assert (
        "warning: 2 run(s) per condition: the 95% bootstrap intervals from fewer than 3 runs are not meaningful"
    ) in captured.err
    assert "| without bias | " in printed and "| with bias vs without bias | " in printed
    assert f"full table in {out / 'table.md'}" in printed  # the terminal gets the settling and reduction tables
    table = (out / "table.md").read_text()
    assert "| mean acceleration 0 → 60 ft/s, after the first reset (ft/s²) | " in table
    assert "| runs exceeding the limit by > 20 ft/s after settling | " in table
    assert "section 3 measure" not in printed
    summary = json.loads((out / "summary.json").read_text())
    assert summary["runs_per_condition"] == 2 and summary["target_speed_ftps"] == 65.0
    rows = (out / "settling.csv").read_text().splitlines()
    assert len(rows) == 1 + 4 and rows[0].startswith("condition,seed,settled,settling_distance_ft")
    assert "climb_first_reset_ftps2" in rows[0] and "exceeded_after" in rows[0]
    # Every climb from rest that reaches 60 ft/s does so at between 0 and 20 ft/s^2 (the largest
    # command); a lap that never gets there (common on a first lap without bias) has no value.
    table = list(csv.DictReader((out / "settling.csv").open()))
    climbs = [float(r[c]) for r in table for c in ("climb_first_lap_ftps2", "climb_first_reset_ftps2") if r[c]]
    assert climbs and all(0 < a <= 20 for a in climbs)
    assert summary["conditions"]["with bias"]["claims"]["climb_first_reset_ftps2"]["runs"] == sum(
        1 for r in table if r["condition"] == "with bias" and r["climb_first_reset_ftps2"]
    )
    assert summary["decision_interval_s"] == 0.5
    # Same seeds in both conditions; every run drove its 3 laps.
    for _condition, folder in (("without bias", "without_bias"), ("with bias", "with_bias")):
        for seed in (0, 1):
            trajectory = (out / "runs" / folder / f"seed_{seed}" / "trajectory.csv").read_text().splitlines()
            assert int(trajectory[-1].split(",")[1]) == 2  # lap index of the last step: 3 laps
    assert (out / "figure4_without_bias.png").stat().st_size > 10_000
    assert (out / "figure5_with_bias.png").stat().st_size > 10_000
    # A second reproduction into the same folder resumes it: every run is there, nothing is trained,
    # the table is the same; re-analysis works from it.
    table = (out / "table.md").read_text()
    capsys.readouterr()
    assert main(["reproduce", "--config", str(config), "--out", str(out)]) == 0
    assert "resuming the reproduction in" in capsys.readouterr().err
    assert (out / "table.md").read_text() == table
    again = tmp_path / "again"
    assert (
        main(
            [
                "reproduce",
                "--config",
                str(config),
                "--reanalyse",
                str(out),
                "--out",
                str(again),
                "--set",
                "settling.band_ftps=10",
            ]
        )
        == 0
    )
    assert json.loads((again / "summary.json").read_text())["criterion"]["band_ftps"] == 10.0
    # The sensitivity table re-measures the same runs: its lenient row at 2 runs is the lenient
    # reproduction of those runs, its default row the default one.
    from lab.experiments.reproduction import SENSITIVITY_GRID, load_reproduce_config, sensitivity

    loaded, base = load_reproduce_config(config)
    document = sensitivity(loaded, base, out, tmp_path / "sens", runs=(1, 2))
    assert [row["row"] for row in document["rows"]] == [name for name, _ in SENSITIVITY_GRID]
    default = document["rows"][0]["by_runs"]["2"]["reductions"]["with bias"]["reduction"]
    assert default == pytest.approx(summary["reductions"]["with bias"]["reduction"])
    assert "| lenient (first definition) | " in (tmp_path / "sens" / "sensitivity.md").read_text()
    assert main(["reproduce", "--config", str(config), "--sensitivity", "--out", str(tmp_path / "s2")]) == 2
    assert "give --reanalyse DIR" in capsys.readouterr().err


def test_unsettled_runs_count_at_the_distance_they_drove_and_are_flagged():
    config = ReproduceConfig(experiment="x.yaml", runs=2)
    rows = [
        {
            "condition": "without bias",
            "seed": 0,
            "settled": True,
            "settling_distance_ft": 4000.0,
            "distance_driven_ft": 9000.0,
        },
        {
            "condition": "without bias",
            "seed": 1,
            "settled": False,
            "settling_distance_ft": None,
            "distance_driven_ft": 8000.0,
        },
        {
            "condition": "with bias",
            "seed": 0,
            "settled": True,
            "settling_distance_ft": 2000.0,
            "distance_driven_ft": 9000.0,
        },
        {
            "condition": "with bias",
            "seed": 1,
            "settled": True,
            "settling_distance_ft": 4000.0,
            "distance_driven_ft": 9000.0,
        },
    ]
    summary = summarise(config, rows)
    base = summary["conditions"]["without bias"]
    assert base["settled"] == 1 and base["censored"] is True
    assert base["mean_ft"] == pytest.approx(6000.0)  # (4000 + 8000) / 2
    assert summary["conditions"]["with bias"]["mean_ft"] == pytest.approx(3000.0)
    assert summary["reductions"]["with bias"]["reduction"] == pytest.approx(0.5)
    table = markdown_table(summary)
    assert "| without bias | 1/2 | >= 6000 |" in table
    assert "some runs never settled within the budget" in table


def test_reproduce_config_errors_are_one_line(tmp_path, capsys):
    config = tmp_path / "reproduce.yaml"
    config.write_text("experiment: accel.yaml\nruns: 0\n")
    assert main(["reproduce", "--config", str(config)]) == 2
    assert capsys.readouterr().err == f"icarus: error: {config}: runs must be an integer > 0, got 0\n"


def test_claims_average_the_climbs_and_count_overshooting_runs():
    config = ReproduceConfig(experiment="x.yaml", runs=2)
    base = {"settling_distance_ft": 1000.0, "distance_driven_ft": 9000.0, "settled": True}
    rows = [
        {
            **base,
            "condition": "without bias",
            "seed": 0,
            "climb_first_lap_ftps2": 2.0,
            "climb_first_reset_ftps2": 6.0,
            "climb_later_resets_ftps2": 8.0,
            "near_limit_share_after": 0.5,
            "exceeded_after": True,
        },
        {
            **base,
            "condition": "without bias",
            "seed": 1,
            "climb_first_lap_ftps2": 4.0,
            "climb_first_reset_ftps2": None,
            "climb_later_resets_ftps2": 10.0,
            "near_limit_share_after": 0.7,
            "exceeded_after": False,
        },
        {
            **base,
            "condition": "with bias",
            "seed": 0,
            "climb_first_lap_ftps2": 9.0,
            "climb_first_reset_ftps2": 12.0,
            "climb_later_resets_ftps2": 14.0,
            "near_limit_share_after": 0.9,
            "exceeded_after": False,
        },
        {
            **base,
            "condition": "with bias",
            "seed": 1,
            "settled": False,
            "settling_distance_ft": None,
            "climb_first_lap_ftps2": 11.0,
            "climb_first_reset_ftps2": 14.0,
            "climb_later_resets_ftps2": 16.0,
            "near_limit_share_after": None,
            "exceeded_after": None,
        },
    ]
    summary = summarise(config, rows)
    without = summary["conditions"]["without bias"]["claims"]
    assert without["climb_first_lap_ftps2"]["mean"] == pytest.approx(3.0)
    assert without["climb_first_reset_ftps2"] == {"runs": 1, "mean": 6.0, "median": 6.0, "ci95": [ANY_NAN, ANY_NAN]}
    assert without["near_limit_share_after"]["mean"] == pytest.approx(0.6)
    assert without["exceeded_after"] == {"runs": 1, "of": 2}
    biased = summary["conditions"]["with bias"]["claims"]
    assert biased["exceeded_after"] == {"runs": 0, "of": 1}  # the unsettled run is not counted
    assert biased["near_limit_share_after"]["mean"] == pytest.approx(0.9)
    table = markdown_table(summary)
    assert "| mean acceleration 0 → 60 ft/s, first lap (ft/s²) | 3.0 [" in table
    assert "median 6.0 (1/2 runs) |" in table
    assert "| runs exceeding the limit by > 20 ft/s after settling | 1/2 settled runs | 0/1 settled runs |" in table


def test_the_configs_carry_the_new_and_the_lenient_settling_definitions():
    from lab.experiments.reproduction import load_reproduce_config
    from lab.measure.settling import SettlingCriterion

    new, _ = load_reproduce_config(ROOT / "configs" / "reproduce.yaml")
    assert SettlingCriterion(**new.settling.model_dump()) == SettlingCriterion()
    assert ReproduceConfig(experiment="x.yaml").settling == new.settling
    lenient, _ = load_reproduce_config(ROOT / "configs" / "reproduce_lenient.yaml")
    assert SettlingCriterion(**lenient.settling.model_dump()) == SettlingCriterion.lenient()
    off, _ = load_reproduce_config(ROOT / "configs" / "reproduce.yaml", ["settling.max_departure_ft=null"])
    assert off.settling.max_departure_ft is None and off.settling.max_overshoot_ftps == 20.0


def test_power_scales_the_interval_as_one_over_root_n():
    from lab.experiments.reproduction import power

    # 100 runs, reduction 25% with half-width 12.5%: n (h/r)^2 = 25 runs put the bound at zero;
    # 80% power needs (2.8016 / 1.96)^2 times that.
    cell = {
        "conditions": {"without bias": {"runs": 100}},
        "reductions": {"with bias": {"reduction": 0.25, "ci95": [0.125, 0.375]}},
    }
    assert power(cell) == {"runs_for_ci_excluding_zero": 25, "runs_for_80pct_power": 52}
    cell["reductions"]["with bias"]["reduction"] = -0.1
    assert power(cell)["runs_for_ci_excluding_zero"] is None


def test_ablation_trains_a_new_row_re_measures_a_trained_one_and_tabulates(tmp_path, capsys):
    from lab.experiments.reproduction import AblationConfig, ablation, load_reproduce_config, reproduce

    config_file = tmp_path / "reproduce.yaml"
    config_file.write_text(
        f"experiment: {ROOT / 'configs' / 'accel.yaml'}\nruns: 2\nworkers: 2\nplots_per_condition: 0\n"
        "overrides: [budget.laps=2]\n"
    )
    config, base = load_reproduce_config(config_file)
    baseline = tmp_path / "reproduce-base"
    reproduce(config, base, baseline)
    rows = AblationConfig(runs=2, rows={"epsilon-0.2": ["agent.epsilon=0.2"]})
    first = ablation(config, base, rows, tmp_path, baseline=baseline)
    trained = tmp_path / "ablations" / "epsilon-0.2"
    assert (trained / "runs").exists()
    run_config = (trained / "runs" / "with_bias" / "seed_1" / "config.yaml").read_text()
    assert "epsilon: 0.2" in run_config and "laps: 2" in run_config  # the row's and the shared overrides
    # A second call trains nothing (the runs are there) and gives the same table.
    table = (tmp_path / "ablations" / "reacceleration" / "table.md").read_text()
    second = ablation(config, base, rows, tmp_path, baseline=baseline)
    assert (tmp_path / "ablations" / "reacceleration" / "table.md").read_text() == table
    assert [r["row"] for r in second["rows"]] == ["defaults", "epsilon-0.2"]
    assert first["rows"][1]["summary"]["reductions"] == second["rows"][1]["summary"]["reductions"]
    assert table.splitlines()[2].startswith("| defaults | ") and "| epsilon-0.2 | " in table
    assert (tmp_path / "reproduce" / "2" / "table.md").exists()  # the baseline's first seeds
    # A row with a bad key is refused before anything is trained or written.
    bad = AblationConfig(runs=2, rows={"typo": ["agent.epsilonn=0.2"]})
    with pytest.raises(ConfigError, match="agent.epsilonn is an unknown key"):
        ablation(config, base, bad, tmp_path / "bad", baseline=baseline)
    assert not (tmp_path / "bad").exists()


def test_ablation_measures_each_row_under_every_named_definition_and_the_baseline_in_place(tmp_path):
    from icarus_common.errors import validate_model
    from lab.experiments.reproduction import AblationConfig, ablation, load_reproduce_config, reproduce

    config_file = tmp_path / "reproduce.yaml"
    config_file.write_text(
        f"experiment: {ROOT / 'configs' / 'accel.yaml'}\nruns: 2\nworkers: 2\nplots_per_condition: 1\n"
        "overrides: [budget.laps=2]\n"
    )
    config, base = load_reproduce_config(config_file)
    baseline = tmp_path / "reproduce" / "2"  # the ablation's runs: re-measured in place, as reproduce wrote it
    reproduce(config, base, baseline)
    written = {name: (baseline / name).read_bytes() for name in ("table.md", "settling.csv", "summary.json")}
    lenient = {"band_ftps": 5.0, "max_overshoot_ftps": None, "max_departure_ft": None, "max_mean_offset_ftps": None}
    rows = validate_model(
        AblationConfig,
        {
            "runs": 2,
            "table": "start",
            "rows": {"q-1": ["agent.initial_q=1"]},
            "definitions": {"strict": {}, "lenient": lenient},
        },
    )
    document = ablation(config, base, rows, tmp_path, baseline=baseline)
    assert {name: (baseline / name).read_bytes() for name in written} == written
    assert [(r["row"], r["definition"]) for r in document["rows"]] == [
        ("defaults", "strict"),
        ("defaults", "lenient"),
        ("q-1", "strict"),
        ("q-1", "lenient"),
    ]
    assert document["definitions"]["lenient"] == {**config.settling.model_dump(), **lenient}
    # the lenient analyses re-measure the same runs into their own folders
    assert (
        json.loads((tmp_path / "reproduce" / "2-lenient" / "summary.json").read_text())["criterion"]["band_ftps"] == 5.0
    )
    assert not (tmp_path / "ablations" / "q-1-lenient" / "runs").exists()
    strict_csv = list(csv.DictReader((tmp_path / "ablations" / "q-1" / "settling.csv").open()))
    lenient_csv = list(csv.DictReader((tmp_path / "ablations" / "q-1-lenient" / "settling.csv").open()))
    assert [r["run_dir"] for r in lenient_csv] == [r["run_dir"] for r in strict_csv]
    assert "initial_q: 1" in Path(strict_csv[0]["run_dir"], "config.yaml").read_text()
    table = (tmp_path / "ablations" / "start" / "table.md").read_text().splitlines()
    assert table[0].startswith("| row (2 runs per condition) | settling definition | climb after 1st reset")
    assert "| exceeding the limit by > 20 ft/s after settling | settled |" in table[0]
    assert [line.split(" | ")[:2] for line in table[2:6]] == [
        ["| defaults", "strict"],
        ["| defaults", "lenient"],
        ["| q-1", "strict"],
        ["| q-1", "lenient"],
    ]
    with pytest.raises(ConfigError, match=r"^x.yaml: definitions.lenient.band is an unknown key; did you mean 'band_ftps'\?$"):
        validate_model(AblationConfig, {"rows": {"a": []}, "definitions": {"lenient": {"band": 5}}}, source="x.yaml")


def test_figures_share_one_y_scale_and_draw_each_lap_climb():
    import numpy as np

    from lab.measure.plots import runs_grid_figure

    def run(speeds_per_lap):
        speed = np.concatenate([np.asarray(v, dtype=float) for v in speeds_per_lap])
        lap = np.concatenate([np.full(len(v), i) for i, v in enumerate(speeds_per_lap)])
        return {"speed_ftps": speed, "lap": lap, "cumulative_distance_ft": np.cumsum(0.5 * speed)}

    slow = run([[10, 20, 30, 40, 50, 60, 65], [20, 40, 60, 65], [10, 30, 60, 65]])
    fast = run([[10, 30, 60, 90, 65]])
    fig = runs_grid_figure(
        [("a", slow, 100.0), ("b", fast, None)], speed_limit_ftps=66, speed_max_ftps=110, decision_interval_s=0.5
    )
    axes = fig.axes
    assert len(axes) == 4  # two runs, each a distance panel and a climb panel
    assert {ax.get_ylim() for ax in axes} == {(0.0, 1.05 * 110)}
    labels = [line.get_label() for line in axes[1].get_lines()]
    assert labels == ["first lap", "after reset 1", "after reset 2", "15 ft/s² (paper)", "speed limit"]
    # The climb of lap 1 starts from rest at t = 0 and takes one decision interval a step.
    xs, ys = axes[1].get_lines()[1].get_data()
    assert list(xs[:3]) == [0.0, 0.5, 1.0] and list(ys[:3]) == [0.0, 20.0, 40.0]
    assert axes[0].get_legend() is not None and axes[1].get_legend() is not None


def test_ablation_defaults_to_runs_not_the_committed_results(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    rows = tmp_path / "rows.yaml"
    rows.write_text("runs: 2\nrows:\n  epsilon-0.2: [agent.epsilon=0.2]\n")
    assert main(["reproduce", "--ablation", str(rows)]) == 2
    err = capsys.readouterr().err
    assert (
        err
        == f"icarus: error: --reanalyse: {Path('runs/reproduce/100/sweep.json')} does not exist; run the sweep first\n"
    )
    assert not (tmp_path / "results").exists()
