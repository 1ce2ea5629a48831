"""Pictures and videos people can read: evaluation videos with a readout, a strip map
and real-time playback; learning curves and lap-time plots that say what they show."""

import os
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
from PIL import Image

import envs  # noqa: F401
from lab.cli import main

CONFIG = """\
name: films
agent: {{algorithm: icarus, alpha: 0.5}}
budget: {budget}
seed: 1
output: {{checkpoint_interval: 0, plot: {plot}}}
"""


@pytest.fixture(scope="module")
def trained_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("films")
    (folder / "exp.yaml").write_text(CONFIG.format(budget="{laps: 3}", plot="false"))
    assert main(["train", str(folder / "exp.yaml"), "--out", str(folder / "run"), "--no-progress"]) == 0
    return folder / "run"


def test_video_is_real_time_with_one_frame_per_decision_and_a_readout_below_the_view(trained_run, tmp_path, capsys):
    assert main(["evaluate", str(trained_run), "--episodes", "1", "--video", str(tmp_path / "v")]) == 0
    out = capsys.readouterr().out
    assert "videos at real time" in out
    steps = int(out.split("\n")[1].split()[1])  # the episode row: episode, steps, ...
    gif = Image.open(tmp_path / "v" / "video-episode-0.gif")
    assert gif.n_frames == steps + 1  # every decision is its own frame (none merged as identical)
    assert gif.info["duration"] == 500  # the 0.5 s decision interval: real time
    assert gif.size[1] > 150  # highway-env's 150 px view plus the strip map and the readout
    assert (
        main(["evaluate", str(trained_run), "--episodes", "1", "--video", str(tmp_path / "f"), "--speed-up", "2"]) == 0
    )
    assert Image.open(tmp_path / "f" / "video-episode-0.gif").info["duration"] == 250
    assert "videos at 2x real time" in capsys.readouterr().out


def test_the_readout_names_time_speed_limit_lap_command_and_the_filter_reason():
    from lab.measure.video import ReadoutWrapper

    env = ReadoutWrapper(gym.make("pharos-accel-v0", render_mode="rgb_array"))
    env.reset(seed=0)
    brake = env.unwrapped.encode_command(-5.0)  # braking at a standstill: the filter changes it
    _, _, _, _, info = env.step(brake)
    lines = env.readout(info, brake, done=False)
    text = "\n".join(lines)
    assert "t   0.5 s" in text and "speed " in text and "limit    66 ft/s" in text and "lap 0" in text
    assert "command -5.0 ft/s^2" in text
    assert info["filtered"] and f"filtered: {info['filtered'][0]}" in text
    assert "[real time]" in text
    frame = env.render()
    assert frame.shape[0] > 150 and frame.shape[1] == 600
    env.close()


def test_the_readout_shows_each_lap_s_drawn_traffic_on_the_varied_traffic_tasks():
    from lab.measure.video import ReadoutWrapper

    env = ReadoutWrapper(gym.make("pharos-multilane-v1", render_mode="rgb_array"))
    lines = {}
    for seed in (0, 1):
        _, info = env.reset(seed=seed)
        speeds = info["traffic"]["desired_speeds_ftps"]
        line = env.readout(info, None, done=False)[-1]
        assert line == (
            f"traffic this lap: {info['traffic']['count']} zombies   desired speeds "
            f"{min(speeds):.0f}..{max(speeds):.0f} ft/s (mean {sum(speeds) / len(speeds):.1f})"
        )
        lines[seed] = line
    assert lines[0] != lines[1]  # the laps differ, and the frames say how
    env.close()
    fixed = ReadoutWrapper(gym.make("pharos-multilane-v0", render_mode="rgb_array"))
    _, info = fixed.reset(seed=0)
    assert not any(line.startswith("traffic this lap") for line in fixed.readout(info, None, done=False))
    fixed.close()


def test_the_strip_map_moves_with_the_robot_along_the_segment():
    from lab.measure.video import ReadoutWrapper

    env = ReadoutWrapper(gym.make("pharos-accel-v0", render_mode="rgb_array", config={"zombies": {"count": 0}}))
    env.reset(seed=0)
    fast = env.unwrapped.encode_command(5.0)
    for _ in range(20):
        env.step(fast)
    first = env.strip({})["robot"][0]
    early = env.render()
    for _ in range(40):
        env.step(fast)
    assert env.strip({})["robot"][0] > first
    late = env.render()

    def red_x(frame):
        red = (frame[150:, :, 0] > 200) & (frame[150:, :, 1] < 80) & (frame[150:, :, 2] < 80)
        return np.flatnonzero(red.any(axis=0)).mean()

    # highway-env's view follows the robot and looks the same on the empty road; the strip map does not.
    assert red_x(late) > red_x(early) + 50
    env.close()


def test_rendering_prints_no_xdg_runtime_dir_error(trained_run, tmp_path):
    environ = {k: v for k, v in os.environ.items() if k != "XDG_RUNTIME_DIR"}
    environ.pop("SDL_VIDEODRIVER", None)
    proc = subprocess.run(
        [sys.executable, "-m", "lab.cli", "evaluate", str(trained_run), "--episodes", "1", "--video", str(tmp_path)],
        capture_output=True,
        text=True,
        env=environ,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    assert "XDG_RUNTIME_DIR" not in proc.stderr


def test_mp4_through_gymnasiums_record_video_where_moviepy_is_installed(tmp_path):
    pytest.importorskip("moviepy")
    from lab.measure.video import video_env

    env, _readout = video_env(gym.make("pharos-accel-v0", render_mode="rgb_array"), tmp_path / "mp4", mp4=True)
    env.reset(seed=0)
    for _ in range(10):
        env.step(env.unwrapped.encode_command(5.0))
    env.close()
    assert (tmp_path / "mp4" / "video-episode-0.mp4").stat().st_size > 1000


def _runs(n, length=4, unfinished_at=None):
    runs = []
    for k in range(n):
        steps = np.arange(1, length + 1) * 100.0
        laps = np.array([300.0, 90.0, 70.0, 60.0][:length]) + k
        speeds = np.array([10.0, 40.0, 50.0, 60.0][:length]) + k
        unfinished = np.zeros(length, dtype=bool)
        if unfinished_at is not None and k == 0:
            unfinished[unfinished_at] = True
        runs.append((steps, laps, speeds, unfinished))
    return runs


def test_learning_curves_say_n_and_draw_no_band_for_one_seed():
    from lab.measure.plots import learning_curves_figure

    fig = learning_curves_figure({"icarus": _runs(1), "dqn": _runs(1)}, reference_lap=60.0, title="t")
    assert "n=1" in fig._suptitle.get_text() and "no band" in fig._suptitle.get_text()
    ax_lap, ax_speed = fig.axes[:2]
    assert not ax_lap.collections and not ax_speed.collections  # no fill_between band
    (legend,) = fig.legends  # one legend for both panels, below them
    assert {t.get_text() for t in legend.get_texts()} >= {"icarus (n=1)", "dqn (n=1)"}

    fig = learning_curves_figure({"icarus": _runs(3)}, reference_lap=60.0, title="t")
    assert "n=3" in fig._suptitle.get_text()
    assert len(fig.axes[0].collections) == 1 and len(fig.axes[1].collections) == 1


def test_learning_curves_mark_unfinished_evaluation_laps_and_draw_the_speed_limit():
    from lab.measure.plots import learning_curves_figure

    fig = learning_curves_figure(
        {"icarus": _runs(2, unfinished_at=0)},
        reference_lap=60.0,
        title="t",
        speed_limit_ftps=66.0,
        lap_time_limit_s=300.0,
    )
    ax_lap, ax_speed = fig.axes[:2]
    marks = [line for line in ax_lap.lines if line.get_marker() == "x"]
    assert len(marks) == 1 and marks[0].get_xdata().tolist() == [100.0]
    assert marks[0].get_label() == "a lap did not finish (counted as 300 s)"
    limits = [line for line in ax_speed.lines if line.get_label() == "speed limit"]
    assert len(limits) == 1 and limits[0].get_ydata()[0] == 66.0


def test_a_comparison_curve_knows_which_evaluations_had_an_unfinished_lap(tmp_path):
    from lab.experiments.comparison import _curve, _evaluations

    nan = np.nan
    np.savez(
        tmp_path / "evaluations.npz",
        timesteps=np.array([100, 200]),
        results=np.zeros((2, 2)),
        ep_lengths=np.ones((2, 2)),
        lap_times=np.array([[nan, 80.0], [70.0, 70.0]]),
        mean_speeds=np.array([[5.0, 40.0], [50.0, 50.0]]),
    )
    _steps, laps, _speeds, unfinished = _curve(*_evaluations(str(tmp_path)), 300.0)
    assert unfinished.tolist() == [True, False]
    assert laps.tolist() == [190.0, 70.0]


def test_lap_table_tells_finished_crashed_timed_out_and_cut_off_laps():
    from lab.measure.plots import lap_table

    columns = {
        "lap": np.array([0, 0, 1, 2, 2, 3]),
        "position_ft": np.array([10, 3500, 40, 10, 900, 5]),
        "terminated": np.array([0, 0, 1, 0, 0, 0]),
        "truncated": np.array([0, 1, 0, 0, 1, 0]),
        "crashed": np.array([0, 0, 1, 0, 0, 0]),
    }
    ends = [(row["lap"], row["steps"], row["end"]) for row in lap_table(columns, 3500.0)]
    assert ends == [(0, 2, "finished"), (1, 1, "crashed"), (2, 2, "timed out"), (3, 1, "cut off")]


def test_icarus_plot_adds_a_lap_time_figure_for_a_run_of_several_laps(tmp_path, trained_run, capsys):
    from lab.measure.plots import LAP_PLOT_MIN_LAPS

    (tmp_path / "exp.yaml").write_text(CONFIG.format(budget=f"{{laps: {LAP_PLOT_MIN_LAPS}}}", plot="true"))
    run = tmp_path / "run"
    assert main(["train", str(tmp_path / "exp.yaml"), "--out", str(run), "--no-progress"]) == 0
    image = np.asarray(Image.open(run / "lap_times.png").convert("L"), dtype=float)
    assert image.shape[1] > 500 and (image < 128).mean() > 0.005  # not blank: axes, points, legend
    capsys.readouterr()
    assert main(["plot", str(run), "--out", str(tmp_path / "fig.png")]) == 0
    assert capsys.readouterr().out.split() == [str(tmp_path / "fig.png"), str(tmp_path / "fig_lap_times.png")]
    # A run of fewer laps keeps the one figure.
    assert main(["plot", str(trained_run), "--out", str(tmp_path / "short.png")]) == 0
    assert not (tmp_path / "short_lap_times.png").exists()


def test_a_long_readout_line_wraps_inside_the_frame():
    from PIL import ImageFont

    from lab.measure.video import _wrapped

    font = ImageFont.load_default(size=12)
    lines = _wrapped(
        ["command +5.0 ft/s^2, left   filtered: left_from_leftmost_lane   " * 4 + "[real time]"], font, 588
    )
    assert len(lines) > 1 and all(font.getlength(line) <= 588 for line in lines)
    assert (
        "   ".join(lines).split()
        == ("command +5.0 ft/s^2, left   filtered: left_from_leftmost_lane   " * 4 + "[real time]").split()
    )
