"""Headless rgb_array frames come from highway-env's viewer and are not blank."""

import gymnasium as gym
import numpy as np
from highway_env.vehicle.graphics import VehicleGraphics

import envs  # noqa: F401


def test_rgb_array_frame_shows_the_road_and_the_robot(monkeypatch):
    monkeypatch.delenv("SDL_VIDEODRIVER", raising=False)  # "dummy" makes highway-env draw nothing
    env = gym.make("pharos-multilane-v0", render_mode="rgb_array")
    env.reset(seed=0)
    env.step(env.unwrapped.encode_command(20))
    frame = env.render()
    env.close()
    assert frame.shape == (150, 600, 3) and frame.dtype == np.uint8
    colours = {tuple(c) for c in frame.reshape(-1, 3)}
    assert len(colours) >= 3  # road grey, lane markings, vehicle
    assert VehicleGraphics.YELLOW in colours  # the robot (highway-env's default vehicle colour)
