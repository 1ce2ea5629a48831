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
from contextlib import contextmanager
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
    ``on_done(index, None, error_line)`` as each finishes. Never raises for a failing job.

    SIGINT or SIGTERM (a KeyboardInterrupt here, for both) stops it: jobs that finished by then
    are reported, the workers are stopped (none keeps training unrecorded), the jobs not started
    are dropped, and the KeyboardInterrupt goes on to the caller. Worker processes also end when
    this process dies (SIGKILL included: Linux's parent-death signal).
    """
    check_backend(backend, address)
    if not jobs:
        return
    with _sigterm_as_interrupt():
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
            _run_pool(fn, jobs, on_done, workers=min(workers, len(jobs)))


def _run_pool(fn, jobs, on_done: Done, *, workers: int) -> None:
    context = multiprocessing.get_context("spawn")
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=context, initializer=_die_with_parent)
    futures = {pool.submit(fn, job): index for index, job in enumerate(jobs)}
    reported: set[int] = set()

    def report(future) -> None:
        index = futures[future]
        reported.add(index)
        try:
            result = future.result()
        except Exception as error:
            on_done(index, None, describe(error))
        else:
            on_done(index, result, None)

    try:
        for future in as_completed(futures):
            report(future)
    except BaseException:
        _stop(pool)  # first: their jobs would go on training unrecorded
        for future in list(futures):  # then what finished meanwhile
            if futures[future] not in reported and future.done() and not future.cancelled():
                try:
                    future.result(timeout=0)
                except BaseException:
                    continue
                report(future)
        raise
    else:
        pool.shutdown(wait=True)


def _stop(pool: ProcessPoolExecutor) -> None:
    """Drop the jobs not started and terminate the pool's worker processes."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        if process.is_alive():
            process.terminate()
    for process in processes:
        process.join(30)


def _die_with_parent() -> None:
    """In a worker: be killed when the sweep's process dies (Linux ``PR_SET_PDEATHSIG``), so a
    SIGKILLed sweep leaves no worker training into its run folders."""
    if not sys.platform.startswith("linux"):
        return
    import ctypes
    import signal

    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, int(signal.SIGKILL))  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        return
    parent = multiprocessing.parent_process()
    if parent is not None and os.getppid() != parent.pid:  # the parent died before the signal was armed
        os._exit(1)


@contextmanager
def _sigterm_as_interrupt():
    """SIGTERM raises KeyboardInterrupt in this (main) thread while the jobs run, as SIGINT does."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def interrupt(signum, frame):
        raise KeyboardInterrupt(f"signal {signum}")

    previous = signal.signal(signal.SIGTERM, interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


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
    try:
        while queue or pending:
            while queue and len(pending) < workers:  # at most `workers` jobs in flight, as the process pool
                index, job = queue.pop()
                pending[remote.remote(job)] = index
            ready, _ = ray.wait(list(pending), num_returns=1)
            for ref in ready:
                _report_ray(ray, ref, pending.pop(ref), on_done)
    except BaseException:
        for ref in pending:  # stop the tasks in flight: none goes on training unrecorded
            ray.cancel(ref, force=True)
        raise


def _report_ray(ray, ref, index: int, on_done: Done) -> None:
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
