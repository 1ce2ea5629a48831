"""The one sweep engine under ``icarus compare`` and ``icarus reproduce``: jobs, workers, outputs.

A sweep is ``groups x seeds`` training runs (a group is a compared method or a reproduced
condition), each an ordinary experiment trained by :func:`lab.run.training.train` into its own run
folder ``OUT/runs/<group>/seed_<seed>``, optionally followed by greedy laps on the run's held-out
``final_evaluation`` stream (:mod:`lab.run.seeding`). Run ``i`` of every group has seed
``first_seed + i``, so groups are paired by seed. Jobs run on a backend (:mod:`lab.run.backends`: a
process pool of ``workers``, 1 running them in this process, or Ray tasks on a local instance or a
cluster); a job that fails is reported with its group and seed after the others have finished,
and the finished ones are kept. Every result is written to ``OUT/sweep.json`` as it
comes in, so a later ``--reanalyse OUT`` re-measures without training.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable, Iterable
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

from icarus_common.atomic import atomic_write_csv, atomic_write_text
from icarus_common.errors import UserError
from lab.run.backends import run_jobs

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
    wall_time_s: float
    steps_per_s: float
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
    """Every (group, seed) job: the group's experiment mapping with the seed set."""
    seeds = list(seeds)
    return [
        Job(
            group,
            seed,
            {**experiment, "seed": seed},
            str(Path(out) / RUNS_DIR / slug(group) / f"seed_{seed}"),
            final_episodes,
            training_laps,
        )
        for group, experiment in groups.items()
        for seed in seeds
    ]


def run_job(job: Job) -> JobResult:
    """Train one job (in a worker) and, if asked, drive its final held-out laps."""
    from lab.measure.evaluation import aggregate, evaluate
    from lab.run import seeding
    from lab.run.experiment import validate_experiment
    from lab.run.training import train

    config = validate_experiment(job.experiment, check_env=False)
    result = train(config, Path(job.run_dir), progress=False)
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
    wall = result.wall_time_s
    return JobResult(
        job.group,
        job.seed,
        job.run_dir,
        wall,
        result.num_timesteps / wall if wall > 0 else float("nan"),
        final,
        seeds,
        laps,
        traffic,
        training,
        training_laps,
    )


def run_sweep(
    jobs: list[Job],
    out: Path,
    *,
    workers: int,
    what: str = "sweep",
    log: Log = default_log,
    backend: str = "process",
    address: str | None = None,
) -> list[JobResult]:
    """Run every job; the results in job order. ``UserError`` naming each failed job (the others kept).

    ``what`` names the sweep in messages ("comparison", "reproduction"); ``backend`` and
    ``address`` say where the jobs run (:func:`lab.run.backends.run_jobs`).
    """
    out = Path(out)
    if (out / RUNS_DIR).exists():
        raise UserError(f"{out} already holds a {what}; choose another --out or remove it")
    out.mkdir(parents=True, exist_ok=True)
    results: dict[int, JobResult] = {}
    failures: list[str] = []

    def finished(index: int, result: JobResult | None, error: str | None) -> None:
        job = jobs[index]
        if result is not None:
            results[index] = replace(result, run_dir=job.run_dir)  # as the job named it, whatever the backend
            write_results(out, [results[i] for i in sorted(results)])
            log(f"  {len(results) + len(failures)}/{len(jobs)} runs done ({job.group}, seed {job.seed})")
        else:
            failures.append(f"{job.group} seed {job.seed}: {error}")
            log(f"  {job.group} seed {job.seed} failed: {error}")

    # Absolute run folders: a Ray worker (on another node, too) does not run in this directory.
    sent = [replace(job, run_dir=str(Path(job.run_dir).resolve())) for job in jobs] if backend == "ray" else jobs
    run_jobs(run_job, sent, finished, workers=workers, backend=backend, address=address)
    if failures:
        raise UserError(
            f"{len(failures)} of {len(jobs)} runs failed ({'; '.join(failures)}); "
            f"the {len(results)} finished runs are kept in {out / RUNS_DIR}"
        )
    return [results[i] for i in range(len(jobs))]


def write_results(out: Path, results: list[JobResult]) -> None:
    atomic_write_text(Path(out) / SWEEP_FILE, json.dumps([asdict(r) for r in results], indent=1) + "\n")


def read_results(source: Path) -> list[JobResult]:
    """The job results a finished sweep in ``source`` wrote (for ``--reanalyse``)."""
    path = Path(source) / SWEEP_FILE
    if not path.exists():
        raise UserError(f"--reanalyse: {path} does not exist; run the sweep first")
    try:
        return [JobResult(**row) for row in json.loads(path.read_text(encoding="utf-8"))]
    except (ValueError, TypeError) as error:
        raise UserError(f"--reanalyse: {path} is not a sweep's results file: {error}") from None


def write_outputs(out: Path, *, rows: list[dict], csv_name: str, summary: dict[str, Any], table: str) -> None:
    """The analysis of a sweep: per-run CSV, summary.json and table.md, each written atomically."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_csv(out / csv_name, rows)
    atomic_write_text(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    atomic_write_text(out / "table.md", table)
