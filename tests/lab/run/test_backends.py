"""Backends of the sweep engine: the same numbers on Ray (2 workers) as in the process pool, and a
failing job reported with its method and seed while the others are kept, on both backends."""

import csv
from pathlib import Path

import pytest

from icarus_common.errors import UserError
from lab.cli import main
from lab.run.sweep import Job, make_jobs, read_results, run_sweep

ray = pytest.importorskip("ray")

ROOT = Path(__file__).resolve().parents[3]

TINY = f"""\
name: tiny_backends
env: {{id: pharos-accel-v0, config: {{}}}}
budget_timesteps: 400
seeds: 2
evaluation_interval: 200
final_episodes: 1
workers: 2
methods:
  icarus:
    experiment: {ROOT / "configs/accel.yaml"}
  dqn:
    experiment: {ROOT / "configs/dqn_accel.yaml"}
    set: [agent.learning_starts=50, "agent.policy_kwargs.net_arch=[16]"]
  rule_based:
    experiment: {ROOT / "configs/rule_based_accel.yaml"}
"""

#: columns that measure the machine, not the run
TIMING = ("wall_time_s", "steps_per_s")


@pytest.fixture(scope="module")
def local_ray():
    """One local Ray instance with 2 CPUs for this module (starting one costs ~5 s)."""
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield
    ray.shutdown()


def _rows(out: Path) -> list[dict]:
    with (out / "comparison.csv").open() as handle:
        rows = [{k: v for k, v in row.items() if k not in TIMING} for row in csv.DictReader(handle)]
    return sorted(rows, key=lambda row: (row["method"], row["seed"]))


def test_ray_with_two_workers_gives_the_process_pools_numbers(tmp_path, local_ray):
    path = tmp_path / "compare.yaml"
    path.write_text(TINY)
    outs = {}
    for backend in ("process", "ray"):
        outs[backend] = tmp_path / backend
        assert main(["compare", str(path), "--out", str(outs[backend]), "--backend", backend, "--workers", "2"]) == 0
    assert len(_rows(outs["process"])) == 6
    assert _rows(outs["ray"]) == _rows(outs["process"])
    # The runs are in the run folders as with the process pool, named relative as the jobs named them.
    for result in read_results(outs["ray"]):
        assert not Path(result.run_dir).is_absolute() or str(tmp_path) in result.run_dir
        assert (Path(result.run_dir) / "evaluations.npz").exists()


def _jobs_with_one_bad(out: Path) -> list[Job]:
    experiment = {
        "name": "x",
        "env": {"id": "pharos-accel-v0", "config": {}},
        "agent": {"algorithm": "rule_based"},
        "budget": {"timesteps": 200},
        "output": {"checkpoint_interval": 0, "plot": False},
    }
    good = make_jobs(out, {"rule_based": experiment}, [0, 1])
    bad = make_jobs(out, {"broken": {**experiment, "agent": {"algorithm": "rule_based", "gain": 1}}}, [7])
    return [good[0], *bad, good[1]]


@pytest.mark.parametrize("backend", ["process", "ray"])
def test_a_failing_job_is_named_by_method_and_seed_and_the_others_are_kept(tmp_path, backend, request):
    if backend == "ray":
        request.getfixturevalue("local_ray")
    out = tmp_path / "out"
    jobs = _jobs_with_one_bad(out)
    with pytest.raises(UserError) as raised:
        run_sweep(jobs, out, workers=1 if backend == "process" else 2, backend=backend, log=lambda line: None)
    message = str(raised.value)
    assert message.startswith("1 of 3 runs failed (broken seed 7: ")
    assert "agent.gain" in message and "the 2 finished runs are kept" in message
    assert sorted((r.group, r.seed) for r in read_results(out)) == [("rule_based", 0), ("rule_based", 1)]


def test_backend_flag_errors(tmp_path, capsys):
    path = tmp_path / "compare.yaml"
    path.write_text(TINY)
    assert main(["compare", str(path), "--address", "auto"]) == 2
    assert capsys.readouterr().err == (
        "icarus: error: --address is for --backend ray (the address of a Ray cluster, or 'auto')\n"
    )
    assert not (ROOT / "results" / "tiny_backends").exists()


def test_tune_on_ray_runs_two_workers_on_one_study(tmp_path, local_ray):
    pytest.importorskip("optuna")
    path = tmp_path / "tune.yaml"
    path.write_text(
        f"base: {ROOT / 'configs/accel.yaml'}\nname: tiny_ray_tune\nbudget: {{laps: null, timesteps: 300}}\n"
        "evaluation: {interval: 100, episodes: 1}\noutput: {checkpoint_interval: 0, plot: false}\n"
        "search:\n  agent.alpha: {low: 0.05, high: 1.0, log: true}\n"
        "tune: {trials: 3, workers: 2, final_episodes: 1}\n"
    )
    out = tmp_path / "study"
    assert main(["tune", str(path), "--out", str(out), "--backend", "ray"]) == 0
    with (out / "trials.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    assert sorted(int(row["number"]) for row in rows) == [0, 1, 2]
    assert {row["state"] for row in rows} == {"COMPLETE"}
    assert (out / "best.yaml").exists()
