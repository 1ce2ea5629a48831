"""Greedy evaluation episodes and their driving summary (lap time, speed, limit, filters).

Every method in this project is measured by this one module, so Icarus, DQN, the rule-based
driver and the subsumption stack are compared by the same code. It also finds what
``icarus evaluate`` is pointed at (a run folder or a model file) and films episodes.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from icarus.errors import UserError
from icarus.sb3_surface import lap_completed
from lab.experiment import ExperimentConfig, load_experiment_config
from lab.run_folder import RunFolder


@dataclass(frozen=True)
class EpisodeSummary:
    """One episode (one lap attempt) driven greedily.

    ``lap_time_s`` is None when the lap was not completed (a collision, or the lap-time limit).
    ``time_above_limit_s`` is the env's own measure, the sum of ``info["rewards"]["speed_limit"]``
    (seconds of each step above the limit); for an env without it, whole decision intervals that
    ended above ``info["speed_limit_ftps"]``.
    """

    steps: int
    episode_return: float
    lap_completed: bool
    lap_time_s: float | None
    distance_ft: float
    mean_speed_ftps: float
    time_above_limit_s: float
    fraction_above_limit: float
    collisions: int
    filtered_commands: int

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def run_episode(
    agent: Any,
    env: gym.Env,
    *,
    seed: int | None = None,
    deterministic: bool = True,
    on_step: Callable[[np.ndarray, int, dict], None] | None = None,
    on_reset: Callable[[np.ndarray, dict], None] | None = None,
) -> EpisodeSummary:
    """Drive one episode with ``agent.predict``; the agent does not learn from it.

    ``on_reset(obs, info)`` and ``on_step(obs, action, info)`` see the episode as it goes (video).
    """
    perceive_through = getattr(agent, "perceive_through", None)  # agents that read the simulator (rule_based)
    if perceive_through is not None:
        perceive_through(env)
    obs, info = env.reset(seed=seed)
    if on_reset is not None:
        on_reset(obs, info)
    state = None
    episode_start = np.ones((1,), dtype=bool)
    steps = 0
    total = 0.0
    speeds: list[float] = []
    above = 0.0
    collisions = 0
    filtered = 0
    last_time = float(info.get("lap_time_s", 0.0))
    terminated = truncated = False
    while not (terminated or truncated):
        action, state = agent.predict(obs, state=state, episode_start=episode_start, deterministic=deterministic)
        episode_start = np.zeros((1,), dtype=bool)
        action = _scalar_action(action)
        obs, reward, terminated, truncated, info = env.step(action)
        steps += 1
        total += float(reward)
        if on_step is not None:
            on_step(obs, action, info)
        now = float(info.get("lap_time_s", steps))
        speed = info.get("speed_ftps")
        if speed is not None:
            speeds.append(float(speed))
        seconds_above = info.get("rewards", {}).get("speed_limit")
        if seconds_above is not None:
            above += float(seconds_above)
        elif speed is not None and info.get("speed_limit_ftps") is not None and speed > info["speed_limit_ftps"]:
            above += now - last_time
        last_time = now
        collisions += int(bool(info.get("crashed", False)))
        filtered += int(bool(info.get("filtered")))
    completed = bool(truncated and lap_completed(info, getattr(env.unwrapped, "segment_length_ft", None)))
    lap_time = float(info.get("lap_time_s", steps)) if completed else None
    duration = float(info.get("lap_time_s", steps)) or 1.0
    return EpisodeSummary(
        steps=steps,
        episode_return=total,
        lap_completed=completed,
        lap_time_s=lap_time,
        distance_ft=float(info.get("position_ft", float("nan"))),
        mean_speed_ftps=float(np.mean(speeds)) if speeds else float("nan"),
        time_above_limit_s=above,
        fraction_above_limit=above / duration,
        collisions=collisions,
        filtered_commands=filtered,
    )


def _scalar_action(action: Any) -> Any:
    array = np.asarray(action)
    if array.shape == () or array.size == 1:
        return int(array.reshape(-1)[0]) if np.issubdtype(array.dtype, np.integer) else array.reshape(-1)[0]
    return action


def evaluate(
    agent: Any, env: gym.Env, seeds: Sequence[int | None], *, deterministic: bool = True
) -> list[EpisodeSummary]:
    """One greedy episode per entry of ``seeds``, each reset with its seed (None: unseeded)."""
    return [run_episode(agent, env, seed=seed, deterministic=deterministic) for seed in seeds]


def aggregate(summaries: Sequence[EpisodeSummary]) -> dict[str, Any]:
    """Means over episodes; lap time over completed laps only (None when none completed)."""
    laps = [s.lap_time_s for s in summaries if s.lap_time_s is not None]
    return {
        "episodes": len(summaries),
        "laps_completed": len(laps),
        "mean_lap_time_s": float(np.mean(laps)) if laps else None,
        "mean_speed_ftps": _nanmean([s.mean_speed_ftps for s in summaries]),
        "time_above_limit_s": float(np.sum([s.time_above_limit_s for s in summaries])),
        "fraction_above_limit": _nanmean([s.fraction_above_limit for s in summaries]),
        "collisions": int(np.sum([s.collisions for s in summaries])),
        "filtered_commands": int(np.sum([s.filtered_commands for s in summaries])),
        "mean_return": _nanmean([s.episode_return for s in summaries]),
    }


def _nanmean(values: Sequence[float]) -> float | None:
    finite = [v for v in values if v is not None and not math.isnan(v)]
    return float(np.mean(finite)) if finite else None


def resolve_target(target: Path, config_path: Path | None) -> tuple[ExperimentConfig, Path, Path]:
    """(config, model file, default JSON output) for a run folder or a model file."""
    target = Path(target)
    if target.is_dir():
        run = RunFolder(target)
        if not run.is_run():
            raise UserError(f"{target} is not a run folder (no {run.CONFIG})")
        config = load_experiment_config(config_path or run.config)
        suffix = config.algorithm.file_suffix
        model = run.newest_model(suffix)
        if model is None:
            raise UserError(f"{target} holds no model yet (no {run.model(suffix).name}, no checkpoint)")
        return config, model, run.evaluation_summary
    if not target.exists():
        raise UserError(f"{target}: no such run folder or model file")
    if config_path is None:
        for folder in (RunFolder(target.parent), RunFolder(target.parent.parent)):
            if folder.is_run():
                config_path = folder.config
                break
        else:
            raise UserError(f"{target} is not inside a run folder; say which experiment it belongs to with --config")
    config = load_experiment_config(config_path)
    return config, target, target.with_name(target.stem + ".evaluation.json")


def evaluate_target(
    target: Path,
    *,
    episodes: int,
    seed: int,
    config_path: Path | None = None,
    video_dir: Path | None = None,
    speed_up: float = 1.0,
) -> dict[str, Any]:
    """Greedy episodes of the model ``target`` names; with ``video_dir``, each filmed
    (:mod:`lab.video`: GIFs with a readout and a strip map at ``speed_up`` times real time, and
    MP4s where moviepy is installed)."""
    config, model_path, default_out = resolve_target(target, config_path)
    readout = None
    if video_dir is not None:
        from lab import video

        video.quiet_headless_rendering()
    env = config.make_env(render_mode="rgb_array" if video_dir else None)
    videos: list[Path] = []
    try:
        if video_dir is not None:
            env, readout = video.video_env(env, Path(video_dir), speed_up=speed_up)
        agent = load_agent(config, model_path, env)
        summaries = []
        for k in range(episodes):
            summaries.append(run_episode(agent, env, seed=seed + k, deterministic=True))
            if readout is not None:
                videos.append(
                    video.write_gif(
                        readout.frames, Path(video_dir) / f"episode_{k}.gif", duration_ms=readout.frame_duration_ms
                    )
                )
    finally:
        env.close()
    if video_dir is not None:
        videos += sorted(Path(video_dir).glob("video-episode-*.mp4"))
    return {"episodes": summaries, "model_path": model_path, "default_out": default_out, "videos": videos}


def load_agent(config: ExperimentConfig, model_path: Path, env):
    """The saved agent, or a one-line UserError for a file that is not a valid save.

    A file of another algorithm's kind (an Icarus ``.npz`` evaluated with a DQN experiment file)
    is refused by its suffix; SB3's loader reports a foreign or corrupt zip with an
    ``AssertionError`` or a zip error, which become the same one line.
    """
    import zipfile

    algorithm = config.algorithm
    if Path(model_path).suffix != algorithm.file_suffix:
        raise UserError(
            f"cannot load {model_path}: a {algorithm.name} model is a {algorithm.file_suffix} file; is the "
            "experiment file the one this model was trained with?"
        )
    try:
        return algorithm.load(model_path, env)
    except (ValueError, OSError, KeyError, EOFError, zipfile.BadZipFile) as error:
        raise UserError(f"cannot load {model_path}: {error}") from None
    except (AssertionError, TypeError, IndexError, AttributeError) as error:  # SB3 on a foreign zip
        raise UserError(f"cannot load {model_path}: not a valid {algorithm.name} save ({error})") from None
