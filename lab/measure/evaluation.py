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

from envs.laps import lap_completed
from icarus_common.errors import UserError
from lab.run.experiment import ExperimentConfig, load_experiment_config
from lab.run.run_folder import RunFolder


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
    violations: int | None = None
    """Traffic-rule violations in the lap (``info["violations"]``, pharos-street-v0); None on an env without rules."""

    def to_dict(self) -> dict[str, Any]:
        """Plain values; ``violations`` only on an env with rules (the highway tasks' records are unchanged)."""
        record = asdict(self)
        if record["violations"] is None:
            del record["violations"]
        return record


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
    violations = info.get("violations")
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
        violations=None if violations is None else int(violations),
    )


def _scalar_action(action: Any) -> Any:
    array = np.asarray(action)
    if array.shape == () or array.size == 1:
        return int(array.reshape(-1)[0]) if np.issubdtype(array.dtype, np.integer) else array.reshape(-1)[0]
    return action


def evaluate(
    agent: Any,
    env: gym.Env,
    seeds: Sequence[int | None],
    *,
    deterministic: bool = True,
    traffic: list | None = None,
) -> list[EpisodeSummary]:
    """One greedy episode per entry of ``seeds``, each reset with its seed (None: unseeded).

    ``traffic``, if given, gets each lap's ``info["traffic"]`` from its reset (None on fixed traffic).
    """

    def seen(_obs, info) -> None:
        traffic.append(info.get("traffic"))

    on_reset = seen if traffic is not None else None
    return [run_episode(agent, env, seed=seed, deterministic=deterministic, on_reset=on_reset) for seed in seeds]


GAP_MEASURES = ("mean_lap_time_s", "mean_speed_ftps", "collisions_per_lap", "filtered_per_lap", "laps_completed_share")
"""What the generalisation gap compares: held-out laps minus training laps (a positive lap-time gap:
slower on laps never trained on)."""


def generalisation_gap(held_out: dict[str, Any], training: dict[str, Any]) -> dict[str, float | None]:
    """Held-out minus training for each of :data:`GAP_MEASURES` (two :func:`aggregate` results)."""
    gap: dict[str, float | None] = {}
    for key in GAP_MEASURES:
        a, b = held_out.get(key), training.get(key)
        gap[key] = None if a is None or b is None else float(a) - float(b)
    return gap


def good_laps(
    laps: Sequence[dict[str, Any]], reference: Sequence[dict[str, Any]], tolerance: float
) -> list[bool | None]:
    """Per lap: good driving against the reference's lap time *on the same lap* (same reset seed).

    A lap is good when it was completed without a collision (and without a traffic-rule violation,
    on an env that has rules) within ``(1 + tolerance)`` x the reference's time on that lap; a lap
    with a collision or a violation is never good. None where the reference
    did not complete that lap (no yardstick).
    """
    if len(laps) != len(reference):
        raise ValueError(f"{len(laps)} laps against {len(reference)} reference laps: not the same laps")
    verdicts: list[bool | None] = []
    for lap, ref in zip(laps, reference):
        if ref.get("lap_time_s") is None:
            verdicts.append(None)
        elif lap.get("collisions") or lap.get("violations") or lap.get("lap_time_s") is None:
            verdicts.append(False)
        else:
            verdicts.append(bool(lap["lap_time_s"] <= ref["lap_time_s"] * (1 + tolerance)))
    return verdicts


def traffic_summary(traffic: Sequence[dict[str, Any] | None]) -> dict[str, Any] | None:
    """The variety of the evaluated laps' traffic: zombie counts and desired speeds (None: fixed traffic)."""
    laps = [t for t in traffic if t is not None]
    if not laps:
        return None
    counts = [t["count"] for t in laps]
    speeds = [v for t in laps for v in t["desired_speeds_ftps"]]
    return {
        "laps": len(laps),
        "counts": counts,
        "count_mean": float(np.mean(counts)),
        "count_range": [int(min(counts)), int(max(counts))],
        "desired_speeds_ftps": speeds,
        "speed_mean_ftps": float(np.mean(speeds)) if speeds else None,
        "speed_range_ftps": [float(min(speeds)), float(max(speeds))] if speeds else None,
    }


def aggregate(summaries: Sequence[EpisodeSummary]) -> dict[str, Any]:
    """Means over episodes; lap time over completed laps only (None when none completed)."""
    laps = [s.lap_time_s for s in summaries if s.lap_time_s is not None]
    means = {
        "episodes": len(summaries),
        "laps_completed": len(laps),
        "mean_lap_time_s": float(np.mean(laps)) if laps else None,
        "mean_speed_ftps": _nanmean([s.mean_speed_ftps for s in summaries]),
        "time_above_limit_s": float(np.sum([s.time_above_limit_s for s in summaries])),
        "fraction_above_limit": _nanmean([s.fraction_above_limit for s in summaries]),
        "collisions": int(np.sum([s.collisions for s in summaries])),
        "filtered_commands": int(np.sum([s.filtered_commands for s in summaries])),
        "mean_return": _nanmean([s.episode_return for s in summaries]),
        "collisions_per_lap": float(np.mean([s.collisions for s in summaries])) if summaries else None,
        "filtered_per_lap": float(np.mean([s.filtered_commands for s in summaries])) if summaries else None,
        "laps_completed_share": len(laps) / len(summaries) if summaries else None,
        "lap_time_se_s": float(np.std(laps, ddof=1) / np.sqrt(len(laps))) if len(laps) > 1 else None,
    }
    if summaries and all(s.violations is not None for s in summaries):  # an env with rules (pharos-street-v0)
        means["violations_per_lap"] = float(np.mean([s.violations for s in summaries]))
    return means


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
    seed: int | None = None,
    config_path: Path | None = None,
    video_dir: Path | None = None,
    speed_up: float = 1.0,
    training_laps: bool = True,
) -> dict[str, Any]:
    """Greedy laps of a saved agent: held-out laps, and (``training_laps``) as many replayed training laps.

    ``seed`` None: the run's held-out ``final_evaluation`` laps (:mod:`lab.run.seeding`), the laps
    ``icarus compare`` measures; an int: lap k reset with ``seed + k`` (which may be a training lap:
    ``seed`` = the run's seed is training lap 0). Training laps are laps ``0 .. episodes - 1`` the run
    trained on, replayed (:func:`lab.run.seeding.training_lap_seeds`), for the generalisation gap. With
    ``video_dir``, each held-out lap is filmed (:mod:`lab.measure.video`: GIFs with a readout and a strip map at
    ``speed_up`` times real time, and MP4s where moviepy is installed).
    """
    from lab.run import seeding

    config, model_path, default_out = resolve_target(target, config_path)
    if seed is None:
        seeds: list[int | None] = list(seeding.lap_seeds(config.seed, "final_evaluation", episodes))
    else:
        seeds = [seed + k for k in range(episodes)]
    readout = None
    if video_dir is not None:
        from lab.measure import video
        from lab.measure.headless import quiet_headless_rendering

        quiet_headless_rendering()  # also for library callers, not only the CLI
    env = config.make_env(render_mode="rgb_array" if video_dir else None)
    videos: list[Path] = []
    traffic: list = []
    training: list[EpisodeSummary] = []
    training_traffic: list = []
    try:
        if video_dir is not None:
            env, readout = video.video_env(env, Path(video_dir), speed_up=speed_up)
        agent = load_agent(config, model_path, env)
        summaries = []
        for k, lap_seed in enumerate(seeds):
            summaries += evaluate(agent, env, [lap_seed], traffic=traffic)
            if readout is not None:
                videos.append(
                    video.write_gif(
                        readout.frames, video.video_path(video_dir, k), duration_ms=readout.frame_duration_ms
                    )
                )
    finally:
        env.close()
    if training_laps:  # on an unfilmed env: the videos are of the held-out laps only
        plain = config.make_env()
        try:
            agent = load_agent(config, model_path, plain)
            training = evaluate(
                agent, plain, seeding.training_lap_seeds(config.seed, episodes), traffic=training_traffic
            )
        finally:
            plain.close()
    if video_dir is not None:
        videos += sorted(Path(video_dir).glob(f"{video.VIDEO_PREFIX}-episode-*.mp4"))
    return {
        "episodes": summaries,
        "seeds": seeds,
        # laps never trained on: the final_evaluation stream's, on traffic that varies (on fixed traffic, v0,
        # every lap is the lap the run trained on)
        "held_out": seed is None and traffic_summary(traffic) is not None,
        "training_episodes": training,
        "traffic": traffic,
        "training_traffic": training_traffic,
        "run_seed": config.seed,
        "model_path": model_path,
        "default_out": default_out,
        "videos": videos,
    }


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
        return algorithm.load(model_path, env, config.agent_config)
    except (ValueError, OSError, KeyError, EOFError, zipfile.BadZipFile) as error:
        raise UserError(f"cannot load {model_path}: {error}") from None
    except (AssertionError, TypeError, IndexError, AttributeError) as error:  # SB3 on a foreign zip
        raise UserError(f"cannot load {model_path}: not a valid {algorithm.name} save ({error})") from None


def plot_traffic(
    summary: dict[str, Any],
    path: Path,
    *,
    title: str,
    laps: dict[str, list[tuple[int, float | None]]] | None = None,
) -> Path:
    """``traffic.png``: the laps' traffic and, with ``laps``, lap time against it (:mod:`lab.measure.plots`)."""
    from lab.measure.plots import save_figure, traffic_figure

    return save_figure(traffic_figure(summary, title=title, laps=laps), path)
