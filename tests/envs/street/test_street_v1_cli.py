"""``icarus evaluate`` on a pharos-street-v1 run prints violations and collisions."""

from __future__ import annotations

from pathlib import Path

from lab.cli import main

CONFIG = Path(__file__).resolve().parents[3] / "configs" / "rule_based_street_v1.yaml"


def test_evaluate_prints_violations_and_collisions_on_a_street(tmp_path, capsys):
    run = tmp_path / "run"
    assert main(["train", str(CONFIG), "--out", str(run), "--no-progress", "--set", "budget.laps=1"]) == 0
    capsys.readouterr()
    assert main(["evaluate", str(run), "--episodes", "2", "--no-gap"]) == 0
    out = capsys.readouterr().out
    header = out.splitlines()[0]
    assert header.split()[-1] == "violations" and "collisions" in header
    assert "violations: 0, collisions: 0 in 2 laps" in out  # the expert drives cleanly


def test_the_video_readout_and_strip_map_show_the_street():
    import gymnasium as gym
    import numpy as np

    import envs  # noqa: F401
    from envs.street.render import CROSS_CAR_RGB
    from lab.measure.video import LIGHT_RGB, STOP_SIGN_RGB, ReadoutWrapper

    red = {"type": "signal", "green_s": 1, "yellow_s": 1, "red_s": 100, "offset_s": 2, "cross_traffic": True}
    segments = [{"type": "straight", "length_ft": 200}, red, {"type": "straight", "length_ft": 300}]
    segments += [{"type": "stop_sign"}, {"type": "straight", "length_ft": 300}]
    segments += [{"type": "speed_sign", "speed_limit_ftps": 30}]
    config = {"road": {"segments": segments}, "traffic": None, "cross_traffic": {"flow_vph": 400}}
    config |= {"screen_width": 1000, "screen_height": 420, "scaling": 3.3, "centering_position": [0.3, 0.5]}
    env = ReadoutWrapper(gym.make("pharos-street-v1", render_mode="rgb_array", config=config))
    _, info = env.reset(seed=0)
    lines = env.readout(info, None, False)
    front = 8.2  # the robot at 0 ft: its front 8.2 ft ahead
    assert f"next stop line: RED, {200 - front:4.0f} ft ahead   violations so far: 0" in lines
    street = env.strip(info)["street"]
    assert street["lines"] == [(200.0, "red"), (540.0, "stop_sign")] and street["speed_signs"] == [(880.0, 30.0)]
    frame = env.render()
    strip_rows = frame[-80:]
    for colour in (LIGHT_RGB["red"], STOP_SIGN_RGB):
        assert np.any(np.all(strip_rows == colour, axis=-1)), colour
    view = np.asarray(env.unwrapped.render())
    assert np.any(np.all(view[..., :3] == CROSS_CAR_RGB, axis=-1))  # the cross vehicles are drawn
