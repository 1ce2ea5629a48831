"""The run, learning-curve and traffic figures say what they show: who ran, what happened, the thresholds.

Known answers from hand-made trajectories and curves; the figures are inspected through matplotlib's
objects (lines, labels, legend positions), not pixels.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from matplotlib.colors import to_rgba

from lab.cli import main
from lab.measure import plots
from lab.measure.plots import (
    lap_events,
    lap_times_by_traffic,
    learning_curves_figure,
    run_figure,
    traffic_figure,
)
from lab.measure.settling import settling_point

ACCEL_FACTS = {
    "algorithm": "icarus",
    "env_id": "pharos-accel-v0",
    "seed": 7,
    "speed_limit_ftps": 66.0,
    "segment_length_ft": 3500.0,
    "decision_interval_s": 0.5,
    "accelerations_ftps2": (-20.0, -10.0, -5.0, 0.0, 5.0, 10.0, 20.0),
    "lanes_count": 1,
    "has_rules": False,
}
STREET_FACTS = {**ACCEL_FACTS, "env_id": "pharos-street-v0", "has_rules": True, "speed_limit_ftps": 44.0}


def trajectory(speeds, laps, *, crashed=(), violations=()):
    """Columns of a trajectory log: distance integrates speed over 0.5 s steps."""
    speed = np.asarray(speeds, dtype=float)
    n = len(speed)
    return {
        "cumulative_distance_ft": np.cumsum(speed * 0.5),
        "speed_ftps": speed,
        "lap": np.asarray(laps),
        "crashed": np.isin(np.arange(n), crashed).astype(float),
        "reward.violation": np.isin(np.arange(n), violations).astype(float),
    }


def street_run():
    # lap 0: climb, stop at a light (steps 3-4), go, run a light at step 7 and crash there;
    # lap 1: from rest (not a stop), go, stop once (step 12).
    speeds = [0, 10, 20, 0, 0, 10, 20, 30, 0, 10, 20, 0, 10]
    laps = [0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1]
    return trajectory(speeds, laps, crashed=[7], violations=[7])


def test_lap_events_tell_resets_crashes_stops_and_violations_apart():
    columns = street_run()
    events = lap_events(columns)
    distance = columns["cumulative_distance_ft"]
    assert events["resets"].tolist() == [distance[7]]  # the boundary between lap 0 and lap 1
    assert events["crashes"][0].tolist() == [distance[7]] and events["crashes"][1].tolist() == [30.0]
    assert events["stops"].tolist() == [distance[3], distance[11]]  # not step 4 (same stop), not step 8 (a start)
    assert events["violations"][0].tolist() == [distance[7]]


def test_the_street_run_figure_marks_each_kind_in_its_own_style_with_the_legend_below():
    fig = run_figure(street_run(), STREET_FACTS)
    (ax,) = fig.axes
    title = ax.get_title()
    assert title.startswith(
        "icarus on pharos-street-v0, seed 7: speed against distance while learning (13 steps, 2 laps"
    )
    assert "1 crashed" in title and "settle" not in title  # no settling on streets
    styles = {line.get_label(): (line.get_marker(), line.get_color()) for line in ax.get_lines()}
    assert styles["crash (the lap ends)"] == ("X", "black")
    assert styles["stopped mid-lap (red light, stop sign or queue)"] == ("o", "tab:purple")
    assert styles["ran a red light or a stop sign"] == ("^", "tab:orange")
    resets = [c for c in ax.collections if c.get_label() == "lap reset (back to the start at 0 ft/s)"]
    assert len(resets) == 1
    fig.canvas.draw()
    legend = ax.get_legend().get_window_extent()
    assert legend.y1 < ax.get_window_extent().y0  # below the axes: off the data


def test_the_accel_run_figure_marks_the_settling_point_of_the_settling_module():
    speeds = [0, 20, 40, 60] + [65] * 60  # climbs, then holds the best reachable speed
    columns = trajectory(speeds, [0] * len(speeds))
    expected = settling_point(
        columns["cumulative_distance_ft"], columns["speed_ftps"], columns["lap"], target_ftps=65.0
    )
    assert expected.settled
    fig = run_figure(columns, ACCEL_FACTS)
    (ax,) = fig.axes
    (marker,) = [line for line in ax.get_lines() if line.get_label().startswith("settled at")]
    assert marker.get_xdata()[0] == expected.distance_ft
    assert marker.get_label() == f"settled at {expected.distance_ft:,.0f} ft (for good)"
    assert ax.get_title().endswith(
        f"settled at 65 ft/s (the best speed the commands reach below the limit) after {expected.distance_ft:,.0f} ft"
    )
    columns = trajectory([0, 20, 40, 40, 40], [0] * 5)
    assert (
        run_figure(columns, ACCEL_FACTS)
        .axes[0]
        .get_title()
        .endswith("did not settle at 65 ft/s (the best speed the commands reach below the limit) within 70 ft")
    )


def _runs(n):
    steps = np.array([100.0, 200.0, 300.0])
    return [(steps, np.array([90.0, 70.0, 60.0]) + k, np.array([30.0, 50.0, 60.0]) + k) for k in range(n)]


def test_learning_curves_draw_the_good_driving_threshold_the_table_uses():
    fig = learning_curves_figure(
        {"icarus": _runs(3), "rule_based": _runs(3)},
        reference_lap=56.0,
        title="t",
        speed_limit_ftps=66.0,
        tolerance=0.05,
        reference="rule_based",
    )
    ax_lap, ax_speed = fig.axes
    lines = {line.get_label(): line for line in ax_lap.get_lines()}
    good = lines["good driving: within 5% of rule_based's lap (58.8 s)"]
    assert good.get_ydata()[0] == pytest.approx(56.0 * 1.05) and good.get_linestyle() == "--"
    assert lines["rule_based's lap time (56.0 s)"].get_ydata()[0] == 56.0
    # the speed limit is in a colour of its own, not the colour of any method (rule_based's red)
    (limit,) = [line for line in ax_speed.get_lines() if line.get_label() == "speed limit"]
    methods = [line for line in ax_speed.get_lines() if "(n=" in line.get_label()]
    assert all(to_rgba(limit.get_color()) != to_rgba(m.get_color()) for m in methods)
    assert not ax_lap.get_legend() and not ax_speed.get_legend()
    fig.canvas.draw()
    (legend,) = fig.legends
    assert legend.get_window_extent().y1 < min(ax.get_window_extent().y0 for ax in fig.axes)


def test_learning_curves_note_bands_from_fewer_than_three_seeds():
    fig = learning_curves_figure({"icarus": _runs(2)}, reference_lap=56.0, title="t")
    assert fig._suptitle.get_text() == (
        "t: mean and 95% band over n=2 seeds; a band from 2 seeds is rough, not a reliable interval"
    )
    assert "icarus (n=2), rough band" in [t.get_text() for t in fig.legends[0].get_texts()]
    fig = learning_curves_figure({"icarus": _runs(3)}, reference_lap=56.0, title="t")
    assert fig._suptitle.get_text() == "t: mean and 95% band over n=3 seeds"


TRAFFIC = {"laps": 5, "counts": [0, 1, 1, 2, 3], "desired_speeds_ftps": [30.0, 31.5, 40.0, 44.0, 35.0, 36.0, 37.0]}


def test_the_traffic_figure_counts_in_whole_numbers_and_links_lap_time_to_traffic():
    laps = {"dqn": [(0, 60.0), (1, 62.0), (1, 64.0), (2, None), (3, 70.0)]}
    fig = traffic_figure(TRAFFIC, title="/abs/path/runs/multilane-3", laps=laps)
    counts_ax, speeds_ax, performance = fig.axes
    assert fig._suptitle.get_text() == "multilane-3 (n = 5 laps)"  # not the absolute path
    for ticks in (counts_ax.get_xticks(), counts_ax.get_yticks(), speeds_ax.get_yticks(), performance.get_xticks()):
        assert all(float(t).is_integer() for t in ticks)
    (line,) = performance.get_lines()
    assert line.get_xdata().tolist() == [0, 1, 3]  # no finished lap with 2 zombies
    assert line.get_ydata().tolist() == [60.0, 63.0, 70.0]
    assert line.get_label() == "dqn (1/5 unfinished)"
    assert len(traffic_figure(TRAFFIC, title="runs/x").axes) == 2  # no lap times, no third panel


class Result:
    def __init__(self, group, traffic, laps):
        self.group, self.final_traffic, self.final_laps = group, traffic, laps


def test_lap_times_by_traffic_pairs_each_held_out_lap_with_its_zombies():
    results = [
        Result(
            "a", [{"count": 2}, {"count": 0}], [{"lap_completed": True, "lap_time_s": 61.0}, {"lap_completed": False}]
        ),
        Result("a", [None], [{"lap_completed": True, "lap_time_s": 50.0}]),  # fixed traffic: left out
        Result("b", [{"count": 2}], [{"lap_completed": True, "lap_time_s": 58.5}]),
    ]
    assert lap_times_by_traffic(results) == {"a": [(2, 61.0), (0, None)], "b": [(2, 58.5)]}


def test_committed_traffic_figures_redraw_from_sweep_json_alone(tmp_path, monkeypatch):
    from tools import redraw_traffic

    job = {
        "wall_time_s": 1.0,
        "steps_per_s": 1.0,
        "final": {},
        "final_seeds": [],
        "training": None,
        "training_laps": [],
    }
    rows = [
        {**job, "group": g, "seed": 0, "run_dir": "runs/x", "final_traffic": [{"count": 1, "desired_speeds_ftps": [40.0]}],
         "final_laps": [{"lap_completed": True, "lap_time_s": t}]}
        for g, t in (("rule_based", 60.0), ("icarus", 65.0))
    ]  # fmt: skip
    (tmp_path / "sweep.json").write_text(json.dumps(rows))
    (tmp_path / "summary.json").write_text(json.dumps({"name": "demo", "reference": "rule_based"}))
    drawn = {}
    monkeypatch.setattr(redraw_traffic, "plot_traffic", lambda summary, path, **kw: drawn.update(kw, path=path) or path)
    assert redraw_traffic.redraw(tmp_path) == tmp_path / "traffic.png"
    assert drawn["title"] == "demo: held-out laps' traffic"
    assert drawn["laps"] == {"rule_based": [(1, 60.0)], "icarus": [(1, 65.0)]}


def test_video_files_share_one_naming_scheme(tmp_path, monkeypatch):
    import gymnasium as gym

    from lab.measure import video

    captured = {}

    class FakeRecorder:
        def __init__(self, env, folder, *, episode_trigger, name_prefix, fps):
            captured["name_prefix"] = name_prefix

    monkeypatch.setattr(video, "mp4_available", lambda: True)
    monkeypatch.setattr("gymnasium.wrappers.RecordVideo", FakeRecorder)
    video.video_env(gym.make("pharos-accel-v0", render_mode="rgb_array"), tmp_path)
    # gymnasium's RecordVideo writes f"{name_prefix}-episode-{k}.mp4"; the GIF is its twin
    assert f"{captured['name_prefix']}-episode-3.mp4" == video.video_path(tmp_path, 3, ".mp4").name
    assert video.video_path(tmp_path, 3) == tmp_path / "video-episode-3.gif"


def test_evaluate_on_v0_does_not_call_its_identical_laps_held_out(tmp_path, capsys):
    root = Path(__file__).resolve().parents[3]
    run = tmp_path / "run"
    assert (
        main(["train", str(root / "configs/accel.yaml"), "--out", str(run), "--no-progress", "--set", "budget.laps=1"])
        == 0
    )
    capsys.readouterr()
    assert main(["evaluate", str(run), "--episodes", "2", "--no-gap"]) == 0
    out = capsys.readouterr().out
    assert "mean lap time" in out and "held-out" not in out and "never trained on" not in out
    assert json.loads((run / "evaluation.json").read_text())["held_out"] is False


def test_plot_run_uses_the_run_config_for_the_title(tmp_path):
    root = Path(__file__).resolve().parents[3]
    run = tmp_path / "run"
    assert main(["train", str(root / "configs/accel.yaml"), "--out", str(run), "--no-progress", "--seed", "4",
                 "--set", "budget.laps=2"]) == 0  # fmt: skip
    facts = plots.run_facts(run)
    assert (facts["algorithm"], facts["env_id"], facts["seed"], facts["has_rules"]) == (
        "icarus",
        "pharos-accel-v0",
        4,
        False,
    )
    assert facts["accelerations_ftps2"] == ACCEL_FACTS["accelerations_ftps2"] and facts["lanes_count"] == 1


def test_every_command_gives_sdl_a_runtime_folder_so_rendering_prints_nothing(tmp_path):
    """`icarus serve-env` renders for its clients: any command, not only evaluate --video, sets one up."""
    import os
    import subprocess
    import sys

    script = (
        "import os, gymnasium as gym, envs\n"
        "from lab.cli import main\n"
        "assert main(['configs', 'path', 'accel']) == 0\n"
        "folder = os.environ['XDG_RUNTIME_DIR']\n"
        "assert os.path.isdir(folder) and os.stat(folder).st_mode & 0o777 == 0o700\n"
        "env = gym.make('pharos-street-v0', render_mode='rgb_array')\n"
        "env.reset(seed=0)\n"
        "assert env.render().shape == (150, 600, 3)\n"
    )
    environ = {k: v for k, v in os.environ.items() if k not in ("XDG_RUNTIME_DIR", "SDL_VIDEODRIVER")}
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=environ, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "XDG_RUNTIME_DIR" not in proc.stderr
