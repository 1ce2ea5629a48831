"""The per-step trajectory log of a run: what the paper's Figures 4 and 5 are drawn from.

One CSV row per real environment step, written (and flushed) as the step happens, so a run killed
at any moment keeps every completed line. ``cumulative_distance_ft`` is the distance the robot
has covered over the whole run, across lap resets: the x axis of the paper's figures.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from icarus_common.errors import UserError

#: the log's file name in a run folder (lab.run.run_folder.RunFolder.trajectory)
FILE_NAME = "trajectory.csv"
#: the columns before the reward terms
BASE_COLUMNS = (
    "step",
    "lap",
    "cumulative_distance_ft",
    "position_ft",
    "speed_ftps",
    "lane",
    "action",
    "acceleration_ftps2",
    "lane_change",
    "reward",
)
#: the columns after the reward terms
TAIL_COLUMNS = ("immediate_penalty", "filtered", "terminated", "truncated", "crashed")


@dataclass
class TrajectoryState:
    """Where the log stands: restored from the file's last row when a run resumes."""

    step: int = 0
    #: index of the lap being driven (a lap abandoned by a resume keeps its index, unfinished)
    lap: int = 0
    #: laps that ended (reached the end, timed out or crashed): what a lap budget counts
    completed_laps: int = 0
    cumulative_distance_ft: float = 0.0
    last_position_ft: float = 0.0


class TrajectoryWriter:
    """Appends one row per step; the reward-term columns come from the first step's info."""

    def __init__(self, path: str | Path, state: TrajectoryState | None = None) -> None:
        self.path = Path(path)
        self.state = state or TrajectoryState()
        self._file = None
        self._writer: csv.writer | None = None
        self._terms: tuple[str, ...] | None = None
        if self.path.exists() and self.path.stat().st_size > 0:
            with self.path.open(newline="") as handle:
                header = next(csv.reader(handle))
            self._terms = tuple(c.removeprefix("reward.") for c in header if c.startswith("reward."))
            self._file = self.path.open("a", newline="", buffering=1)
            self._writer = csv.writer(self._file)

    def _open(self, info: Mapping[str, Any]) -> None:
        self._terms = tuple(sorted(info.get("rewards", {})))
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = self.path.open("w", newline="", buffering=1)
        self._writer = csv.writer(self._file)
        self._writer.writerow([*BASE_COLUMNS, *(f"reward.{t}" for t in self._terms), *TAIL_COLUMNS])

    def write(self, step: int, action: Any, reward: float, done: bool, info: Mapping[str, Any]) -> None:
        if self._writer is None:
            self._open(info)
        state = self.state
        position = info.get("position_ft")
        if position is not None:
            state.cumulative_distance_ft += max(0.0, float(position) - state.last_position_ft)
            state.last_position_ft = float(position)
        crashed = bool(info.get("crashed", False))
        truncated = bool(done and info.get("TimeLimit.truncated", not crashed))
        terminated = bool(done and not truncated)
        rewards = info.get("rewards", {})
        filtered = info.get("filtered", [])
        if isinstance(filtered, bool):
            filtered = ["filtered"] if filtered else []
        row = [
            step,
            state.lap,
            _fmt(state.cumulative_distance_ft),
            _fmt(position),
            _fmt(info.get("speed_ftps")),
            info.get("lane", ""),
            _action(action),
            _fmt(info.get("acceleration_ftps2")),
            info.get("lane_change", ""),
            _fmt(reward),
            *(_fmt(rewards.get(t)) for t in self._terms),
            _fmt(info.get("immediate_penalty", 0.0)),
            "|".join(filtered),
            int(terminated),
            int(truncated),
            int(crashed),
        ]
        try:
            self._writer.writerow(row)
        except OSError as error:  # a full disk or a file-size limit: name the file for the CLI's one line
            raise OSError(error.errno, error.strerror, str(self.path)) from error
        state.step = step
        if done:
            state.lap += 1
            state.completed_laps += 1
            state.last_position_ft = 0.0

    def flush(self) -> None:
        if self._file is not None:
            self._file.flush()

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None
            self._writer = None


def _fmt(value: Any) -> str:
    """Whole numbers without a decimal point, other floats in their shortest exact form (``repr``),
    so a resumed run continues from the very value logged (never a rounded one)."""
    if value is None:
        return ""
    value = float(value)
    if math.isfinite(value) and value == int(value) and abs(value) < 1e15:
        return str(int(value))
    return repr(value)


def _action(action: Any) -> str:
    array = np.asarray(action)
    if array.shape == ():
        return str(array.item())
    return " ".join(str(a) for a in array.ravel().tolist())


def read_trajectory(path: str | Path) -> dict[str, np.ndarray]:
    """Numeric columns of a trajectory log (the file, or a run folder) as arrays (``filtered`` as 0/1).

    A row cut short by a kill (fewer fields than the header) is skipped; a damaged log (no header,
    a column of the format missing, a field that is not a number) is a one-line ``UserError`` naming
    the file and the line.
    """
    path = Path(path)
    if path.is_dir():
        path = path / FILE_NAME
    with path.open(newline="") as handle:
        reader = csv.reader(handle)
        try:
            header = next(reader)
        except StopIteration:
            raise UserError(f"{path}: empty trajectory log (no header line)") from None
        except (csv.Error, UnicodeDecodeError) as error:
            raise UserError(f"{path}: not a trajectory log ({error})") from None
        missing = [c for c in (*BASE_COLUMNS, *TAIL_COLUMNS) if c not in header]
        if missing:
            raise UserError(f"{path}: not a trajectory log: no column {missing[0]!r} in its header")
        try:
            rows = [(reader.line_num, row) for row in reader if len(row) == len(header)]
        except (csv.Error, UnicodeDecodeError) as error:
            raise UserError(f"{path}: damaged trajectory log near line {reader.line_num + 1} ({error})") from None
    columns: dict[str, np.ndarray] = {}
    for index, name in enumerate(header):
        values = [row[index] for _, row in rows]
        if name == "filtered":
            columns[name] = np.array([1 if v else 0 for v in values], dtype=np.int64)
        elif name == "lane_change":
            columns[name] = np.array(values, dtype=object)
        else:
            columns[name] = _numbers(path, name, rows, index)
    return columns


def _numbers(path: Path, name: str, rows: list[tuple[int, list[str]]], index: int) -> np.ndarray:
    values = np.empty(len(rows), dtype=float)
    for i, (line, row) in enumerate(rows):
        field = row[index]
        try:
            values[i] = float(field) if field != "" else np.nan
        except ValueError:
            if name == "action":  # a vector action ("1 0"): not one number, kept as NaN
                values[i] = np.nan
                continue
            raise UserError(f"{path}: line {line}, column {name!r} is not a number: {field[:40]!r}") from None
    return values


def state_after(columns: Sequence[str], rows: Sequence[Sequence[str]], step: int) -> TrajectoryState:
    """Where the log stands after ``rows`` (the fields of its first rows, up to real step ``step``).

    A resumed run starts a new lap from the segment start (the env is reset): the next lap index
    whether or not the last logged lap had finished; only finished laps count.
    """
    state = TrajectoryState(step=step)
    if not rows:
        return state
    at = {name: i for i, name in enumerate(columns)}
    finished = [row[at["terminated"]] == "1" or row[at["truncated"]] == "1" for row in rows]
    state.lap = int(rows[-1][at["lap"]]) + 1
    state.completed_laps = sum(finished)
    state.cumulative_distance_ft = float(rows[-1][at["cumulative_distance_ft"]])
    return state
