"""``RunFolder``: one run's files, their names, and every change to them.

::

    RUN/
      config.yaml                 the resolved experiment (every default filled in)
      monitor.csv                 SB3 Monitor: one row per finished episode (lap); SB3's load_results reads it
      trajectory.csv              one row per real step (lab.run.trajectory_log)
      evaluations.npz             SB3 EvalCallback keys, when evaluation.interval > 0
      checkpoints/model_<N>_steps<suffix>
      model<suffix>               the final model
      speed_vs_distance.png       the paper's Figure 4/5 for this run
      lap_times.png               lap time per lap, for runs of several laps (lab.measure.plots)
      evaluation.json             the last `icarus evaluate` summary
      discarded/                  log rows after the checkpoint a resume started from

Nothing else names these files. Every whole-file write is atomic and fsync'ed
(:mod:`icarus_common.atomic`): a run killed at any moment leaves each file as it was before the write
or as it is after it. The append-only logs (monitor, trajectory) are cut back on resume by
:meth:`RunFolder.truncate_to_step`, which moves what it cuts to ``discarded/`` (nothing is
deleted) and rewrites the logs atomically too.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from icarus_common.atomic import atomic_write, atomic_write_text
from lab.run.trajectory_log import TrajectoryState, state_after


class RunFolder:
    """The files of the run in ``path`` (which need not exist yet)."""

    CONFIG = "config.yaml"
    MONITOR = "monitor.csv"
    TRAJECTORY = "trajectory.csv"
    EVALUATIONS = "evaluations.npz"
    CHECKPOINTS = "checkpoints"
    MODEL_STEM = "model"
    PLOT = "speed_vs_distance.png"
    LAP_PLOT = "lap_times.png"
    EVALUATION_SUMMARY = "evaluation.json"
    DISCARDED = "discarded"

    def __init__(self, path: str | os.PathLike) -> None:
        self.path = Path(path)

    def __repr__(self) -> str:
        return f"RunFolder({str(self.path)!r})"

    def __fspath__(self) -> str:
        return os.fspath(self.path)

    # Names ----------------------------------------------------------------------------------
    @property
    def config(self) -> Path:
        return self.path / self.CONFIG

    @property
    def monitor(self) -> Path:
        return self.path / self.MONITOR

    @property
    def trajectory(self) -> Path:
        return self.path / self.TRAJECTORY

    @property
    def evaluations(self) -> Path:
        return self.path / self.EVALUATIONS

    @property
    def checkpoints(self) -> Path:
        return self.path / self.CHECKPOINTS

    @property
    def plot(self) -> Path:
        return self.path / self.PLOT

    @property
    def lap_plot(self) -> Path:
        return self.path / self.LAP_PLOT

    @property
    def evaluation_summary(self) -> Path:
        return self.path / self.EVALUATION_SUMMARY

    @property
    def discarded(self) -> Path:
        return self.path / self.DISCARDED

    def model(self, suffix: str) -> Path:
        """The final model, ``model<suffix>`` (``.npz`` for Icarus, ``.zip`` for SB3, ...)."""
        return self.path / f"{self.MODEL_STEM}{suffix}"

    def checkpoint(self, steps: int, suffix: str) -> Path:
        return self.checkpoints / f"model_{int(steps)}_steps{suffix}"

    # Questions -------------------------------------------------------------------------------
    def is_run(self) -> bool:
        """A run folder is one with a config."""
        return self.config.is_file()

    def is_empty(self) -> bool:
        return not self.path.exists() or not any(self.path.iterdir())

    def monitor_start_time(self) -> float | None:
        """The ``t_start`` in ``monitor.csv``'s header (None without a readable one).

        A resumed Monitor takes it over, so that its rows' ``t`` (seconds since ``t_start``) keep
        growing across resumes: SB3's ``load_results`` orders episodes by ``t``, and a fresh
        ``t_start`` would sort every resumed lap before the earlier ones.
        """
        import json

        try:
            with self.monitor.open(encoding="utf-8") as handle:
                first = handle.readline()
            header = json.loads(first[1:]) if first.startswith("#") else {}
            start = float(header["t_start"])
        except (OSError, ValueError, KeyError, TypeError):
            return None
        return start

    def latest_checkpoint(self, suffix: str) -> tuple[int, Path] | None:
        """The checkpoint with the most steps, as ``(steps, path)``; None without any."""
        best: tuple[int, Path] | None = None
        for path in self.checkpoints.glob(f"model_*_steps{suffix}"):
            try:
                steps = int(path.name.removeprefix("model_").split("_steps")[0])
            except ValueError:
                continue
            if best is None or steps > best[0]:
                best = (steps, path)
        return best

    def newest_model(self, suffix: str) -> Path | None:
        """The final model if there is one, else the latest checkpoint, else None."""
        final = self.model(suffix)
        if final.exists():
            return final
        found = self.latest_checkpoint(suffix)
        return None if found is None else found[1]

    # Writes ----------------------------------------------------------------------------------
    def create(self, config_yaml: str) -> None:
        """Make the folder and write its config; refuses a folder that already holds files."""
        if not self.is_empty():
            raise FileExistsError(f"run folder {self.path} already exists and is not empty")
        self.path.mkdir(parents=True, exist_ok=True)
        atomic_write_text(self.config, config_yaml)

    def save_agent(self, agent: Any, path: Path) -> Path:
        """``agent.save`` into a temporary sibling, fsync'ed, then renamed over ``path``.

        For agents (SB3's) that write in place and add their own suffix to names without one.
        """
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{path.stem}.partial{path.suffix}")
        try:
            agent.save(tmp)
            with open(tmp, "rb+") as handle:
                os.fsync(handle.fileno())
            os.replace(tmp, path)
        except BaseException as error:  # a full disk, a read-only folder: no partial file left
            tmp.unlink(missing_ok=True)
            if isinstance(error, OSError) and error.errno is not None:
                raise OSError(error.errno, error.strerror, str(path)) from error
            raise
        return path

    def temporaries(self) -> list[Path]:
        """Half-written files a kill left behind: the temporaries of atomic writes (``.NAME.*.tmp``)
        and of :meth:`save_agent` (``.NAME.partial.SUFFIX``), in the folder and its checkpoints."""
        found = []
        for folder in (self.path, self.checkpoints):
            if folder.is_dir():
                found += [
                    p
                    for p in folder.iterdir()
                    if p.is_file() and p.name.startswith(".") and (p.name.endswith(".tmp") or ".partial." in p.name)
                ]
        return sorted(found)

    def remove_temporaries(self) -> None:
        """Delete :meth:`temporaries` (a resume does: they are incomplete by construction)."""
        for path in self.temporaries():
            path.unlink(missing_ok=True)

    def truncate_to_step(self, step: int) -> TrajectoryState:
        """Cut the logs back to real step ``step`` (a checkpoint) for a resume; the state there.

        ``trajectory.csv`` keeps its rows up to ``step``; ``monitor.csv`` keeps as many episodes
        as those rows finish (one monitor row per finished lap, in order), so an abandoned partial
        lap, however many resumes there were, never leaves an episode behind. Everything cut,
        including a line half-written by a kill, goes to ``discarded/``.
        """
        self.remove_temporaries()
        columns, kept = self._cut(
            self.trajectory, 1, lambda fields: int(fields[0]) <= step, f"trajectory-after-step-{step}.csv"
        )
        state = state_after(columns, kept, step)
        self._cut(self.monitor, 2, _first(state.completed_laps), f"monitor-after-step-{step}.csv")
        return state

    def _cut(self, path: Path, header_lines: int, keep, discarded_name: str) -> tuple[list[str], list[list[str]]]:
        """Keep the leading data rows of a CSV for which ``keep(fields)`` holds; move the rest aside.

        Returns the column names (the last header line) and the kept rows' fields.
        """
        import csv

        if not path.exists():
            return [], []
        lines = path.read_text(encoding="utf-8").splitlines(keepends=True)
        if len(lines) < header_lines:
            return [], []
        head, body = lines[:header_lines], lines[header_lines:]
        columns = next(csv.reader([head[-1]]))
        width = len(columns)
        kept: list[str] = []
        kept_fields: list[list[str]] = []
        later: list[str] = []
        for line in body:
            fields = next(csv.reader([line]), [])
            complete = line.endswith("\n") and len(fields) == width
            if not later and complete and keep(fields):
                kept.append(line)
                kept_fields.append(fields)
            else:
                later.append(line if line.endswith("\n") else line + "\n")
        if later:
            target = self.discarded / discarded_name
            previous = target.read_text(encoding="utf-8") if target.exists() else ""
            atomic_write_text(target, previous + head[-1] + "".join(later))
        with atomic_write(path, "w", encoding="utf-8", newline="") as handle:
            handle.write("".join(head) + "".join(kept))
        return columns, kept_fields


def _first(count: int):
    """``keep`` predicate for the first ``count`` rows."""
    seen = [0]

    def keep(_fields) -> bool:
        seen[0] += 1
        return seen[0] <= count

    return keep
