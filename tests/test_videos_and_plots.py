"""Issue 11, "Pictures and videos people can read": evaluation videos with a readout, a strip map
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
    gif = Image.open(tmp_path / "v" / "episode_0.gif")
    assert gif.n_frames == steps + 1  # every decision is its own frame (none merged as identical)
    assert gif.info["duration"] == 500  # the 0.5 s decision interval: real time
    assert gif.size[1] > 150  # highway-env's 150 px view plus the strip map and the readout
    assert (
        main(["evaluate", str(trained_run), "--episodes", "1", "--video", str(tmp_path / "f"), "--speed-up", "2"]) == 0
    )
    assert Image.open(tmp_path / "f" / "episode_0.gif").info["duration"] == 250
    assert "videos at 2x real time" in capsys.readouterr().out


def test_the_readout_names_time_speed_limit_lap_command_and_the_filter_reason():
    from lab.video import ReadoutWrapper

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


def test_the_strip_map_moves_with_the_robot_along_the_segment():
    from lab.video import ReadoutWrapper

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
    from lab.video import video_env

    env, _readout = video_env(gym.make("pharos-accel-v0", render_mode="rgb_array"), tmp_path / "mp4", mp4=True)
    env.reset(seed=0)
    for _ in range(10):
        env.step(env.unwrapped.encode_command(5.0))
    env.close()
    assert (tmp_path / "mp4" / "video-episode-0.mp4").stat().st_size > 1000
