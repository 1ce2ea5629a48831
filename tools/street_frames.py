"""Pictures of the street presets for the docs: one frame per preset, the expert driving.

``python -m tools.street_frames [OUT_DIR]`` (default docs/images) writes ``street_<preset>.png`` (the
``pharos-street-v0`` presets) and ``street_v1_<preset>.png`` (``pharos-street-v1``'s, with the strip map
and readout of ``icarus evaluate --video``): the street of reset seed 0, after the rule-based expert has
driven it for ``SECONDS`` / ``SECONDS_V1`` s, drawn at 2.2 px/m (v1: 3.3) around the robot (the yellow car;
zombies blue; cross traffic light blue: v0 draws a car in a junction on the cross green, v1 its
cross vehicles where they are).
"""

from __future__ import annotations

import sys
from pathlib import Path

import gymnasium as gym
from PIL import Image

import envs  # noqa: F401  (registers pharos-street-v0)
from baselines.rule_based import RuleBasedDriver
from envs.street.config import STREET_PRESETS
from envs.street.config_v1 import STREET_V1_PRESETS

SECONDS = {"intersections": 14.0, "closely_spaced": 24.0, "bends": 14.0, "mixed": 9.0}
"""How long the expert drives before the frame: each preset's first light, queue or bend in view."""

SECONDS_V1 = {
    "intersection_no_traffic": 17.0,
    "intersections": 43.0,
    "closely_spaced": 17.0,
    "bends": 9.0,
    "mixed": 76.5,
}
"""v1: a red light ahead (no traffic), cross vehicles at a stop sign or a light in view, a bend."""

FRAME = {"screen_width": 1000, "screen_height": 420, "scaling": 2.2, "centering_position": [0.4, 0.5]}


def preset_frame(preset: str, seconds: float, env_id: str = "pharos-street-v0"):
    """The frame after the expert has driven ``seconds``; v1's with the strip map and the readout."""
    frame = FRAME if env_id == "pharos-street-v0" else {**FRAME, "scaling": 3.3}
    env = gym.make(env_id, render_mode="rgb_array", config={"road": {"preset": preset}, **frame})
    if env_id != "pharos-street-v0":
        from lab.measure.video import ReadoutWrapper

        env = ReadoutWrapper(env)
    driver = RuleBasedDriver(env)
    env.reset(seed=0)
    for _ in range(round(seconds / env.unwrapped.decision_interval_s)):
        env.step(driver.action_for(env))
    frame = env.render()
    env.close()
    return frame


def main(argv: list[str] | None = None) -> None:
    args = sys.argv[1:] if argv is None else argv
    out = Path(args[0] if args else "docs/images")
    out.mkdir(parents=True, exist_ok=True)
    for preset in STREET_PRESETS:
        path = out / f"street_{preset}.png"
        Image.fromarray(preset_frame(preset, SECONDS[preset])).save(path)
        print(f"wrote {path}", file=sys.stderr)
    for preset in STREET_V1_PRESETS:
        path = out / f"street_v1_{preset}.png"
        Image.fromarray(preset_frame(preset, SECONDS_V1[preset], "pharos-street-v1")).save(path)
        print(f"wrote {path}", file=sys.stderr)


if __name__ == "__main__":
    main()
