"""Where the jobs of a sweep (and the workers of a tuning study) run: a local process pool or Ray.

Both backends take the same list of picklable, self-contained jobs and one module-level function
to call on each, and report every job as it finishes (``on_done(index, result, error)``), so the
engine above them (:mod:`lab.run.sweep`, :mod:`lab.experiments.tuning`) is the same whatever runs the jobs. A job
carries its whole experiment and its seed, so its numbers do not depend on the backend, the worker
count or the order in which jobs finish (tested: Ray with 2 workers against the process pool).

* ``process`` (the default, nothing to install): ``workers`` spawned processes
  (``concurrent.futures.ProcessPoolExecutor``); ``workers=1`` runs the jobs in this process.
* ``ray``: each job is a Ray task (``ray.remote``, one CPU each). Without ``address`` a local Ray
  instance with ``workers`` CPUs is started (about 5 s); with ``address`` (``auto``, or
  ``HOST:6379`` of a ``ray start --head``) the driver joins that cluster. ``workers`` is the most
  jobs in flight at once on either backend, so on a cluster set ``--workers`` to its CPU count.
  A worker process that dies (OOM killer, a node lost) is retried by Ray (``max_retries``); an
  exception raised by the job itself (a bad config) is not retried: it is that job's error.

Ray is an optional dependency (``pip install icarus-rl[ray]``); it is imported only here, only
for ``--backend ray``. Relative paths in a job are made absolute before it is sent: Ray workers do
not share the driver's working directory on a cluster (there they must also see the same
filesystem, e.g. NFS; docs/scale.md).
"""

from __future__ import annotations

import multiprocessing
import os
import sys
import traceback
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Any

from icarus_common.errors import UserError

BACKENDS = ("process", "ray")

#: Ray re-runs a task whose worker process died this many times (not a task that raised)
RAY_MAX_RETRIES = 2

Done = Callable[[int, Any, "str | None"], None]


def describe(error: BaseException) -> str:
    """One line for a failed job: a UserError's message, else the exception and where it was raised."""
    if isinstance(error, UserError):
        return str(error)
    last = traceback.extract_tb(error.__traceback__)[-1:] if error.__traceback__ else []
    where = f" at {last[0].filename}:{last[0].lineno}" if last else ""
    return f"{type(error).__name__}: {error}{where}"


def check_backend(backend: str, address: str | None) -> None:
    """A one-line UserError for an unknown backend, ``--address`` without Ray, or Ray not installed."""
    if backend not in BACKENDS:
        raise UserError(f"--backend must be one of {', '.join(BACKENDS)}, got {backend!r}")
    if address is not None and backend != "ray":
        raise UserError("--address is for --backend ray (the address of a Ray cluster, or 'auto')")
    if backend == "ray":
        try:
            import ray  # noqa: F401
        except ImportError:
            raise UserError("--backend ray needs Ray: pip install 'icarus-rl[ray]'") from None


def run_jobs(
    fn: Callable[[Any], Any],
    jobs: Sequence[Any],
    on_done: Done,
    *,
    workers: int,
    backend: str = "process",
    address: str | None = None,
) -> None:
    """Call ``fn(job)`` for every job on ``backend``; ``on_done(index, result, None)`` or
    ``on_done(index, None, error_line)`` as each finishes. Never raises for a failing job."""
    check_backend(backend, address)
    if backend == "ray":
        _run_ray(fn, jobs, on_done, workers=workers, address=address)
    elif workers == 1:
        for index, job in enumerate(jobs):
            try:
                result = fn(job)
            except Exception as error:
                on_done(index, None, describe(error))
            else:
                on_done(index, result, None)
    else:
        context = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
            futures = {pool.submit(fn, job): index for index, job in enumerate(jobs)}
            for future in as_completed(futures):
                try:
                    result = future.result()
                except Exception as error:
                    on_done(futures[future], None, describe(error))
                else:
                    on_done(futures[future], result, None)


def init_ray(*, workers: int, address: str | None) -> None:
    """Join the cluster at ``address``, or start a local instance with ``workers`` CPUs (once).

    An instance already started in this process (a test fixture, a notebook) is reused as it is.
    Workers get this process's ``sys.path`` (``PYTHONPATH``), so they import the same code as the driver.
    """
    import ray

    if ray.is_initialized():
        return
    runtime_env = {"env_vars": {"PYTHONPATH": os.pathsep.join(p for p in sys.path if p)}}
    kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False, "runtime_env": runtime_env}
    try:
        if address is None:
            ray.init(num_cpus=workers, **kwargs)
        else:
            ray.init(address=address, **kwargs)
    except (ConnectionError, RuntimeError, ValueError) as error:
        where = address or "a local instance"
        raise UserError(f"--backend ray: cannot start or join Ray at {where}: {error}") from None


def _run_ray(fn, jobs, on_done: Done, *, workers: int, address: str | None) -> None:
    import ray

    init_ray(workers=workers, address=address)
    remote = ray.remote(num_cpus=1, max_retries=RAY_MAX_RETRIES, retry_exceptions=False)(fn)
    pending: dict[Any, int] = {}
    queue = list(enumerate(jobs))
    queue.reverse()
    while queue or pending:
        while queue and len(pending) < workers:  # at most `workers` jobs in flight, as the process pool
            index, job = queue.pop()
            pending[remote.remote(job)] = index
        ready, _ = ray.wait(list(pending), num_returns=1)
        for ref in ready:
            index = pending.pop(ref)
            try:
                result = ray.get(ref)
            except ray.exceptions.RayTaskError as error:
                cause = error.cause if isinstance(error.cause, BaseException) else error
                on_done(index, None, describe(cause))
            except ray.exceptions.RayError as error:  # worker died more than RAY_MAX_RETRIES times, node lost
                on_done(index, None, f"{type(error).__name__}: {str(error).splitlines()[0]}")
            else:
                on_done(index, result, None)


def add_backend_arguments(parser) -> None:
    """``--backend process|ray`` and ``--address ADDR`` on a command's argparse parser."""
    parser.add_argument(
        "--backend",
        choices=BACKENDS,
        default="process",
        help="where the jobs run: a local process pool, or Ray tasks (default: %(default)s)",
    )
    parser.add_argument(
        "--address",
        metavar="ADDR",
        help="with --backend ray: join this Ray cluster ('auto', or HOST:PORT of 'ray start --head'); "
        "without it a local Ray instance is started",
    )
