"""``icarus train``: build the env and agent from a config, learn, and fill the run folder.

The same runner serves every algorithm (:mod:`lab.run.algorithms`): it wraps the env in SB3's Monitor,
hands the agent the run-folder callbacks and saves the final model. ``resume`` restarts from the
newest checkpoint: the logs are cut back to that step (:meth:`lab.run.run_folder.RunFolder.truncate_to_step`:
later rows are moved to ``discarded/``, nothing is deleted) and learning goes on with the step
count where the checkpoint left it. The env itself is not part of a checkpoint: a resumed run
starts a fresh lap, seeded from the run's ``resume`` stream (:mod:`lab.run.seeding`).

A run with its final model has finished: resuming it changes nothing (``TrainResult.complete``).
Giving it a larger budget (``--set budget.timesteps=N`` or ``budget.laps=N``, the only keys a
resume accepts, like rl-zoo3's ``--trained-agent``) extends it: the final model becomes the
checkpoint of its step count, the new budget is written to ``config.yaml`` (the old file goes to
``discarded/``) and the run continues as a killed one would.
"""

from __future__ import annotations

import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.monitor import Monitor

from icarus_common.atomic import atomic_write_text
from icarus_common.errors import UserError
from lab.measure.evaluation import load_agent
from lab.run import seeding
from lab.run.callbacks import (
    CheckpointCallback,
    EvaluationCallback,
    LapBudgetCallback,
    ProgressCallback,
    TrajectoryCallback,
    load_evaluations,
)
from lab.run.experiment import ExperimentConfig, build_agent, check_agent_builds, load_experiment_config
from lab.run.run_folder import RunFolder
from lab.run.trajectory_log import TrajectoryState, TrajectoryWriter, read_trajectory


@dataclass(frozen=True)
class TrainResult:
    run_dir: Path
    model_path: Path
    num_timesteps: int
    laps: int
    wall_time_s: float
    #: True when a resume found the run already at its budget and changed nothing
    complete: bool = False


#: the keys ``resume`` lets ``--set`` change: a run's budget, to extend it, and the address of a
#: remote env (where the env is served is not a learning setting: a restarted server may move)
EXTENDABLE_KEYS = ("budget.timesteps", "budget.laps", "env.kwargs.address")
BUDGET_KEYS = ("budget.timesteps", "budget.laps")


def train(
    config: ExperimentConfig,
    run_dir: Path | None = None,
    *,
    progress: bool = True,
    extra_callbacks: list[BaseCallback] | None = None,
    stream=None,
) -> TrainResult:
    """Train from scratch into ``run_dir``.

    Without ``run_dir`` the config's ``output.folder`` is used, numbered like rl-zoo3's log
    folders when it is taken (``runs/accel-0``, ``runs/accel-0_2``, ...); an explicit ``run_dir`` that
    already holds files is refused, so nothing is ever overwritten. ``extra_callbacks`` (SB3
    callbacks) run after the run-folder ones, e.g. to watch or stop a run from a library caller.
    """
    run = RunFolder(run_dir if run_dir is not None else _free_folder(config.run_folder()))
    _refuse_taken(run)
    check_agent_builds(config)
    with run.lock():
        _refuse_taken(run)  # another process may have started it meanwhile
        run.create(config.to_yaml())
        return _run(config, run, start=None, progress=progress, extra_callbacks=extra_callbacks, stream=stream)


def _refuse_taken(run: RunFolder) -> None:
    from lab.run.run_folder import check_folder_path

    check_folder_path(run.path, "run folder")
    if not run.is_empty():
        raise UserError(
            f"run folder {run.path} already exists and is not empty; "
            f"continue it with 'icarus train --resume {run.path}' or choose another --out"
        )


def _free_folder(folder: Path) -> Path:
    candidate, n = folder, 1
    while not RunFolder(candidate).is_empty():
        n += 1
        candidate = folder.with_name(f"{folder.name}_{n}")
    return candidate


def resume(
    run_dir: Path, overrides: list[str] | tuple[str, ...] = (), *, progress: bool = True, stream=None
) -> TrainResult:
    """Continue the run in ``run_dir`` from its newest checkpoint (from scratch if it has none).

    :param overrides: ``budget.timesteps=N`` or ``budget.laps=N`` (see :data:`EXTENDABLE_KEYS`) to
        extend the run to a new budget; any other key is refused.
    :return: with ``complete=True`` and nothing changed when the run already has its final model
        and has reached the (new) budget.
    """
    from lab.run.run_folder import check_folder_path

    run = RunFolder(check_folder_path(run_dir, "--resume"))
    if not run.is_run():
        raise UserError(f"{run.path} is not a run folder (no {run.CONFIG})")
    with run.lock():
        return _resume_locked(run, list(overrides), progress=progress, stream=stream)


def _resume_locked(run: RunFolder, overrides: list[str], *, progress: bool, stream) -> TrainResult:
    keys = [item.partition("=")[0].strip() for item in overrides]
    refused = [key for key in keys if key not in EXTENDABLE_KEYS]
    if refused:
        raise UserError(
            "--resume RUN takes no CONFIG, --seed, --out or --set: the run keeps its own config "
            f"(--set {refused[0]} refused; only --set budget.timesteps=N or budget.laps=N extends it, "
            "and env.kwargs.address=HOST:PORT moves a remote env)"
        )
    run.check_config_unchanged()
    # A switch between the two budget kinds: the other one is dropped (a budget is exactly one of them).
    if "budget.laps" in keys and "budget.timesteps" not in keys:
        overrides.append("budget.timesteps=null")
    elif "budget.timesteps" in keys and "budget.laps" not in keys:
        overrides.append("budget.laps=null")
    config = load_experiment_config(run.config, overrides if keys else ())
    suffix = config.algorithm.file_suffix
    final = run.model(suffix)
    if final.exists():
        steps, laps = _logged_progress(run)
        if steps == 0:
            raise UserError(
                f"{run.trajectory} logs no step, yet the run has its final model {final.name}: the log is "
                "damaged, so the step count to resume from is unknown; start a new run"
            )
        budget = config.budget
        reached = (steps >= budget.timesteps) if budget.timesteps is not None else (laps >= budget.laps)
        if reached:
            if any(key not in BUDGET_KEYS for key in keys):  # a new address: recorded, nothing to train
                _record_config(run, config)
            return TrainResult(run.path, final, steps, laps, 0.0, complete=True)
    if keys:
        _record_config(run, config)
    if final.exists():
        # Extending a finished run: its final model is the checkpoint of its last step from now on.
        checkpoint = run.checkpoint(steps, suffix)
        checkpoint.parent.mkdir(parents=True, exist_ok=True)
        target = run.discarded / f"model-final-at-step-{steps}{suffix}" if checkpoint.exists() else checkpoint
        target.parent.mkdir(parents=True, exist_ok=True)
        os.replace(final, target)
    found = run.latest_checkpoint(suffix)
    state = run.truncate_to_step(found[0] if found else 0)
    return _run(config, run, start=(found, state), progress=progress, extra_callbacks=None, stream=stream)


def _record_config(run: RunFolder, config: ExperimentConfig) -> None:
    """The new budget (or address) is the run's from now on; the previous config is kept aside.
    Written before anything is moved, so that a failed write (a full disk) leaves the run as it was."""
    previous = run.config.read_text(encoding="utf-8")
    atomic_write_text(
        run.discarded / f"config-before-extension-{len(list(run.discarded.glob('config-*')))}.yaml", previous
    )
    run.write_config(config.to_yaml())


def _logged_progress(run: RunFolder) -> tuple[int, int]:
    """(steps, finished laps) of a finished run, from its trajectory log (one row per real step)."""
    if not run.trajectory.exists() or run.trajectory.stat().st_size == 0:
        return 0, 0
    columns = read_trajectory(run.trajectory)
    if len(columns.get("step", ())) == 0:
        return 0, 0
    laps = int(np.sum((columns["terminated"] + columns["truncated"]) > 0))
    return int(columns["step"][-1]), laps


def _run(config: ExperimentConfig, run: RunFolder, *, start, progress, extra_callbacks, stream) -> TrainResult:
    try:
        return _learn(config, run, start=start, progress=progress, extra_callbacks=extra_callbacks, stream=stream)
    except ConnectionError as error:  # a remote env's server stopped or went away (RemoteConnectionError)
        raise UserError(
            f"the env connection was lost ({error}); the run is kept up to its last checkpoint: continue it with "
            f"'icarus train --resume {run.path}' (with --set env.kwargs.address=HOST:PORT if the server moved)"
        ) from None


def _learn(config: ExperimentConfig, run: RunFolder, *, start, progress, extra_callbacks, stream) -> TrainResult:
    stream = stream or sys.stderr
    algorithm = config.algorithm
    found, state = start if start is not None else (None, TrajectoryState())
    resuming = start is not None
    env = Monitor(
        config.make_env(),
        filename=str(run.monitor),
        override_existing=not (resuming and run.monitor.exists()),
    )
    if resuming and (started := run.monitor_start_time()) is not None:
        env.t_start = started  # monitor.csv's ``t`` keeps growing across resumes (SB3 sorts by it)
    eval_env = None
    try:
        if found is not None:
            agent = load_agent(config, found[1], env)
            # The env is not in the checkpoint: start it afresh, seeded from the run's resume stream
            # at the step reached, so a resumed run is reproducible too.
            env.reset(seed=seeding.lap_seed(config.seed, "resume", int(agent.num_timesteps)))
        else:
            agent = build_agent(config, env)
        done_steps = agent.num_timesteps if found is not None else 0
        writer = TrajectoryWriter(run.trajectory, state)
        callbacks: list[BaseCallback] = [TrajectoryCallback(writer)]
        if config.evaluation.interval:
            # Before the checkpoint of the same step: a kill right after that checkpoint must not
            # lose the evaluation, since a resume from it keeps only evaluations up to its step.
            eval_env = config.make_env()
            history = load_evaluations(run.evaluations, done_steps) if resuming and run.evaluations.exists() else None
            seeds = seeding.lap_seeds(config.seed, "evaluation", config.evaluation.episodes)
            callbacks.append(EvaluationCallback(eval_env, config.evaluation.interval, seeds, run.evaluations, history))
        if config.output.checkpoint_interval:
            callbacks.append(
                CheckpointCallback(run, config.output.checkpoint_interval, algorithm.file_suffix, writer.flush)
            )
        if config.budget.laps is not None:
            # No step budget: the lap callback stops learn() (hence no step-fraction schedules, see
            # Algorithm.needs_timestep_budget).
            total_steps = sys.maxsize // 2
            work_left = state.completed_laps < config.budget.laps
            callbacks.append(LapBudgetCallback(config.budget.laps, state.completed_laps))
            if progress:
                callbacks.append(ProgressCallback(config.budget.laps, "lap", state.completed_laps, stream=stream))
        else:
            total_steps = config.budget.timesteps - done_steps
            work_left = total_steps > 0
            if progress:
                callbacks.append(ProgressCallback(config.budget.timesteps, "step", done_steps, stream=stream))
        callbacks += extra_callbacks or []
        t0 = time.perf_counter()
        if work_left:
            agent.learn(total_steps, callback=CallbackList(callbacks), reset_num_timesteps=not resuming)
        writer.close()
        wall = time.perf_counter() - t0
        model_path = run.save_agent(agent, run.model(algorithm.file_suffix))
        if config.output.plot:
            from lab.measure.plots import plot_run_figures

            plot_run_figures(run.path)
        return TrainResult(run.path, model_path, int(agent.num_timesteps), writer.state.completed_laps, wall)
    finally:
        env.close()
        if eval_env is not None:
            eval_env.close()
