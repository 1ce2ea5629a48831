"""The one sweep engine under ``icarus compare`` and ``icarus reproduce``: jobs, workers, outputs.

A sweep is ``groups x seeds`` training runs (a group is a compared method or a reproduced
condition), each an ordinary experiment trained by :func:`lab.run.training.train` into its own run
folder ``OUT/runs/<group>/seed_<seed>``, optionally followed by greedy laps on the run's held-out
``final_evaluation`` stream (:mod:`lab.run.seeding`). Run ``i`` of every group has seed
``first_seed + i``, so groups are paired by seed. Jobs run on a backend (:mod:`lab.run.backends`: a
process pool of ``workers``, 1 running them in this process, or Ray tasks on a local instance or a
cluster); a job that fails is reported with its group and seed after the others have finished,
and the finished ones are kept. Every result is written to ``OUT/sweep.json`` as it
comes in (run folders named relative to ``OUT``), so a later ``--reanalyse OUT`` re-measures without
training, from wherever ``OUT`` is.

A sweep resumes: run again into the same ``OUT``, it keeps the jobs ``sweep.json`` records (their
run folders must be there, with the job's settings) and runs the others; a run a kill interrupted
continues from its run folder (:func:`lab.run.training.resume`), so the numbers are those of an
uninterrupted sweep (tested with SIGINT, SIGTERM and SIGKILL). Only the wall-clock columns of a
resumed run are missing (None).
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable, Iterable
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

from icarus_common.atomic import atomic_write_csv, atomic_write_text
from icarus_common.errors import ConfigError, UserError
from lab.run.backends import run_jobs
from lab.run.run_folder import RunFolder, check_folder_path

SWEEP_FILE = "sweep.json"
RUNS_DIR = "runs"

Log = Callable[[str], None]


def default_log(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


@dataclass(frozen=True)
class Job:
    """One training run of a sweep."""

    group: str
    seed: int
    experiment: dict[str, Any]
    run_dir: str
    final_episodes: int = 0
    training_laps: bool = False  # also replay as many training laps (the generalisation gap; compare)


@dataclass
class JobResult:
    group: str
    seed: int
    run_dir: str
    wall_time_s: float | None  # None: a resumed run (its time is not the whole run's)
    steps_per_s: float | None
    final: dict[str, Any] | None = None
    final_seeds: list[int] = field(default_factory=list)
    final_laps: list[dict[str, Any]] = field(default_factory=list)  # per held-out lap (EpisodeSummary)
    final_traffic: list[dict[str, Any] | None] = field(default_factory=list)  # each lap's drawn traffic
    training: dict[str, Any] | None = None  # the same measures on replayed training laps
    training_laps: list[dict[str, Any]] = field(default_factory=list)


def slug(text: str) -> str:
    """A folder name for a group name ("with bias" -> "with_bias")."""
    return "".join(c if c.isalnum() else "_" for c in text.lower()).strip("_")


def make_jobs(
    out: Path,
    groups: dict[str, dict[str, Any]],
    seeds: Iterable[int],
    *,
    final_episodes: int = 0,
    training_laps: bool = False,
) -> list[Job]:
    """Every (group, seed) job: the group's experiment mapping with the seed set.

    ``run_dir`` is relative to ``out`` (``runs/<group>/seed_<seed>``), as ``sweep.json`` stores it,
    so a sweep folder can be moved or copied and re-analysed from anywhere. Two groups whose
    folder names would be the same (``Icarus`` and ``icarus``) are refused.
    """
    seeds = list(seeds)
    folders: dict[str, str] = {}
    for group in groups:
        other = folders.setdefault(slug(group) or "_", group)
        if other != group:
            raise UserError(
                f"{other!r} and {group!r} would share the run folder {RUNS_DIR}/{slug(group)}: rename one of them"
            )
    return [
        Job(
            group,
            seed,
            {**experiment, "seed": seed},
            str(Path(RUNS_DIR) / (slug(group) or "_") / f"seed_{seed}"),
            final_episodes,
            training_laps,
        )
        for group, experiment in groups.items()
        for seed in seeds
    ]


def run_job(job: Job) -> JobResult:
    """Train one job (in a worker) and, if asked, drive its final held-out laps.

    A run folder that already holds the run (a sweep resumed after a kill, or Ray retrying a job
    whose worker died) is resumed: from its newest checkpoint, or as it is when it has its final
    model. Its wall time is then not a measure of the whole run and is left out (None).
    """
    from lab.measure.evaluation import aggregate, evaluate
    from lab.run import seeding
    from lab.run.experiment import validate_experiment
    from lab.run.training import resume, train

    config = validate_experiment(job.experiment, check_env=False)
    resumed = RunFolder(job.run_dir).is_run()
    result = resume(Path(job.run_dir), progress=False) if resumed else train(config, Path(job.run_dir), progress=False)
    final, seeds, laps, traffic, training, training_laps = None, [], [], [], None, []
    if job.final_episodes:
        seeds = seeding.lap_seeds(job.seed, "final_evaluation", job.final_episodes)
        env = config.make_env()
        try:
            agent = config.algorithm.load(result.model_path, env, config.agent_config)
            summaries = evaluate(agent, env, seeds, traffic=traffic)
            final, laps = aggregate(summaries), [s.to_dict() for s in summaries]
            if job.training_laps:
                replayed = evaluate(agent, env, seeding.training_lap_seeds(job.seed, job.final_episodes))
                training, training_laps = aggregate(replayed), [s.to_dict() for s in replayed]
        finally:
            env.close()
    wall = None if resumed else result.wall_time_s
    return JobResult(
        job.group,
        job.seed,
        job.run_dir,
        wall,
        None if wall is None else (result.num_timesteps / wall if wall > 0 else float("nan")),
        final,
        seeds,
        laps,
        traffic,
        training,
        training_laps,
    )


def check_sweep_folder(out: Path, what: str, *, analysis: bool = False) -> None:
    """A one-line UserError for an ``--out`` that cannot hold a sweep: a file, a dangling link, a
    training run folder, or a folder with files that are not a sweep's (e.g. results without runs).
    ``analysis``: ``out`` receives only an analysis (``--reanalyse``), which replaces an earlier one."""
    out = check_folder_path(out, "--out")
    if RunFolder(out).is_run():
        raise UserError(f"--out {out} is a training run folder (it has {RunFolder.CONFIG}): choose another folder")
    is_sweep = (out / SWEEP_FILE).exists() or (out / RUNS_DIR).is_dir()
    if not analysis and out.is_dir() and any(out.iterdir()) and not is_sweep:
        raise UserError(f"--out {out} holds files that are not a {what}'s: choose another folder")


def _kept_results(jobs: list[Job], out: Path, what: str) -> tuple[dict[int, JobResult], list[JobResult]]:
    """The finished jobs a sweep already in ``out`` recorded (to resume it): the results in its
    ``sweep.json`` whose run folder is there, with the same settings as the job's; and the recorded
    results of jobs this sweep does not have (more seeds, another method), kept in the file as they are."""
    path = out / SWEEP_FILE
    if not path.exists():
        return {}, []
    recorded = {(r.group, r.seed): r for r in read_results(out, flag="--out")}
    index = {(job.group, job.seed): i for i, job in enumerate(jobs)}
    kept, others = {}, []
    for key, result in recorded.items():
        if key not in index:
            others.append(replace(result, run_dir=str(Path(result.run_dir).relative_to(out))))
            continue
        job = jobs[index[key]]
        run = RunFolder(out / job.run_dir)
        if not run.is_run():
            raise UserError(
                f"{out} holds the results of a {what} whose run folders are not there ({job.run_dir} is missing; "
                "committed results keep no run folders): it cannot be resumed; choose another --out"
            )
        kept[index[key]] = replace(result, run_dir=job.run_dir)
    for job in jobs:
        run = RunFolder(out / job.run_dir)
        if run.is_run() and not _same_settings(run, job):
            raise UserError(
                f"{out} holds another {what}: {run.config} has other settings than {job.group} seed {job.seed} "
                "here; choose another --out"
            )
    return kept, others


def _same_settings(run: RunFolder, job: Job) -> bool:
    """Whether a run folder was made with the job's settings: both validated, so a key added since
    the run (with its default) does not count as a change."""
    import yaml

    from lab.run.experiment import validate_experiment

    data = yaml.safe_load(run.config.read_text(encoding="utf-8"))
    wanted = yaml.safe_load(validate_experiment(job.experiment, check_env=False).to_yaml())
    if data == wanted:
        return True
    try:
        return yaml.safe_load(validate_experiment(data, check_env=False).to_yaml()) == wanted
    except ConfigError:  # a run from settings this version no longer accepts
        return False


def run_sweep(
    jobs: list[Job],
    out: Path,
    *,
    workers: int,
    what: str = "sweep",
    log: Log = default_log,
    backend: str = "process",
    address: str | None = None,
    progress: bool = False,
) -> list[JobResult]:
    """Run every job; the results in job order. ``UserError`` naming each failed job (the others kept).

    ``what`` names the sweep in messages ("comparison", "reproduction"); ``backend`` and
    ``address`` say where the jobs run (:func:`lab.run.backends.run_jobs`); ``progress`` draws a
    tqdm bar over the jobs. A sweep already in ``out`` is resumed: its finished jobs are kept and
    only the others run (a run a kill interrupted continues from its run folder). SIGINT or SIGTERM
    stops the workers; every job that finished is in ``sweep.json`` by then.
    """
    out = Path(out)
    check_sweep_folder(out, what)
    kept, others = _kept_results(jobs, out, what)
    out.mkdir(parents=True, exist_ok=True)
    results: dict[int, JobResult] = dict(kept)
    failures: list[str] = []
    todo = [i for i in range(len(jobs)) if i not in kept]
    if kept:
        log(f"resuming the {what} in {out}: {len(kept)} of {len(jobs)} runs already finished, {len(todo)} to run")
    bar = _bar(len(jobs), len(kept), progress)
    say = bar.write if bar is not None else log

    def finished(index: int, result: JobResult | None, error: str | None) -> None:
        job = jobs[todo[index]]
        if result is not None:
            results[todo[index]] = replace(result, run_dir=job.run_dir)  # relative to out, whatever the backend
            write_results(out, [results[i] for i in sorted(results)] + others)
            if bar is not None:
                bar.update(1)
            else:
                log(f"  {len(results) + len(failures)}/{len(jobs)} runs done ({job.group}, seed {job.seed})")
        else:
            failures.append(f"{job.group} seed {job.seed}: {error}")
            say(f"  {job.group} seed {job.seed} failed: {error}")

    # Absolute run folders: a worker does not run in this directory (a Ray worker on another node).
    sent = [replace(jobs[i], run_dir=str((out / jobs[i].run_dir).resolve())) for i in todo]
    try:
        run_jobs(run_job, sent, finished, workers=workers, backend=backend, address=address)
    except KeyboardInterrupt:
        say(
            f"interrupted: {len(results)} of {len(jobs)} runs finished, recorded in {out / SWEEP_FILE}; "
            "run the same command again to resume"
        )
        raise
    finally:
        if bar is not None:
            bar.close()
    if failures:
        raise UserError(
            f"{len(failures)} of {len(jobs)} runs failed ({'; '.join(failures)}); "
            f"the {len(results)} finished runs are kept in {out / RUNS_DIR} (run the same command again to retry)"
        )
    # sweep.json names the run folders relative to out; the caller reads them from here
    return [replace(results[i], run_dir=str(out / results[i].run_dir)) for i in range(len(jobs))]


def _bar(total: int, done: int, progress: bool):
    """A tqdm bar with an ETA over the jobs, or None (no ``progress``)."""
    if not progress:
        return None
    from tqdm import tqdm

    return tqdm(total=total, initial=done, unit="run", desc="runs", file=sys.stderr, dynamic_ncols=True)


def show_progress(flag: bool | None) -> bool:
    """``--progress``/``--no-progress`` as given, else a bar only when stderr is a terminal."""
    return sys.stderr.isatty() if flag is None else flag


def write_results(out: Path, results: list[JobResult]) -> None:
    atomic_write_text(Path(out) / SWEEP_FILE, json.dumps([asdict(r) for r in results], indent=1) + "\n")


def run_path(source: Path, run_dir: str) -> Path:
    """A run folder named in ``source``'s sweep.json, in ``source``.

    Stored paths are relative to the sweep folder (``runs/<group>/seed_<seed>``); older files stored
    them relative to the working directory of the run (``results/<folder>/runs/...``) or absolute:
    their part from ``runs/`` on is taken, in ``source``, so a moved or copied sweep is read from
    where it is now, never from where it was made.
    """
    parts = Path(run_dir).parts
    return Path(source).joinpath(*parts[_last(parts) :])


def _last(parts: tuple[str, ...]) -> int:
    """Index of the ``runs`` component that starts the run's own path (``runs/<group>/seed_<seed>``)."""
    for i in range(len(parts) - 3, -1, -1):
        if parts[i] == RUNS_DIR:
            return i
    return 0


def read_results(source: Path, *, flag: str = "--reanalyse") -> list[JobResult]:
    """The job results a sweep in ``source`` wrote, their run_dir paths in ``source`` (:func:`run_path`)."""
    source = check_folder_path(source, flag)
    path = source / SWEEP_FILE
    if not path.exists():
        raise UserError(f"{flag}: {path} does not exist; run the sweep first")
    try:
        rows = json.loads(path.read_text(encoding="utf-8"))
        results = [JobResult(**row) for row in rows]
    except (ValueError, TypeError, UnicodeDecodeError) as error:
        raise UserError(f"{flag}: {path} is not a sweep's results file: {error}") from None
    return [replace(r, run_dir=str(run_path(source, r.run_dir))) for r in results]


def check_complete(results: list[JobResult], expected: int, source: Path, log: Log) -> None:
    """Warn (through ``log``) when ``source``'s sweep.json holds fewer runs than the config asks."""
    if len(results) < expected:
        log(
            f"warning: {source / SWEEP_FILE} holds {len(results)} of the {expected} runs the config asks for "
            "(an interrupted sweep?): the table covers those only; resume it by re-running the sweep into "
            f"{source}"
        )


def write_outputs(out: Path, *, rows: list[dict], csv_name: str, summary: dict[str, Any], table: str) -> None:
    """The analysis of a sweep: per-run CSV, summary.json and table.md, each written atomically."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_csv(out / csv_name, rows)
    atomic_write_text(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    atomic_write_text(out / "table.md", table)
