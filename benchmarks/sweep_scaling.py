"""Sweep scaling: the same small comparison with 1 and 2 workers on each backend (process pool, Ray).

Reports, per backend and worker count, the wall time of the sweep's jobs, jobs/s and the speed-up
of 2 workers over 1 (2 workers on 2 cores: ideally 2x); Ray's start-up (a local instance) apart
from the jobs; and Ray's fixed overhead per job: ``noop_jobs`` empty jobs one at a time through
:func:`lab.run.backends.run_jobs` on Ray, against the same calls in this process. From these and the
per-run training times of the committed comparisons it prints the paper estimate of the wall time
of a 100-seed x 5-method x 3-preset study on N machines. The jobs are the sweep engine's own
(:func:`lab.run.sweep.run_job`: train, final laps), so the figures include process start-up and imports.

    python benchmarks/sweep_scaling.py [--seeds 6] [--budget 6000] [--out results/benchmarks/sweep_scaling]

Writes OUT/scaling.json and OUT/scaling.png. The machine's load average is recorded beside the
figures: on a shared machine the speed-up measures the cores this run got, not the code.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _noop(job: int) -> int:
    return job


def sweep_jobs(out: Path, seeds: int, budget: int):
    from lab.run.experiment import load_experiment_data
    from lab.run.sweep import make_jobs

    experiment = load_experiment_data(ROOT / "configs" / "accel.yaml")
    experiment.update(
        budget={"timesteps": budget},
        evaluation={"interval": budget, "episodes": 1},
        output={"checkpoint_interval": 0, "plot": False},
    )
    return make_jobs(out, {"icarus": experiment}, range(seeds), final_episodes=1)


def time_sweep(backend: str, workers: int, seeds: int, budget: int) -> dict:
    import ray

    from lab.run.backends import init_ray
    from lab.run.sweep import run_sweep

    startup = 0.0
    if backend == "ray":
        t0 = time.perf_counter()
        init_ray(workers=workers, address=None)
        ray.get(ray.remote(_noop).remote(0))  # the first task starts a worker process
        startup = time.perf_counter() - t0
    with tempfile.TemporaryDirectory() as tmp:
        jobs = sweep_jobs(Path(tmp), seeds, budget)
        t0 = time.perf_counter()
        results = run_sweep(jobs, Path(tmp), workers=workers, backend=backend, log=lambda line: None)
        wall = time.perf_counter() - t0
    if backend == "ray":
        ray.shutdown()
    return {
        "backend": backend,
        "workers": workers,
        "jobs": len(jobs),
        "wall_s": wall,
        "jobs_per_s": len(jobs) / wall,
        "startup_s": startup,
        "train_s_per_job": sum(r.wall_time_s for r in results) / len(results),
    }


def ray_overhead_per_job(jobs: int) -> dict:
    """Seconds per empty job on Ray (one in flight at a time) minus the same calls in this process."""
    import ray

    from lab.run.backends import init_ray, run_jobs

    init_ray(workers=1, address=None)
    ray.get(ray.remote(_noop).remote(0))
    done: list[int] = []
    t0 = time.perf_counter()
    run_jobs(_noop, list(range(jobs)), lambda i, r, e: done.append(i), workers=1, backend="ray")
    on_ray = (time.perf_counter() - t0) / jobs
    t0 = time.perf_counter()
    run_jobs(_noop, list(range(jobs)), lambda i, r, e: done.append(i), workers=1, backend="process")
    local = (time.perf_counter() - t0) / jobs
    ray.shutdown()
    return {"jobs": jobs, "ray_s_per_job": on_ray, "in_process_s_per_job": local, "overhead_s": on_ray - local}


def study_estimate(speedup_2: float) -> dict:
    """Wall time of 100 seeds x 5 methods x 3 traffic presets on N two-core machines, from the
    multilane comparison's per-run training times (results/compare_multilane/summary.json)."""
    summary = json.loads((ROOT / "results" / "compare_multilane" / "summary.json").read_text())
    per_seed = sum(entry["wall_time_s"]["mean"] for entry in summary["methods"].values())
    runs = 100 * len(summary["methods"]) * 3
    cpu_s = per_seed * 100 * 3
    efficiency = min(speedup_2 / 2, 1.0)  # measured: how much of the second core a second worker gets
    return {
        "methods": list(summary["methods"]),
        "runs": runs,
        "train_s_per_seed_all_methods": per_seed,
        "cpu_hours": cpu_s / 3600,
        "efficiency_per_core": efficiency,
        "wall_hours_on": {n: cpu_s / (2 * n * efficiency) / 3600 for n in (1, 4, 16)},
        "wall_hours_linear": {n: cpu_s / (2 * n) / 3600 for n in (1, 4, 16)},
    }


def plot(rows: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    labels = [f"{r['backend']}\n{r['workers']} worker{'s' if r['workers'] > 1 else ''}" for r in rows]
    ax.bar(labels, [r["jobs_per_s"] for r in rows], color=["C0", "C0", "C1", "C1"][: len(rows)])
    for i, r in enumerate(rows):
        ax.text(i, r["jobs_per_s"], f"{r['jobs_per_s']:.2f}", ha="center", va="bottom")
    ax.set_ylabel("jobs/s (Icarus runs on pharos-accel-v0)")
    ax.set_title("Sweep throughput by backend and workers")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=6, help="jobs per sweep (default: %(default)s)")
    parser.add_argument("--budget", type=int, default=6000, help="real steps per job (default: %(default)s)")
    parser.add_argument("--noop-jobs", type=int, default=100, help="empty jobs for Ray's overhead (default: 100)")
    parser.add_argument("--out", type=Path, default=ROOT / "runs" / "benchmarks" / "sweep_scaling")
    args = parser.parse_args()
    load_before = os.getloadavg()
    rows = [time_sweep(b, w, args.seeds, args.budget) for b in ("process", "ray") for w in (1, 2)]
    overhead = ray_overhead_per_job(args.noop_jobs)
    speedups = {
        b: next(r["wall_s"] for r in rows if r["backend"] == b and r["workers"] == 1)
        / next(r["wall_s"] for r in rows if r["backend"] == b and r["workers"] == 2)
        for b in ("process", "ray")
    }
    estimate = study_estimate(speedups["process"])
    result = {
        "seeds": args.seeds,
        "budget": args.budget,
        "cpus": os.cpu_count(),
        "load_average_before_after": [load_before[0], os.getloadavg()[0]],
        "sweeps": rows,
        "speedup_2_over_1": speedups,
        "ray_overhead": overhead,
        "study_estimate": estimate,
    }
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "scaling.json").write_text(json.dumps(result, indent=2) + "\n")
    plot(rows, args.out / "scaling.png")
    for r in rows:
        print(
            f"{r['backend']:>7} {r['workers']} worker(s): {r['jobs']} jobs in {r['wall_s']:.1f} s = "
            f"{r['jobs_per_s']:.3f} jobs/s (training {r['train_s_per_job']:.1f} s/job; "
            f"Ray start-up {r['startup_s']:.1f} s)"
        )
    print(f"speed-up 2 over 1 worker: process {speedups['process']:.2f}x, ray {speedups['ray']:.2f}x")
    print(
        f"Ray overhead per job: {1000 * overhead['overhead_s']:.1f} ms "
        f"({1000 * overhead['ray_s_per_job']:.1f} ms per empty job on Ray, one at a time)"
    )
    print(
        f"study estimate: {estimate['runs']} runs, {estimate['cpu_hours']:.1f} CPU-hours; wall on N two-core "
        f"machines at the measured {estimate['efficiency_per_core']:.2f} of a core per worker: "
        + ", ".join(f"N={n}: {h:.2f} h" for n, h in estimate["wall_hours_on"].items())
        + "; at linear scaling: "
        + ", ".join(f"N={n}: {h:.2f} h" for n, h in estimate["wall_hours_linear"].items())
    )
    print(f"load average before/after: {load_before[0]:.1f} / {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    shutil.rmtree(args.out / "runs", ignore_errors=True)


if __name__ == "__main__":
    main()
