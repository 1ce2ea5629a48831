"""Pictures of the ``pharos-street-v0`` presets for the docs: one frame per preset, the expert driving.

``python -m tools.street_frames [OUT_DIR]`` (default docs/images) writes ``street_<preset>.png``: the
street of reset seed 0, after the rule-based expert has driven it for ``SECONDS`` s, drawn at 2 px/m
around the robot (the yellow car; zombies blue, cross traffic light blue in a junction on its green).
"""

from __future__ import annotations

import sys
from pathlib import Path

import gymnasium as gym
from PIL import Image

import envs  # noqa: F401  (registers pharos-street-v0)
from baselines.rule_based import RuleBasedDriver
from envs.street.config import STREET_PRESETS

SECONDS = {"intersections": 14.0, "closely_spaced": 24.0, "bends": 14.0, "mixed": 9.0}
"""How long the expert drives before the frame: each preset's first light, queue or bend in view."""

FRAME = {"screen_width": 1000, "screen_height": 420, "scaling": 2.2, "centering_position": [0.4, 0.5]}


def preset_frame(preset: str, seconds: float):
    env = gym.make("pharos-street-v0", render_mode="rgb_array", config={"road": {"preset": preset}, **FRAME})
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


if __name__ == "__main__":
    main()
