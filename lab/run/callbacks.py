"""SB3 callbacks that make a run folder: trajectory log, checkpoints, evaluations, progress, lap budget.

They use only what SB3's off-policy loop hands a callback (``self.locals["infos"]``, ``actions``,
``rewards``, ``dones`` and ``model.num_timesteps``), and the non-SB3 agents' loop
(:mod:`icarus_common.sb3_surface`) hands over the same, so one set of callbacks serves every agent.
"""

from __future__ import annotations

import sys
import time
import zipfile
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from icarus_common.atomic import atomic_write
from icarus_common.errors import UserError
from lab.measure.evaluation import EpisodeSummary, aggregate, evaluate
from lab.run.run_folder import RunFolder
from lab.run.trajectory_log import TrajectoryWriter


class TrajectoryCallback(BaseCallback):
    """Writes one trajectory row per real step (see :mod:`lab.run.trajectory_log`)."""

    def __init__(self, writer: TrajectoryWriter) -> None:
        super().__init__()
        self.writer = writer

    def _on_step(self) -> bool:
        info = self.locals["infos"][0]
        self.writer.write(
            step=self.model.num_timesteps,
            action=self.locals["actions"][0],
            reward=float(np.asarray(self.locals["rewards"]).reshape(-1)[0]),
            done=bool(np.asarray(self.locals["dones"]).reshape(-1)[0]),
            info=info,
        )
        return True

    def _on_training_end(self) -> None:
        self.writer.flush()


class LapBudgetCallback(BaseCallback):
    """Stops training once ``laps`` episodes (laps) have ended, counting those before a resume."""

    def __init__(self, laps: int, laps_done: int = 0) -> None:
        super().__init__()
        self.laps = laps
        self.laps_done = laps_done

    def _on_step(self) -> bool:
        self.laps_done += int(np.sum(self.locals["dones"]))
        return self.laps_done < self.laps


class CheckpointCallback(BaseCallback):
    """Saves ``checkpoints/model_<N>_steps<suffix>`` every ``interval`` real steps, atomically.

    The agent writes to a temporary name first and the file is renamed into place
    (:meth:`lab.run.run_folder.RunFolder.save_agent`), so a kill during a save leaves the previous
    checkpoints intact and no half-written one.
    """

    def __init__(
        self, run: RunFolder, interval: int, suffix: str, before_save: Callable[[], None] | None = None
    ) -> None:
        super().__init__()
        self.run = run
        self.interval = interval
        self.suffix = suffix
        self.before_save = before_save

    def _on_step(self) -> bool:
        if self.interval and self.model.num_timesteps % self.interval == 0:
            if self.before_save is not None:
                self.before_save()
            self.run.save_agent(self.model, self.run.checkpoint(self.model.num_timesteps, self.suffix))
        return True


class EvaluationCallback(BaseCallback):
    """Every ``interval`` steps, greedy episodes on a separate env, saved as ``evaluations.npz``.

    The file carries SB3's EvalCallback keys (``timesteps``, ``results``, ``ep_lengths``), so
    SB3 and rl-zoo3 tools read it, plus ``lap_times`` (NaN for an unfinished lap),
    ``mean_speeds`` and ``seeds`` (the reset seed of each episode), and on an env with traffic rules
    ``violations`` (per lap). Episode k of every round is
    reset with ``seeds[k]`` (the run's evaluation stream, :mod:`lab.run.seeding`): each round drives
    the same held-out laps, so rounds differ only by what the agent learned.
    """

    def __init__(self, env, interval: int, seeds: Sequence[int], path: Path, history: dict | None = None) -> None:
        super().__init__()
        self.env = env
        self.interval = interval
        self.seeds = [int(s) for s in seeds]
        self.path = Path(path)
        self.history: dict[str, list] = history or {
            "timesteps": [],
            "results": [],
            "ep_lengths": [],
            "lap_times": [],
            "mean_speeds": [],
            "seeds": [],
        }

    def _on_step(self) -> bool:
        if self.model.num_timesteps % self.interval == 0:
            self.evaluate_now()
        return True

    def evaluate_now(self) -> list[EpisodeSummary]:
        summaries = evaluate(self.model, self.env, self.seeds)
        history = self.history
        history.setdefault("seeds", [])
        history["timesteps"].append(self.model.num_timesteps)
        history["results"].append([s.episode_return for s in summaries])
        history["ep_lengths"].append([s.steps for s in summaries])
        history["lap_times"].append([np.nan if s.lap_time_s is None else s.lap_time_s for s in summaries])
        history["mean_speeds"].append([s.mean_speed_ftps for s in summaries])
        history["seeds"].append(self.seeds)
        if summaries and summaries[0].violations is not None:  # an env with rules: good driving needs none
            history.setdefault("violations", []).append([s.violations or 0 for s in summaries])
        with atomic_write(self.path, "wb") as handle:
            np.savez(handle, **{k: np.asarray(v) for k, v in history.items()})
        if self.verbose:
            print(f"eval at {self.model.num_timesteps} steps: {aggregate(summaries)}", file=sys.stderr)
        return summaries


def load_evaluations(path: Path, up_to_step: int | None = None) -> dict[str, list]:
    """Read ``evaluations.npz`` back as lists (for resume), keeping rows up to ``up_to_step``.

    A damaged file (cut short, not an archive, a key missing) is a one-line ``UserError``.
    """
    try:
        with np.load(path, allow_pickle=False) as data:
            history = {k: data[k].tolist() for k in data.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as error:
        raise UserError(f"{path} is damaged ({type(error).__name__}: {error}); cannot resume its evaluations") from None
    if "timesteps" not in history or any(len(v) != len(history["timesteps"]) for v in history.values()):
        raise UserError(f"{path} is damaged: its arrays do not hold one row per evaluation (timesteps)")
    if up_to_step is not None:
        keep = [i for i, t in enumerate(history["timesteps"]) if t <= up_to_step]
        history = {k: [v[i] for i in keep] for k, v in history.items()}
    return history


class ProgressCallback(BaseCallback):
    """A tqdm bar on a terminal; on a pipe or a CI log, one plain line every ``every_s`` seconds.

    ``unit`` is ``"step"`` or ``"lap"``; without ``total`` it counts steps up to ``learn``'s own
    ``total_timesteps`` (what ``learn(..., progress_bar=True)`` uses).
    """

    def __init__(
        self, total: int | None = None, unit: str = "step", start: int = 0, *, stream=None, every_s: float = 10.0
    ) -> None:
        super().__init__()
        self.total = total
        self.unit = unit
        self.done = start
        self.stream = stream or sys.stderr
        self.every_s = every_s
        self._bar = None
        self._last = 0.0
        self._t0 = 0.0
        self._start_steps = 0

    def _on_training_start(self) -> None:
        self._t0 = self._last = time.monotonic()
        self._start_steps = int(self.model.num_timesteps)
        if self.total is None:
            self.total = int(self.locals["total_timesteps"])
            self.done = int(self.model.num_timesteps)
        if self.stream.isatty():
            from tqdm import tqdm

            self._bar = tqdm(total=self.total, initial=self.done, unit=self.unit, file=self.stream, dynamic_ncols=True)

    def _on_step(self) -> bool:
        increment = int(np.sum(self.locals["dones"])) if self.unit == "lap" else 1
        self.done += increment
        if self._bar is not None:
            self._bar.update(increment)
        elif time.monotonic() - self._last >= self.every_s:
            self._print_line()
        return True

    def _print_line(self) -> None:
        now = self._last = time.monotonic()
        rate = (self.model.num_timesteps - self._start_steps) / max(now - self._t0, 1e-9)
        print(
            f"{self.done}/{self.total} {self.unit}s ({100 * self.done / max(self.total, 1):.0f}%), "
            f"{self.model.num_timesteps} steps, {rate:.0f} steps/s",
            file=self.stream,
            flush=True,
        )

    def _on_training_end(self) -> None:
        if self._bar is not None:
            self._bar.close()
        else:
            self._print_line()  # the last line says where training stopped
