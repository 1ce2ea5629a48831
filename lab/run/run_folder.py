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
      .lock                       held (flock) by the one process training the run; removed after

Nothing else names these files. Every whole-file write is atomic and fsync'ed
(:mod:`icarus_common.atomic`): a run killed at any moment leaves each file as it was before the write
or as it is after it. The append-only logs (monitor, trajectory) are cut back on resume by
:meth:`RunFolder.truncate_to_step`, which moves what it cuts to ``discarded/`` (nothing is
deleted) and rewrites the logs atomically too.

One process at a time trains a run: :meth:`RunFolder.lock` takes an exclusive ``flock`` on
``RUN/.lock`` (released by the kernel when the process dies, so a killed run is never left locked).
``config.yaml`` starts with a digest of its settings (every key but the budget and the remote env's
address), so that a resume can refuse a config edited by hand (:meth:`RunFolder.check_config_unchanged`).
"""

from __future__ import annotations

import errno
import hashlib
import json
import os
import string
from pathlib import Path
from typing import Any

import yaml

from icarus_common.atomic import atomic_write, atomic_write_text
from icarus_common.errors import UserError
from lab.run import trajectory_log
from lab.run.trajectory_log import TrajectoryState, state_after

try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX: runs are not locked
    fcntl = None

#: the first line of config.yaml: the digest of its settings (see RunFolder.check_config_unchanged)
DIGEST_PREFIX = "# settings digest: "
#: keys a resume may change, left out of the digest: the budget (to extend a run) and where a remote env is served
CHANGEABLE_KEYS = ("budget.timesteps", "budget.laps", "env.kwargs.address")
#: the longest file name most file systems take (ext4, APFS, NTFS: 255 bytes)
NAME_MAX = 255


def check_folder_path(path: str | os.PathLike, what: str) -> Path:
    """A one-line UserError unless ``path`` can be (or is) a folder: not a file, not a dangling
    symbolic link, no name too long. ``what`` names the argument (``--out``)."""
    path = Path(path)
    check_name_lengths(path, what)
    _refuse_dangling(path, what)
    if path.exists() and not path.is_dir():
        raise UserError(f"{what} {path} is a file, not a folder")
    return path


def check_file_path(path: str | os.PathLike, what: str, *, must_exist: bool = True) -> Path:
    """A one-line UserError unless ``path`` is an existing file (not a folder, not a dangling link).

    ``must_exist=False`` leaves a missing file to the loader (which may look the name up elsewhere,
    e.g. among the shipped configs).
    """
    path = Path(path)
    check_name_lengths(path, what)
    _refuse_dangling(path, what)
    if path.is_dir():
        raise UserError(f"{what} {path} is a folder, not a file")
    if must_exist and not path.exists():
        raise UserError(f"{what} {path}: no such file")
    return path


def check_output_file(path: str | os.PathLike, what: str) -> Path:
    """A one-line UserError unless ``path`` can be written as a file: not a folder, not a dangling
    symbolic link (the write would land wherever it points), no name too long."""
    path = Path(path)
    check_name_lengths(path, what)
    _refuse_dangling(path, what)
    if path.is_dir():
        raise UserError(f"{what} {path} is a folder, not a file")
    return path


def _refuse_dangling(path: Path, what: str) -> None:
    if path.is_symlink() and not path.exists():
        raise UserError(f"{what} {path} is a symbolic link to {os.readlink(path)}, which does not exist")


def check_name_lengths(path: Path, what: str) -> None:
    long = [part for part in Path(path).parts if len(os.fsencode(part)) > NAME_MAX]
    if long:
        raise UserError(
            f"{what}: the name {long[0][:40]}... is {len(os.fsencode(long[0]))} bytes long (at most {NAME_MAX})"
        )


def format_folder(template: str, *, name: str, seed: int) -> Path:
    """``output.folder`` with ``{name}`` and ``{seed}`` filled in; a UserError naming the key for any
    other field, a format spec or conversion, a name that is not one plain file name, or a result
    with ``..`` in it (a run folder never lands outside the folder the template names)."""
    try:
        fields = [(f, spec, conv) for _, f, spec, conv in string.Formatter().parse(template) if f is not None]
    except ValueError as error:
        raise UserError(f"output.folder {template!r}: {error} (write {{{{ and }}}} for literal braces)") from None
    for field_name, spec, conversion in fields:
        if field_name not in ("name", "seed") or spec or conversion:
            raise UserError(
                f"output.folder {template!r}: only {{name}} and {{seed}} are filled in, got {{{field_name}"
                + (f"!{conversion}" if conversion else "")
                + (f":{spec}" if spec else "")
                + "}"
            )
    if "{name}" in template and (name in (".", "..") or "/" in name or os.sep in name or "\0" in name):
        raise UserError(
            f"name {name!r} is used in output.folder {template!r}: it must be a plain file name (no / or ..)"
        )
    folder = Path(template.format(name=name, seed=seed))
    if ".." in folder.parts:
        raise UserError(f"output.folder {template!r} gives {folder}, which climbs out with '..'")
    check_name_lengths(folder, "output.folder")
    return folder


def settings_digest(data: Any) -> str:
    """SHA-256 of an experiment mapping without :data:`CHANGEABLE_KEYS`, in a canonical JSON form."""
    if not isinstance(data, dict):
        return hashlib.sha256(json.dumps(data, sort_keys=True, default=str).encode()).hexdigest()
    data = json.loads(json.dumps(data, default=str))
    for key in CHANGEABLE_KEYS:
        section, _, leaf = key.rpartition(".")
        node = data
        for part in section.split("."):
            node = node.get(part) if isinstance(node, dict) else None
        if isinstance(node, dict):
            node.pop(leaf, None)
    budget = data.get("budget")
    if isinstance(budget, dict) and not budget:
        data.pop("budget")
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()


class RunFolder:
    """The files of the run in ``path`` (which need not exist yet)."""

    CONFIG = "config.yaml"
    MONITOR = "monitor.csv"
    TRAJECTORY = trajectory_log.FILE_NAME
    EVALUATIONS = "evaluations.npz"
    CHECKPOINTS = "checkpoints"
    MODEL_STEM = "model"
    PLOT = "speed_vs_distance.png"
    LAP_PLOT = "lap_times.png"
    EVALUATION_SUMMARY = "evaluation.json"
    DISCARDED = "discarded"
    LOCK = ".lock"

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
        """No files (the lock of the process creating it aside)."""
        return not self.path.is_dir() or not any(p.name != self.LOCK for p in self.path.iterdir())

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
        self.write_config(config_yaml)

    def write_config(self, config_yaml: str) -> None:
        """``config.yaml``: the digest line, then the resolved config."""
        digest = settings_digest(yaml.safe_load(config_yaml))
        atomic_write_text(
            self.config,
            f"{DIGEST_PREFIX}{digest}\n# (icarus train --resume refuses an edited config; only the budget and "
            "env.kwargs.address may change, with --set)\n" + config_yaml,
        )

    def check_config_unchanged(self) -> None:
        """A UserError when ``config.yaml``'s settings differ from its digest line (edited by hand).

        A config without the line (a run made before it was written) is not checked.
        """
        text = self.config.read_text(encoding="utf-8")
        first = text.partition("\n")[0]
        if not first.startswith(DIGEST_PREFIX):
            return
        try:
            data = yaml.safe_load(text)
        except yaml.YAMLError:
            data = None
        if settings_digest(data) != first.removeprefix(DIGEST_PREFIX).strip():
            raise UserError(
                f"{self.config} was edited since the run started: a resumed run keeps its settings (only "
                "--set budget.timesteps=N, budget.laps=N or env.kwargs.address=HOST:PORT may change); "
                "start a new run for new settings"
            )

    def lock(self, *, wait: bool = False) -> RunLock:
        """Take the run's lock (making the folder); a UserError if another process holds it.

        ``wait=True`` blocks until it is free instead. Release with :meth:`RunLock.release` (or
        use it as a context manager); the kernel releases it when the process dies.
        """
        check_folder_path(self.path, "run folder")
        try:
            self.path.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            raise UserError(f"cannot make run folder {self.path}: {error.strerror}") from None
        return RunLock(self.path / self.LOCK, wait=wait)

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


class RunLock:
    """An exclusive ``flock`` on a run's ``.lock`` file, held until :meth:`release`.

    The file is removed on release, while still locked; a process that opened the old file
    meanwhile sees that its file is no longer the one at the path and tries again.
    """

    def __init__(self, path: Path, *, wait: bool = False) -> None:
        self.path = Path(path)
        self._fd: int | None = None
        if fcntl is None:
            return
        while True:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | (0 if wait else fcntl.LOCK_NB))
            except OSError as error:
                os.close(fd)
                if error.errno not in (errno.EAGAIN, errno.EACCES, errno.EWOULDBLOCK):
                    raise
                raise UserError(
                    f"run folder {self.path.parent} is in use by another process (its lock {self.path.name} is "
                    "held): wait for that process to finish or stop it"
                ) from None
            try:
                current = os.stat(self.path).st_ino
            except FileNotFoundError:
                current = None
            if current == os.fstat(fd).st_ino:
                break
            os.close(fd)
        self._fd = fd
        try:  # who holds it, for a person looking; the lock itself is the flock
            os.ftruncate(fd, 0)
            os.write(fd, f"{os.getpid()}\n".encode())
        except OSError:  # a full disk or a file-size limit: the writes that matter will say so
            pass

    def release(self) -> None:
        if self._fd is not None:
            self.path.unlink(missing_ok=True)
            os.close(self._fd)
            self._fd = None

    def __enter__(self) -> RunLock:
        return self

    def __exit__(self, *exc) -> None:
        self.release()


def _first(count: int):
    """``keep`` predicate for the first ``count`` rows."""
    seen = [0]

    def keep(_fields) -> bool:
        seen[0] += 1
        return seen[0] <= count

    return keep
