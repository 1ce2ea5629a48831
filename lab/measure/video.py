"""Videos of evaluation laps that people can read (``icarus evaluate --video DIR``).

highway-env's frame follows the robot and shows about 360 ft of road: on the empty one-lane road
one frame looks like the next, so a GIF of it says neither how fast the robot goes nor where on
the 3500 ft segment it is (Pillow even merges the identical frames). :class:`ReadoutWrapper` adds
to every frame

* a strip map of the whole segment: the robot (red) and the other cars (grey) on every lane, with
  ticks every 500 ft, so progress along the lap is visible at a glance;
* a readout: lap time, speed and the speed limit, lap, position on the segment, the command asked
  for and the filter's reason when it changed the command, and the playback speed;
* on a street (``pharos-street-v0``/``-v1``): the strip map also shows each stop line (white), its
  light in its current colour or a stop sign (red square) above it, the bends (ochre) and the speed
  signs with their limit; the readout adds the next stop line's light and distance and the
  violations so far.

Playback is real time by default: one frame per decision, each shown for the decision interval
divided by ``speed_up`` (stated on the frame and by the command). GIFs are written with Pillow;
where ``moviepy`` is installed an MP4 is written too, through gymnasium's ``RecordVideo`` (moviepy
is an optional extra, ``pip install icarus-rl[video]``).
"""

from __future__ import annotations

import atexit
import importlib.util
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from icarus_common.atomic import atomic_write
from icarus_common.errors import UserError

#: height (px) of the strip map per lane, and of one readout line
LANE_PX = 7
LINE_PX = 16
#: tick spacing on the strip map (ft)
TICK_FT = 500.0


def quiet_headless_rendering() -> None:
    """Give SDL (pygame, under highway-env's renderer) a private runtime folder when
    ``XDG_RUNTIME_DIR`` is unset, as in containers and CI: without one SDL prints
    "error: XDG_RUNTIME_DIR is invalid or not set in the environment" on the first frame.
    The offscreen renderer itself is untouched (no ``SDL_VIDEODRIVER=dummy``)."""
    current = os.environ.get("XDG_RUNTIME_DIR")
    if current and os.path.isdir(current):
        return
    folder = tempfile.mkdtemp(prefix="icarus-xdg-")  # mode 0700, as the XDG spec asks
    os.environ["XDG_RUNTIME_DIR"] = folder
    atexit.register(shutil.rmtree, folder, ignore_errors=True)


def mp4_available() -> bool:
    """Whether gymnasium's ``RecordVideo`` can write MP4 here (it needs moviepy)."""
    return importlib.util.find_spec("moviepy") is not None


class ReadoutWrapper(gym.Wrapper):
    """Composes each frame: highway-env's view, the segment strip map and the readout (module docstring).

    ``render()`` returns the composed frame of the last reset or step (so ``RecordVideo`` films
    it); ``frames`` holds the current episode's frames.

    :param env: a Pharos/R env made with ``render_mode="rgb_array"`` (other envs get the readout
        of what their ``info`` has, and no strip map)
    :param speed_up: playback speed; 1 is real time
    """

    def __init__(self, env: gym.Env, *, speed_up: float = 1.0) -> None:
        super().__init__(env)
        if not speed_up > 0:
            raise UserError(f"--speed-up must be positive, got {speed_up}")
        self.speed_up = float(speed_up)
        base = self.env.unwrapped
        self.decision_interval_s = float(getattr(base, "decision_interval_s", 1.0))
        self.metadata = {**self.env.metadata, "render_fps": self.speed_up / self.decision_interval_s}
        self.frames: list[np.ndarray] = []
        self.episode = -1
        self._frame: np.ndarray | None = None
        self._traffic: dict | None = None

    @property
    def frame_duration_ms(self) -> float:
        """How long each frame shows: the decision interval over the speed-up."""
        return 1000.0 * self.decision_interval_s / self.speed_up

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self.episode += 1
        self.frames = []
        self._traffic = info.get("traffic")
        self._capture(info, None)
        return obs, info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._capture(info, action, done=terminated or truncated)
        return obs, reward, terminated, truncated, info

    def render(self):
        return self._frame

    # Composition --------------------------------------------------------------------------------
    def _capture(self, info: dict, action, done: bool = False) -> None:
        view = np.asarray(self.env.render(), dtype=np.uint8)
        self._frame = compose_frame(view, self.readout(info, action, done), self.strip(info))
        self.frames.append(self._frame)

    def readout(self, info: dict, action, done: bool) -> list[str]:
        """The readout's lines for one frame."""
        base = self.env.unwrapped
        limit = info.get("speed_limit_ftps", getattr(base, "speed_limit_ftps", None))
        speed = info.get("speed_ftps")
        first = f"t {info.get('lap_time_s', 0.0):5.1f} s   speed {_num(speed)} ft/s   limit {_num(limit, 0)} ft/s"
        if speed is not None and limit is not None and speed > limit:
            first += "   ABOVE LIMIT"
        first += f"   lap {self.episode}"
        if action is None:
            command = "-"
        elif hasattr(base, "decode_command"):
            acceleration, lane_change = base.decode_command(action)
            command = f"{acceleration:+.1f} ft/s^2" + ("" if lane_change == "keep" else f", {lane_change}")
        else:
            command = str(action)
        reasons = info.get("filtered") or []
        filtered = ", ".join(map(str, reasons)) if reasons else "-"
        second = f"command {command}   filtered: {filtered}"
        position, length = info.get("position_ft"), getattr(base, "segment_length_ft", None)
        if position is not None and length is not None:
            second = f"at {position:4.0f} of {length:g} ft   " + second
        if done:
            second += "   crashed" if info.get("crashed") else "   end of lap"
        speed_note = "real time" if self.speed_up == 1 else f"{self.speed_up:g}x real time"
        lines = [first, second + f"   [{speed_note}]"]
        street = street_line(base, info)
        if street is not None:
            lines.append(street)
        if self._traffic is not None:
            lines.append(traffic_line(self._traffic))
        return lines

    def strip(self, info: dict) -> dict[str, Any] | None:
        """What the strip map shows: segment length, lanes, the robot and the other cars (ft)."""
        base = self.env.unwrapped
        length = getattr(base, "segment_length_ft", None)
        road = getattr(base, "road", None)
        robot = getattr(base, "vehicle", None)
        if length is None or road is None or robot is None:
            return None
        from envs.units import FT_PER_M

        lanes = int(getattr(base, "lanes_count", 1))
        cars = [(float(v.position[0]) * FT_PER_M, int(v.lane_index[2])) for v in road.vehicles if v is not robot]
        return {
            "length_ft": float(length),
            "lanes": lanes,
            "robot": (float(robot.position[0]) * FT_PER_M, int(robot.lane_index[2])),
            "cars": cars,
            "street": street_features(base),
        }


LIGHT_RGB = {"green": (40, 200, 60), "yellow": (240, 200, 0), "red": (230, 30, 30)}
STOP_SIGN_RGB = (200, 20, 20)
BEND_RGB = (150, 120, 60)


def street_features(base) -> dict[str, list] | None:
    """A street's stop lines (ft, light state or "stop_sign"), bends (start, end ft) and speed signs
    (ft, limit ft/s) now, for the strip map; None off a street."""
    street = getattr(base, "street", None)
    road = getattr(base, "road", None)
    if street is None or road is None:
        return None
    time_s = float(getattr(road, "time_s", 0.0))
    lines = [
        (line.line_ft, line.light(time_s)[0] if line.kind == "signal" else "stop_sign") for line in street.stop_lines
    ]
    return {
        "lines": lines,
        "bends": [(bend.start_ft, bend.end_ft) for bend in street.bends],
        "speed_signs": list(street.speed_signs_ft),
    }


def street_line(base, info: dict) -> str | None:
    """The readout's street line: the next stop line's light (or stop sign) and distance, violations so far."""
    street = getattr(base, "street", None)
    if street is None or "violations" not in info:
        return None
    robot = base.vehicle
    from envs.units import FT_PER_M

    front = (float(robot.position[0]) + robot.LENGTH / 2) * FT_PER_M
    line = street.next_stop_line(front)
    if line is None:
        ahead = "no stop line ahead"
    else:
        state = line.light(base.road.time_s)[0].upper() if line.kind == "signal" else "stop sign"
        ahead = f"next stop line: {state}, {line.line_ft - front:4.0f} ft ahead"
    return f"{ahead}   violations so far: {int(info['violations'])}"


def traffic_line(traffic: dict) -> str:
    """This lap's drawn traffic (the ``traffic`` of ``reset()``'s info), so a video shows how laps differ."""
    speeds = traffic.get("desired_speeds_ftps") or []
    line = f"traffic this lap: {traffic.get('count', len(speeds))} zombies"
    if speeds:
        line += f"   desired speeds {min(speeds):.0f}..{max(speeds):.0f} ft/s (mean {sum(speeds) / len(speeds):.1f})"
    return line


def _num(value, digits: int = 1) -> str:
    return "-" if value is None else f"{float(value):5.{digits}f}"


def compose_frame(view: np.ndarray, lines: list[str], strip: dict[str, Any] | None) -> np.ndarray:
    """highway-env's ``view`` with the strip map and the readout ``lines`` below it."""
    from PIL import Image, ImageDraw, ImageFont

    height, width = view.shape[:2]
    font = ImageFont.load_default(size=12)
    lines = _wrapped(lines, font, width - 12)
    street = None if strip is None else strip.get("street")
    strip_px = 0 if strip is None else strip["lanes"] * LANE_PX + 14 + (STREET_PX if street else 0)
    canvas = Image.new("RGB", (width, height + strip_px + LINE_PX * len(lines) + 6), (255, 255, 255))
    canvas.paste(Image.fromarray(view[..., :3]), (0, 0))
    draw = ImageDraw.Draw(canvas)
    y = height
    if strip is not None:
        margin, span = 8, width - 16
        top = y + 4 + (STREET_PX - 4 if street else 0)
        bottom = top + strip["lanes"] * LANE_PX
        draw.rectangle((margin, top, margin + span, bottom), fill=(90, 90, 90))

        def x_of(ft: float) -> float:
            return margin + span * min(max(ft / strip["length_ft"], 0.0), 1.0)

        if street:
            _draw_street(draw, street, x_of, top, bottom, font)

        tick = 0.0
        while tick <= strip["length_ft"]:
            draw.line((x_of(tick), bottom, x_of(tick), bottom + 3), fill=(0, 0, 0))
            tick += TICK_FT
        for position, lane in strip["cars"]:
            row = top + lane * LANE_PX
            draw.rectangle((x_of(position) - 2, row + 1, x_of(position) + 2, row + LANE_PX - 2), fill=(220, 220, 220))
        position, lane = strip["robot"]
        row = top + lane * LANE_PX
        draw.rectangle((x_of(position) - 3, row, x_of(position) + 3, row + LANE_PX - 1), fill=(230, 30, 30))
        y = bottom + 10
    for line in lines:
        draw.text((6, y), line, fill=(0, 0, 0), font=font)
        y += LINE_PX
    return np.asarray(canvas)


STREET_PX = 16
"""Room above the strip map for the lights, stop signs and speed-sign limits of a street."""


def _draw_street(draw, street: dict, x_of, top: float, bottom: float, font) -> None:
    """Bends as ochre bands, stop lines white across the strip, above each its light or a stop sign,
    speed signs as a tick with the limit."""
    for start, end in street["bends"]:
        draw.rectangle((x_of(start), top, max(x_of(end), x_of(start) + 1), bottom), fill=BEND_RGB)
    for at, state in street["lines"]:
        x = x_of(at)
        draw.line((x, top, x, bottom), fill=(255, 255, 255), width=2)
        if state == "stop_sign":
            draw.rectangle((x - 4, top - 11, x + 4, top - 3), fill=STOP_SIGN_RGB)
        else:
            draw.ellipse((x - 4, top - 11, x + 4, top - 3), fill=LIGHT_RGB[state], outline=(0, 0, 0))
    for at, limit in street["speed_signs"]:
        x = x_of(at)
        draw.line((x, top - 3, x, bottom), fill=(0, 0, 0))
        draw.text((x + 2, top - 14), f"{limit:.0f}", fill=(0, 0, 0), font=font)


def _wrapped(lines: list[str], font, width_px: float) -> list[str]:
    """The readout lines, each broken at its "   " separators where it is wider than the frame."""
    out: list[str] = []
    for line in lines:
        current = ""
        for part in line.split("   "):
            candidate = f"{current}   {part}" if current else part
            if current and font.getlength(candidate) > width_px:
                out.append(current)
                current = part
            else:
                current = candidate
        out.append(current)
    return out


def write_gif(frames: list[np.ndarray], path: Path, *, duration_ms: float) -> Path:
    """Frames as an animated GIF (Pillow), each shown ``duration_ms``, atomically."""
    from PIL import Image

    if not frames:
        raise UserError("no frame was rendered")
    images = [Image.fromarray(np.asarray(f, dtype=np.uint8)) for f in frames]
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_write(path, "wb") as handle:
        images[0].save(
            handle, format="GIF", save_all=True, append_images=images[1:], duration=round(duration_ms), loop=0
        )
    return path


def video_env(env: gym.Env, video_dir: Path, *, speed_up: float = 1.0, mp4: bool | None = None):
    """``(env to drive, the ReadoutWrapper)``: ``env`` with the readout, and with gymnasium's
    ``RecordVideo`` around it when ``mp4`` (default: when moviepy is installed)."""
    readout = ReadoutWrapper(env, speed_up=speed_up)
    if mp4 is None:
        mp4 = mp4_available()
    if not mp4:
        return readout, readout
    from gymnasium.wrappers import RecordVideo

    fps = max(1, round(readout.metadata["render_fps"]))
    recorder = RecordVideo(readout, str(video_dir), episode_trigger=lambda _episode: True, name_prefix="video", fps=fps)
    return recorder, readout
