"""``icarus tune``: an Optuna study over an experiment's hyperparameters, resumable, on any backend.

A tune file is an experiment file (``base:`` and all) plus two sections::

    base: dqn_accel.yaml
    budget: {timesteps: 20000}           # the step budget of every trial (and every seed of it)
    evaluation: {interval: 500, episodes: 1}
    search:                              # dotted key -> range, any key of the experiment
      agent.learning_rate: {low: 1.0e-4, high: 3.0e-3, log: true}
      agent.target_update_interval: {low: 50, high: 2000, log: true}   # two ints: an int range
      agent.train_freq: {choices: [1, 4]}
    tune: {trials: 12, seeds: 1}         # TuneSection below; every key optional

Every trial trains the experiment with the sampled values on ``seeds`` seeds (``first_seed`` on,
default 1000: apart from the comparisons' seeds 0..N, so a tuned method is not tested on the laps
it was tuned on) and scores each run by greedy laps on the run's ``tuning`` stream
(:mod:`lab.run.seeding`), not its ``final_evaluation`` stream that comparisons measure on. The
objective (minimised) is the mean over those laps of the lap time, an unfinished lap counting at
the env's ``max_lap_time_s``, plus ``collision_penalty_s`` per collision and
``violation_penalty`` seconds per second above the speed limit (and, on a street,
``rule_violation_penalty_s`` per traffic-rule violation); with ``curve_weight`` w > 0 it is
``(1 - w)`` times that plus ``w`` times the mean lap time of the run's in-training evaluations
(held-out laps too, the ``evaluation`` stream), so that a method is also tuned for how soon it
drives well, the quantity "steps to good driving" of a comparison measures. It is not the episode return: on
these tasks the return (progress minus penalties) ranks runs that never finish a lap close to
ones that drive well, while the lap time is what the comparison reports.

Pruning (Optuna's ``MedianPruner`` by default) sees the in-training greedy evaluations
(``evaluation.interval``): after each, the mean evaluation lap time (unfinished at the limit) is
reported at the trial's step count (seed k's steps offset by k budgets, so every trial reports at
the same steps), and a trial worse than the median of earlier trials at that step stops.

The study lives in ``storage``: by default an SQLite file ``DIR/study.db``, so re-running the same
command with the same ``--out`` adds ``--trials`` more trials to the same study (TPE then samples
from everything seen so far); any Optuna RDB URL (``postgresql://...``) shares one study between
machines. Parallel trials use Optuna's own distributed pattern: ``workers`` optimisation workers,
each a job of :mod:`lab.run.backends` (processes or Ray tasks) running ``study.optimize`` against the
shared storage. The sampler's random state is reset before every trial from ``sampler_seed`` and
the trial's number (which the storage hands out once), so workers, and several ``icarus tune``
processes on one study, never repeat each other's draws. A trial that raises is recorded as FAIL
and the worker goes on; a trial whose process was killed is marked FAIL by the next ``icarus tune``
on the study (same host: its process is gone; another host: Optuna's heartbeat, ``GRACE_S``).
That pattern, rather than Ray Tune's ``OptunaSearch``, keeps one source of truth
(the storage) whatever the backend, resumes and shares studies across machines with no Ray-side
state, and needs only Ray core, not ``ray[tune]`` and its dependencies.

Outputs in DIR: ``best.yaml`` (a complete experiment file with the best trial's values, accepted
by ``icarus train``), ``trials.csv``, ``summary.json``, ``optimization_history.png`` and
``param_importances.png`` (Optuna's PED-ANOVA importances: no scikit-learn needed).
"""

from __future__ import annotations

import json
import math
import os
import socket
import sys
import warnings
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import Field, model_validator
from stable_baselines3.common.callbacks import BaseCallback

from icarus_common.atomic import atomic_write_csv, atomic_write_text
from icarus_common.errors import ConfigError, UserError, validate_model
from lab.run import seeding
from lab.run.experiment import StrictModel, detached, load_experiment_data, validate_experiment
from lab.run.run_folder import check_folder_path
from lab.run.sweep import Log, default_log

STUDY_FILE = "study.db"
#: complete trials below which parameter importances are flagged as meaningless
MIN_TRIALS_FOR_IMPORTANCES = 3
TRIALS_DIR = "runs"  # results/*/runs/ is not committed (.gitignore)


class SearchRange(StrictModel):
    """One searched key: a numeric range (``low``/``high``, ``log``, ``step``) or ``choices``.

    Two whole numbers as ``low`` and ``high`` make an integer range (``trial.suggest_int``).
    """

    low: float | int | None = None
    high: float | int | None = None
    log: bool = Field(False, description="sample on a log scale (learning rates, intervals)")
    step: float | int | None = Field(None, gt=0, description="grid step of the range")
    choices: list[Any] | None = Field(None, min_length=1, description="categorical values (numbers, strings, bools)")

    @model_validator(mode="after")
    def _range_or_choices(self) -> SearchRange:
        if self.choices is not None:
            if self.low is not None or self.high is not None or self.log or self.step is not None:
                raise ValueError("give either choices or low/high (with log, step), not both")
            bad = [c for c in self.choices if not isinstance(c, (bool, int, float, str)) and c is not None]
            if bad:
                raise ValueError(f"choices must be numbers, strings, booleans or null, got {bad[0]!r}")
            return self
        if self.low is None or self.high is None:
            raise ValueError("give low and high, or choices")
        if not self.low < self.high:
            raise ValueError(f"low ({self.low}) must be below high ({self.high})")
        if self.log and self.low <= 0:
            raise ValueError(f"a log range needs low > 0, got {self.low}")
        if self.log and self.step is not None:
            raise ValueError("log and step cannot be combined (Optuna)")
        return self

    @property
    def is_int(self) -> bool:
        return self.choices is None and all(type(v) is int for v in (self.low, self.high))

    def suggest(self, trial, name: str) -> Any:
        if self.choices is not None:
            return trial.suggest_categorical(name, self.choices)
        if self.is_int:
            return trial.suggest_int(name, self.low, self.high, step=int(self.step or 1), log=self.log)
        return trial.suggest_float(name, float(self.low), float(self.high), step=self.step, log=self.log)

    def examples(self) -> list[Any]:
        """The values at the edges of the range, or every choice: each is checked against the
        experiment's schema before any trial runs, so that no trial fails on a value of the range."""
        if self.choices is not None:
            return list(self.choices)
        return [self.low, self.high]


class TuneSection(StrictModel):
    """How the study runs; every default is Optuna's unless its description says otherwise."""

    trials: int = Field(12, gt=0, description="trials added per run of icarus tune (chosen here: a ~25-minute study)")
    seeds: int = Field(1, gt=0, description="training runs per trial, seeds first_seed .. first_seed + seeds - 1")
    first_seed: int = Field(1000, ge=0, description="chosen here: apart from the comparisons' seeds 0..N")
    final_episodes: int = Field(3, gt=0, description="greedy laps on the tuning stream that score a run")
    sampler: Literal["tpe", "random"] = Field("tpe", description="Optuna's TPESampler (its default) or RandomSampler")
    startup_trials: int = Field(
        10, ge=0, description="random trials before TPE models the results (TPESampler's n_startup_trials)"
    )
    sampler_seed: int = Field(
        0, ge=0, description="seed of the sampler; each trial's draws are seeded from it and the trial's number"
    )
    pruner: Literal["median", "none"] = Field("median", description="Optuna's MedianPruner, or no pruning")
    prune_startup_trials: int = Field(5, ge=0, description="trials before any is pruned (MedianPruner's 5)")
    prune_warmup_fraction: float = Field(
        0.25,
        ge=0,
        le=1,
        description="no pruning in a trial's first fraction of its budget (chosen here: DQN explores then)",
    )
    collision_penalty_s: float = Field(60.0, ge=0, description="objective seconds added per collision (chosen here)")
    violation_penalty: float = Field(
        5.0, ge=0, description="objective seconds added per second above the speed limit (chosen here)"
    )
    rule_violation_penalty_s: float = Field(
        0.0,
        ge=0,
        le=1e6,
        description="objective seconds added per traffic-rule violation on a street (0: not scored, as every "
        "study before the street ones; the street studies use 60, the collision penalty)",
    )
    curve_weight: float = Field(
        0.0,
        ge=0,
        le=1,
        description="weight of the learning curve in the objective: (1 - w) x final laps score + w x mean "
        "in-training evaluation lap time; 0 scores the final driving only, > 0 also how soon it came",
    )
    workers: int = Field(1, gt=0, description="optimisation workers at once (processes or Ray tasks)")
    storage: str | None = Field(None, description="Optuna RDB URL; default sqlite:///DIR/study.db")
    study_name: str | None = Field(None, description="default: the experiment's name")


@dataclass(frozen=True)
class TuneSpec:
    """A loaded tune file: the experiment mapping (search and tune removed), ranges, settings."""

    experiment: dict[str, Any]
    search: dict[str, SearchRange]
    tune: TuneSection
    source: str

    @property
    def study_name(self) -> str:
        return self.tune.study_name or str(self.experiment["name"])

    @property
    def budget_steps(self) -> int:
        return int(self.experiment["budget"]["timesteps"])


def set_path(data: dict[str, Any], key: str, value: Any) -> dict[str, Any]:
    """A copy of ``data`` with the dotted ``key`` set to ``value`` (a number in the path indexes a list)."""
    data = detached(data)
    parts = key.split(".")
    node: Any = data
    for part in parts[:-1]:
        index: Any = int(part) if isinstance(node, list) else part
        if isinstance(node, dict) and node.get(index) is None:
            node[index] = {}
        node = node[index]
    node[int(parts[-1]) if isinstance(node, list) else parts[-1]] = value
    return data


def load_tune_spec(path: Path, updates: dict[str, Any] | None = None) -> TuneSpec:
    """Read and check a tune file: the experiment, every searched key (set to a value of its range and
    validated), the tune section with ``updates`` (command-line values) applied."""
    source = str(path)
    data = load_experiment_data(path)
    if not isinstance(data, dict):
        raise ConfigError("a tune file is a mapping of sections", source=source)
    data = dict(data)
    raw_search = data.pop("search", None)
    raw_tune = data.pop("tune", None) or {}
    if not isinstance(raw_search, dict) or not raw_search:
        raise ConfigError(
            "missing or empty: name the keys to tune, e.g. 'agent.alpha: {low: 0.05, high: 1}'",
            key="search",
            source=source,
        )
    if not isinstance(raw_tune, dict):
        raise ConfigError("must be a mapping", key="tune", source=source)
    tune = validate_model(TuneSection, {**raw_tune, **(updates or {})}, source=source, prefix="tune")
    search = {}
    for key, spec in raw_search.items():
        if not isinstance(key, str) or not key or key.startswith(".") or key.endswith("."):
            raise ConfigError(
                f"a searched key is a dotted path like agent.alpha, got {key!r}", key="search", source=source
            )
        search[key] = validate_model(SearchRange, spec, source=source, prefix=f"search.{key}")
    config = validate_experiment(data, source=source)
    if config.budget.timesteps is None:
        raise ConfigError(
            "tuning needs budget.timesteps: every trial gets the same step budget", key="budget.laps", source=source
        )
    if not config.evaluation.interval and tune.pruner != "none":
        raise ConfigError(
            "pruning needs in-training evaluations: set evaluation.interval, or tune.pruner: none",
            key="evaluation.interval",
            source=source,
        )
    for key, spec in search.items():
        if key.split(".")[0] in ("search", "tune", "seed", "name", "budget", "output"):
            raise ConfigError(
                "is not a hyperparameter (the study sets seeds, budget and folders)", key=f"search.{key}", source=source
            )
        for value in spec.examples():
            try:
                validate_experiment(
                    set_path(data, key, value),
                    source=f"{source} [search.{key} = {value!r}]",
                    check_env=key.startswith("env."),
                )
            except (KeyError, IndexError, TypeError):
                raise ConfigError("is not a key of the experiment", key=f"search.{key}", source=source) from None
    return TuneSpec(data, search, tune, source)


def default_storage(out: Path) -> str:
    return f"sqlite:///{(Path(out) / STUDY_FILE).resolve()}"


#: seconds between a running trial's heartbeats, and after which a silent one is failed (another host's)
HEARTBEAT_S, GRACE_S = 60, 300


def _storage(url: str):
    import optuna

    engine = {"connect_args": {"timeout": 120}} if url.startswith("sqlite") else {}
    warnings.filterwarnings("ignore", message=".*heartbeat_interval.*", category=optuna.exceptions.ExperimentalWarning)
    # Two workers writing one SQLite file wait for its lock instead of failing at once; a trial whose
    # process stopped sending heartbeats (killed on another host) is failed by the next trial to start.
    return optuna.storages.RDBStorage(url, engine_kwargs=engine, heartbeat_interval=HEARTBEAT_S, grace_period=GRACE_S)


def check_storage(url: str) -> None:
    """A one-line UserError for a ``--storage`` that is no database URL Optuna can open."""
    if not url.strip():
        raise UserError("--storage is empty: give an RDB URL (sqlite:///PATH, postgresql://...) or leave it out")
    try:
        from sqlalchemy.engine import make_url

        parsed = make_url(url)
    except Exception as error:  # sqlalchemy's ArgumentError, ValueError
        raise UserError(f"--storage {url!r} is not a database URL ({error})") from None
    if parsed.get_backend_name() == "sqlite" and parsed.database not in (None, "", ":memory:"):
        path = Path(parsed.database)
        if path.is_dir():
            raise UserError(f"--storage {url!r}: {path} is a folder, not a database file")
        if not path.parent.is_dir():
            raise UserError(f"--storage {url!r}: the folder {path.parent} does not exist")


def _sampler(tune: TuneSection, seed: int):
    import optuna

    if tune.sampler == "random":
        inner = optuna.samplers.RandomSampler(seed=seed)
    else:
        inner = optuna.samplers.TPESampler(n_startup_trials=tune.startup_trials, seed=seed)
    return trial_seeded(inner, seed)


def trial_seeded(inner, seed: int):
    """``inner`` with its random state reset before each trial from ``(seed, trial number)``.

    The storage hands out trial numbers, unique across every process of a study, so two workers
    or two ``icarus tune`` processes sharing one study never draw the same random values, and a
    trial's draws do not depend on which worker runs it (TPE's model still sees every finished trial).
    """
    import optuna

    class TrialSeededSampler(optuna.samplers.BaseSampler):
        def __init__(self) -> None:
            self.inner, self.seed = inner, seed

        def before_trial(self, study, trial) -> None:
            state = int(np.random.SeedSequence([self.seed, trial.number]).generate_state(1)[0])
            for sampler in (self.inner, getattr(self.inner, "_random_sampler", None)):
                if sampler is not None and hasattr(sampler, "_rng"):
                    sampler._rng.rng.seed(state)
            self.inner.before_trial(study, trial)

        def infer_relative_search_space(self, study, trial):
            return self.inner.infer_relative_search_space(study, trial)

        def sample_relative(self, study, trial, search_space):
            return self.inner.sample_relative(study, trial, search_space)

        def sample_independent(self, study, trial, param_name, param_distribution):
            return self.inner.sample_independent(study, trial, param_name, param_distribution)

        def after_trial(self, study, trial, state, values) -> None:
            self.inner.after_trial(study, trial, state, values)

        def reseed_rng(self) -> None:
            self.inner.reseed_rng()

    return TrialSeededSampler()


def _pruner(tune: TuneSection, budget: int):
    import optuna

    if tune.pruner == "none":
        return optuna.pruners.NopPruner()
    return optuna.pruners.MedianPruner(
        n_startup_trials=tune.prune_startup_trials, n_warmup_steps=int(tune.prune_warmup_fraction * budget)
    )


def open_study(spec: TuneSpec, storage: str, *, sampler_seed: int, create: bool = False):
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    kwargs = {
        "study_name": spec.study_name,
        "storage": _storage(storage),
        "sampler": _sampler(spec.tune, sampler_seed),
        "pruner": _pruner(spec.tune, spec.budget_steps),
    }
    if create:
        return optuna.create_study(direction="minimize", load_if_exists=True, **kwargs)
    return optuna.load_study(**kwargs)


def _create_study(spec: TuneSpec, storage: str):
    """The study (created or resumed); a one-line UserError when the storage cannot be opened."""
    check_storage(storage)
    try:
        return open_study(spec, storage, sampler_seed=spec.tune.sampler_seed, create=True)
    except UserError:
        raise
    except Exception as error:  # sqlalchemy: driver not installed, not a database, no such host
        line = str(error).splitlines()[0] if str(error) else type(error).__name__
        raise UserError(f"--storage {storage!r}: cannot open the study's database: {line[:200]}") from None


# --- one trial -----------------------------------------------------------------------------------


def lap_score(summaries, *, lap_limit: float, tune: TuneSection) -> float:
    """The objective of one run: mean over laps of the lap time (unfinished at ``lap_limit``) plus the
    collision, speed-limit and (on a street) traffic-rule penalties."""
    per_lap = [
        (s.lap_time_s if s.lap_time_s is not None else lap_limit)
        + tune.collision_penalty_s * s.collisions
        + tune.violation_penalty * s.time_above_limit_s
        + tune.rule_violation_penalty_s * (s.violations or 0)
        for s in summaries
    ]
    return float(np.mean(per_lap))


def curve_score(evaluations: Path, lap_limit: float) -> float:
    """Mean lap time over a run's in-training evaluations (unfinished at ``lap_limit``): the area under
    its learning curve, lower when good driving came sooner and held."""
    with np.load(evaluations) as data:
        laps = data["lap_times"].astype(float)
    return float(np.mean(np.where(np.isnan(laps), lap_limit, laps)))


class PruningCallback(BaseCallback):
    """After each in-training evaluation, report its mean lap time to the trial; stop a pruned trial.

    Runs after the run folder's EvaluationCallback (extra callbacks come last), so the evaluation
    of this step is already in ``evaluations.npz``.
    """

    def __init__(self, trial, evaluations: Path, interval: int, *, offset: int, lap_limit: float) -> None:
        super().__init__()
        self.trial, self.evaluations, self.interval = trial, Path(evaluations), interval
        self.offset, self.lap_limit = offset, lap_limit
        self.pruned = False

    def _on_step(self) -> bool:
        if self.model.num_timesteps % self.interval or not self.evaluations.exists():
            return True
        with np.load(self.evaluations) as data:
            laps = data["lap_times"][-1].astype(float)
        value = float(np.mean(np.where(np.isnan(laps), self.lap_limit, laps)))
        self.trial.report(value, self.offset + int(self.model.num_timesteps))
        if self.trial.should_prune():
            self.pruned = True
            return False
        return True


def run_trial(trial, spec: TuneSpec, out: Path) -> float:
    """Train and score the trial's values on every seed; ``optuna.TrialPruned`` if the pruner stops it."""
    import optuna

    from lab.measure.evaluation import evaluate
    from lab.run.training import train

    trial.set_user_attr("worker", f"{socket.gethostname()}:{os.getpid()}")  # a killed trial is failed later
    params = {key: rng.suggest(trial, key) for key, rng in spec.search.items()}
    data = spec.experiment
    for key, value in params.items():
        data = set_path(data, key, value)
    data = set_path(data, "output", {**data.get("output", {}), "checkpoint_interval": 0, "plot": False})
    scores = []
    for k in range(spec.tune.seeds):
        seed = spec.tune.first_seed + k
        config = validate_experiment(set_path(data, "seed", seed), source=f"trial {trial.number}", check_env=False)
        env = config.make_env()
        try:
            lap_limit = float(getattr(env.unwrapped, "max_lap_time_s", math.inf))
            run_dir = Path(out) / TRIALS_DIR / f"trial_{trial.number:04d}" / f"seed_{seed}"
            callbacks = []
            if config.evaluation.interval:
                callbacks.append(
                    PruningCallback(
                        trial,
                        run_dir / "evaluations.npz",
                        config.evaluation.interval,
                        offset=k * spec.budget_steps,
                        lap_limit=lap_limit,
                    )
                )
            result = train(config, run_dir, progress=False, extra_callbacks=callbacks)
            if callbacks and callbacks[0].pruned:
                trial.set_user_attr("scores", scores)
                raise optuna.TrialPruned(f"pruned at seed {seed}, step {result.num_timesteps}")
            agent = config.algorithm.load(result.model_path, env, config.agent_config)
            laps = evaluate(agent, env, seeding.lap_seeds(seed, "tuning", spec.tune.final_episodes))
        finally:
            env.close()
        score = lap_score(laps, lap_limit=lap_limit, tune=spec.tune)
        if spec.tune.curve_weight:
            w = spec.tune.curve_weight
            score = (1 - w) * score + w * curve_score(run_dir / "evaluations.npz", lap_limit)
        scores.append(score)
        trial.set_user_attr("scores", scores)
    return float(np.mean(scores))


# --- the study ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class TuneWorker:
    """One optimisation worker: ``trials`` trials of the study in ``storage`` (a backend job)."""

    spec: TuneSpec
    storage: str
    out: str
    trials: int
    sampler_seed: int


def optimize_worker(worker: TuneWorker) -> int:
    """Run the worker's trials against the shared storage; the number of trials it ran.

    A trial that raises is recorded as FAIL (its error in the trial's ``error`` attribute) and the
    worker goes on with the next; each finished trial is one line on stderr.
    """
    import optuna

    warnings.filterwarnings("ignore", module="optuna")
    study = open_study(worker.spec, worker.storage, sampler_seed=worker.sampler_seed)
    optuna.logging.set_verbosity(optuna.logging.ERROR)  # the worker's own line per trial says what failed
    ran: list[int] = []

    def objective(trial) -> float:
        try:
            return run_trial(trial, worker.spec, Path(worker.out))
        except optuna.TrialPruned:
            raise
        except Exception as error:
            from lab.run.backends import describe

            trial.set_user_attr("error", describe(error))
            raise

    def finished(study, trial) -> None:
        ran.append(trial.number)
        default_log(trial_line(trial, worker.spec))

    study.optimize(objective, n_trials=worker.trials, catch=(Exception,), callbacks=[finished])
    return len(ran)


def trial_line(trial, spec: TuneSpec) -> str:
    """``  trial 3: COMPLETE 61.250 (agent.alpha=0.31, ...)``, or its error."""
    params = ", ".join(f"{k}={_short(v)}" for k, v in trial.params.items())
    if trial.state.name == "COMPLETE":
        return f"  trial {trial.number}: COMPLETE, objective {trial.value:.3f} ({params})"
    if trial.state.name == "FAIL":
        return f"  trial {trial.number}: FAIL ({params}): {trial.user_attrs.get('error', 'no error recorded')}"
    return f"  trial {trial.number}: {trial.state.name} at step {trial.last_step} ({params})"


def _short(value: Any) -> str:
    return f"{value:.4g}" if isinstance(value, float) else str(value)


def fail_dead_trials(study) -> list[int]:
    """Mark FAIL the RUNNING trials whose worker process (on this host) is gone: a killed trial
    would stay RUNNING forever. Trials of other hosts are failed by the heartbeat (:data:`GRACE_S`)."""
    import optuna

    host = socket.gethostname()
    failed = []
    for trial in study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,)):
        worker_host, _, pid = str(trial.user_attrs.get("worker", "")).rpartition(":")
        if worker_host != host or not pid.isdigit() or _alive(int(pid)):
            continue
        study._storage.set_trial_user_attr(trial._trial_id, "error", "its worker process ended mid-trial")
        study._storage.set_trial_state_values(trial._trial_id, state=optuna.trial.TrialState.FAIL)
        failed.append(trial.number)
    return failed


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def tune(
    spec: TuneSpec,
    out: Path,
    *,
    backend: str = "process",
    address: str | None = None,
    log: Log = default_log,
    progress: bool = False,
) -> dict[str, Any]:
    """Add ``spec.tune.trials`` trials to the study (created or resumed) and write the outputs to ``out``."""
    from lab.run.backends import run_jobs

    out = check_folder_path(out, "--out")
    out = out.resolve() if backend == "ray" else out
    storage = spec.tune.storage if spec.tune.storage is not None else default_storage(out)
    _check_out_is_this_study(spec, out, storage)
    if spec.tune.storage is not None:  # a storage of its own: opened before anything is made
        study = _create_study(spec, storage)
        out.mkdir(parents=True, exist_ok=True)
    else:
        out.mkdir(parents=True, exist_ok=True)
        study = _create_study(spec, storage)
    failed = fail_dead_trials(study)
    if failed:
        log(f"trials {', '.join(map(str, failed))} were killed mid-trial (their worker is gone): marked FAIL")
    done_before = len(study.trials)
    workers = min(spec.tune.workers, spec.tune.trials)
    shares = [spec.tune.trials // workers + (i < spec.tune.trials % workers) for i in range(workers)]
    # Every worker the same sampler seed: the draws are seeded per trial number (trial_seeded).
    jobs = [TuneWorker(spec, storage, str(out), n, spec.tune.sampler_seed) for n in shares]
    log(
        f"study {spec.study_name!r} in {storage}: {done_before} trials so far, adding {spec.tune.trials} "
        f"({spec.tune.seeds} seed(s) x {spec.budget_steps} steps each) on {workers} worker(s), {backend} backend"
    )
    failures = []

    def finished(index: int, ran: int | None, error: str | None) -> None:
        if error is not None:
            failures.append(f"worker {index}: {error}")
            log(f"  worker {index} failed: {error}")
        elif workers > 1:
            log(f"  worker {index} finished its {ran} trial(s)")

    with _trial_bar(study, done_before, spec.tune.trials, progress):
        run_jobs(optimize_worker, jobs, finished, workers=workers, backend=backend, address=address)
    study = open_study(spec, storage, sampler_seed=spec.tune.sampler_seed)
    summary = write_outputs(spec, study, out, log=log)
    if failures:
        raise UserError(
            f"{len(failures)} tuning worker(s) failed ({'; '.join(failures)}); the finished trials are "
            f"kept in {storage}"
        )
    return summary


def _check_out_is_this_study(spec: TuneSpec, out: Path, storage: str) -> None:
    """Refuse an ``--out`` that holds another study's trial folders (their numbers would collide)."""
    from lab.run.run_folder import RunFolder

    if RunFolder(out).is_run():
        raise UserError(f"--out {out} is a training run folder: choose another folder for the study")
    if not (out / TRIALS_DIR).is_dir() or not any((out / TRIALS_DIR).iterdir()):
        return
    import optuna

    check_storage(storage)
    try:
        names = [s.study_name for s in optuna.study.get_all_study_summaries(_storage(storage))]
    except Exception:  # an unreadable storage is reported by _create_study
        return
    if spec.study_name not in names:
        raise UserError(
            f"--out {out} holds the trials of another study ({out / TRIALS_DIR}; study "
            f"{spec.study_name!r} is not in {storage}): choose another --out for a new study"
        )


@contextmanager
def _trial_bar(study, done: int, trials: int, progress: bool):
    """A tqdm bar with an ETA over the trials being added, updated from the storage (any worker's)."""
    if not progress:
        yield
        return
    import threading

    from tqdm import tqdm

    bar = tqdm(total=done + trials, initial=done, unit="trial", desc="trials", file=sys.stderr, dynamic_ncols=True)
    stop = threading.Event()

    def poll() -> None:
        import optuna

        finished = (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED, optuna.trial.TrialState.FAIL)
        while not stop.wait(2.0):
            try:
                count = len(study.get_trials(deepcopy=False, states=finished))
            except Exception:  # a busy SQLite file: try again at the next tick
                continue
            bar.update(max(0, min(count, done + trials) - bar.n))

    thread = threading.Thread(target=poll, daemon=True)
    thread.start()
    try:
        yield
    finally:
        stop.set()
        thread.join()
        bar.close()


def write_outputs(spec: TuneSpec, study, out: Path, *, log: Log = default_log) -> dict[str, Any]:
    """best.yaml, trials.csv, summary.json and the two figures, from the study as stored."""
    import optuna

    complete = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    rows = [
        {
            "number": t.number,
            "state": t.state.name,
            "value": t.value,
            **{f"params_{k}": t.params.get(k) for k in spec.search},
            "last_step": t.last_step,
            "scores": " ".join(f"{s:.3f}" for s in t.user_attrs.get("scores", [])),
            "duration_s": t.duration.total_seconds() if t.duration is not None else None,
        }
        for t in study.trials
    ]
    atomic_write_csv(out / "trials.csv", rows)
    if not complete:
        raise UserError(f"no trial of study {spec.study_name!r} completed (all pruned or failed): no best.yaml")
    best = study.best_trial
    data = spec.experiment
    for key, value in best.params.items():
        data = set_path(data, key, value)
    data = set_path(data, "name", f"{spec.experiment['name']}_tuned")
    config = validate_experiment(data, source=f"{out / 'best.yaml'}", check_env=False)
    header = (
        f"# The best of {len(study.trials)} trials ({len(complete)} complete) of the Optuna study "
        f"{spec.study_name!r}\n# (tune file {spec.source}): trial {best.number}, objective {best.value:.3f} s "
        "(lab/experiments/tuning.py).\n"
        f"# Searched: {', '.join(spec.search)}.\n"
        f"#   icarus train {out / 'best.yaml'}\n"
    )
    atomic_write_text(out / "best.yaml", header + config.to_yaml())
    summary = {
        "study_name": spec.study_name,
        "source": spec.source,
        "trials": len(study.trials),
        "states": {s: sum(t.state.name == s for t in study.trials) for s in ("COMPLETE", "PRUNED", "FAIL", "RUNNING")},
        "best_trial": best.number,
        "best_value": best.value,
        "best_params": best.params,
        "budget_timesteps": spec.budget_steps,
        "seeds_per_trial": spec.tune.seeds,
        "tune": spec.tune.model_dump(),
    }
    atomic_write_text(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    summary["figures"] = _plots(study, out)
    if len(complete) < MIN_TRIALS_FOR_IMPORTANCES:
        log(
            f"warning: {len(complete)} complete trial(s): parameter importances from fewer than "
            f"{MIN_TRIALS_FOR_IMPORTANCES} trials mean nothing"
            + (" (param_importances.png drawn all the same)" if "param_importances.png" in summary["figures"] else "")
        )
    return summary


def _plots(study, out: Path) -> list[str]:
    """Optuna's matplotlib optimisation history and parameter importances (the latter needs 2+ trials)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import optuna
    from optuna.visualization import matplotlib as oplt

    written = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        ax = oplt.plot_optimization_history(study)
        ax.figure.set_size_inches(8, 5)
        ax.figure.tight_layout()
        ax.figure.savefig(out / "optimization_history.png", dpi=100)
        plt.close(ax.figure)
        written.append("optimization_history.png")
        complete = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
        if len(complete) >= 2 and len(study.best_trial.params) >= 1:
            try:
                ax = oplt.plot_param_importances(study, evaluator=optuna.importance.PedAnovaImportanceEvaluator())
            except (ValueError, RuntimeError, ZeroDivisionError):  # too few distinct trials to rank anything
                return written
            ax.figure.set_size_inches(8, 5)
            ax.figure.tight_layout()
            ax.figure.savefig(out / "param_importances.png", dpi=100)
            plt.close(ax.figure)
            written.append("param_importances.png")
    return written


def tune_out(spec: TuneSpec) -> Path:
    """The default ``--out``: under runs/ like a training run (results/ holds committed studies)."""
    return Path("runs") / "tune" / spec.study_name
