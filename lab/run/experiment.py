"""Experiment files: YAML -> validated, typed :class:`ExperimentConfig` -> constructors.

One file describes one experiment::

    base: accel.yaml                 # optional: start from another file (relative to this one)
    name: accel                      # names the run folder
    env:                             # any registered gymnasium id and its config dict
      id: pharos-accel-v0
      config: {}
    agent:                           # `algorithm` picks the agent; the rest are its keywords
      algorithm: icarus
      alpha: 0.5
    budget: {laps: 6}                # or {timesteps: 20000}
    seed: 0
    evaluation: {interval: 0, episodes: 10}
    output: {folder: 'runs/{name}-{seed}', checkpoint_interval: 2000}

Validation happens on load, all of it: an unknown key, a wrong type or an out-of-range value is a
:class:`~icarus_common.errors.ConfigError` naming the file and the key path (``agent.alpha``). The env's
own config is checked by building the env once, so a typo in ``env.config`` fails at load time,
not an hour into training. ``--set key.path=value`` overrides are applied to the parsed file before
validation, so they are checked the same way; a number in the path indexes a list
(``agent.layers.0.learner.alpha=0.3``).

``base: FILE`` makes a file a delta of another: the base is read first (its own ``base`` too),
then this file's mappings are merged into it key by key, any other value (a list, a number)
replacing the base's; a mapping with whole-number keys changes items of a list
(``layers: {0: {applicability: always}}``). ``configs/accel_bias.yaml`` is ``configs/accel.yaml``
plus a few lines.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import gymnasium as gym
from pydantic import BaseModel, Field, PrivateAttr, model_validator

from icarus_common.errors import ConfigError, StrictModel, UserError, short_repr, validate_model
from lab.run.algorithms import Algorithm, get_algorithm
from lab.run.yaml_io import dump_yaml, load_yaml_file, parse_scalar

#: the key that names the file an experiment file extends
BASE_KEY = "base"


class EnvSection(StrictModel):
    id: str = Field("pharos-accel-v0", description="registered gymnasium id")
    config: dict[str, Any] = Field(
        default_factory=dict, description="the env's config dict (highway-env style); checked by the env"
    )
    kwargs: dict[str, Any] = Field(
        default_factory=dict,
        description="other keyword arguments of gym.make, e.g. address and token for pharos-remote-v0",
    )


class BudgetSection(StrictModel):
    """How long training runs: real environment steps, or completed laps (episodes)."""

    timesteps: int | None = Field(None, gt=0)
    laps: int | None = Field(None, gt=0)

    @model_validator(mode="after")
    def _exactly_one(self) -> BudgetSection:
        if (self.timesteps is None) == (self.laps is None):
            raise ValueError("give exactly one of budget.timesteps or budget.laps")
        return self


class EvaluationSection(StrictModel):
    """Greedy evaluation episodes during training, written to evaluations.npz (SB3's keys)."""

    interval: int = Field(0, ge=0, description="real steps between evaluations; 0 turns them off")
    # 10 laps: the standard error of the mean lap time is 1.2 s (2%) on pharos-multilane-v1 and 3.0 s
    # (5%: half the laps have a slow leader) on pharos-accel-v1, by benchmarks/lap_time_se.py
    # (results/benchmarks/lap_time_se/). On the v0 tasks every lap is the same lap and 1 is exact: their files say 1.
    episodes: int = Field(
        10,
        gt=0,
        description="greedy laps per evaluation (10: lap-time SE 1.2 s on multilane-v1, benchmarks/lap_time_se.py)",
    )


class OutputSection(StrictModel):
    folder: str = Field(
        "runs/{name}-{seed}",
        description="run folder; {name} and {seed} are filled in (the seed in the name, so runs/accel-3 is seed 3)",
    )
    checkpoint_interval: int = Field(
        2000, ge=0, description="real steps between checkpoints; 0 keeps only the final model"
    )
    plot: bool = Field(True, description="write the speed-versus-distance figure at the end")


class ExperimentConfig(StrictModel):
    name: str = Field(..., min_length=1)
    env: EnvSection = EnvSection()
    agent: dict[str, Any] = Field(..., description="algorithm: NAME plus that agent's keywords")
    budget: BudgetSection
    seed: int = Field(0, ge=0)
    evaluation: EvaluationSection = EvaluationSection()
    output: OutputSection = OutputSection()

    _agent_config: BaseModel | None = PrivateAttr(None)
    _source: str | None = PrivateAttr(None)
    #: True once the agent was built on the env (validate_experiment with check_env): no second check
    _agent_checked: bool = PrivateAttr(False)

    @property
    def algorithm(self) -> Algorithm:
        return get_algorithm(self.agent["algorithm"], source=self._source)

    @property
    def agent_config(self) -> BaseModel:
        """The agent section as the algorithm's own typed config object."""
        assert self._agent_config is not None, "use load_experiment_config / validate_experiment"
        return self._agent_config

    def run_folder(self) -> Path:
        """The folder ``output.folder`` names, with ``{name}`` and ``{seed}`` filled in (checked:
        :func:`lab.run.run_folder.format_folder`)."""
        from lab.run.run_folder import format_folder

        return format_folder(self.output.folder, name=self.name, seed=self.seed)

    def to_dict(self) -> dict[str, Any]:
        """The resolved config, every default filled in; reloads to an equal config."""
        data = self.model_dump(mode="json")
        data["agent"] = {"algorithm": self.agent["algorithm"], **self.agent_config.model_dump(mode="json")}
        return data

    def to_yaml(self) -> str:
        return dump_yaml(self.to_dict())

    def make_env(self, **kwargs) -> gym.Env:
        return make_env(self.env.id, self.env.config, source=self._source, **self.env.kwargs, **kwargs)


def make_env(env_id: str, config: Mapping[str, Any], /, *, source: str | None = None, **kwargs) -> gym.Env:
    """``gym.make`` with the project's envs registered and config errors reported as ConfigError."""
    import envs  # noqa: F401 - registers the Pharos/R ids

    try:
        spec = gym.spec(env_id)
    except gym.error.Error as error:
        raise ConfigError(str(error), key="env.id", source=source) from None
    extra = {"config": dict(config)} if config else {}
    if config and "config" not in _entry_point_parameters(spec):
        raise ConfigError(f"{env_id} takes no config dict; leave env.config empty", key="env.config", source=source)
    try:
        return gym.make(env_id, **extra, **kwargs)
    except ConfigError as error:  # the env's own config error: its key is under env.config
        raise error.within("env.config", source) from None
    except (ValueError, TypeError) as error:
        raise ConfigError(str(error), key="env.config", source=source) from None
    except Exception as error:
        from pharos_remote.errors import RemoteEnvError

        if isinstance(error, (OSError, RemoteEnvError)):  # a remote env's server unreachable or refusing
            raise ConfigError(str(error), key="env", source=source) from None
        raise


def _entry_point_parameters(spec) -> set[str]:
    import inspect

    entry = spec.entry_point
    if isinstance(entry, str):
        module_name, attribute = entry.split(":")
        import importlib

        entry = getattr(importlib.import_module(module_name), attribute)
    try:
        parameters = set(inspect.signature(entry).parameters)
    except (TypeError, ValueError):
        return set()
    return parameters | set(spec.kwargs)


def apply_overrides(data: dict[str, Any], overrides: Iterable[str], *, source: str | None = None) -> dict[str, Any]:
    """Apply ``KEY.PATH=VALUE`` strings (values read as YAML scalars) to a copy of ``data``.

    A path part that is a whole number indexes a list (an existing item: lists do not grow).
    """
    data = detached(data)
    for item in overrides:
        key, sep, raw = item.partition("=")
        key = key.strip()
        if not sep or not key or any(not part for part in key.split(".")):
            raise ConfigError(f"--set takes KEY.PATH=VALUE, got {short_repr(item)}", source=source)
        parts = key.split(".")
        node: Any = data
        for depth, part in enumerate(parts):
            where = ".".join(parts[:depth])
            last = depth == len(parts) - 1
            if isinstance(node, list):
                if not part.isdigit() or int(part) >= len(node):
                    raise ConfigError(
                        f"cannot set {key}: {where} is a list of {len(node)} items; index it with 0..{len(node) - 1}",
                        key=key,
                        source="--set",
                    )
                index: Any = int(part)
            elif isinstance(node, dict):
                index = part
            else:
                raise ConfigError(
                    f"cannot set {key}: {where} is a {type(node).__name__}, not a mapping", key=key, source="--set"
                )
            if last:
                node[index] = parse_scalar(raw)
            else:
                if isinstance(node, dict) and node.get(index) is None:
                    node[index] = {}
                node = node[index]
    return data


def merge(base: Any, delta: Any, *, where: str = "", source: str | None = None) -> Any:
    """``delta`` over ``base``: mappings merge key by key, anything else replaces.

    A mapping whose keys are all whole numbers merges into a list item by item
    (``layers: {0: {applicability: always}}`` changes the first layer only).
    """
    if isinstance(base, dict) and isinstance(delta, dict):
        merged = dict(base)
        for key, value in delta.items():
            path = f"{where}.{key}" if where else str(key)
            merged[key] = merge(base[key], value, where=path, source=source) if key in base else detached(value)
        return merged
    if isinstance(base, list) and isinstance(delta, dict) and delta and all(type(k) is int for k in delta):
        merged = list(base)
        for index, value in delta.items():
            if not 0 <= index < len(base):
                raise ConfigError(
                    f"index {index} is outside the base's list of {len(base)} items", key=where, source=source
                )
            merged[index] = merge(base[index], value, where=f"{where}.{index}", source=source)
        return merged
    return detached(delta)


def detached(value: Any) -> Any:
    """A copy of parsed YAML in which nothing is shared: a YAML alias (``*learner``) becomes its own
    copy, so changing one place (``--set agent.layers.1.learner.alpha``) never changes another."""
    if isinstance(value, dict):
        return {key: detached(item) for key, item in value.items()}
    if isinstance(value, list):
        return [detached(item) for item in value]
    return value


def load_experiment_data(path: str | Path, *, _chain: tuple[Path, ...] = ()) -> Any:
    """A parsed experiment file with its ``base`` chain resolved (the ``base`` key removed)."""
    path = Path(path)
    resolved = path.resolve()
    if resolved in _chain:
        cycle = " -> ".join(str(p) for p in (*_chain, resolved))
        raise ConfigError(f"base files form a cycle: {cycle}", key=BASE_KEY, source=str(_chain[0]))
    data = load_yaml_file(path)
    if data is None:
        raise ConfigError("the file is empty", source=str(path))
    if not isinstance(data, dict) or BASE_KEY not in data:
        return data
    data = dict(data)
    base_name = data.pop(BASE_KEY)
    if not isinstance(base_name, str) or not base_name:
        raise ConfigError(f"must name a file, got {short_repr(base_name)}", key=BASE_KEY, source=str(path))
    base = load_experiment_data(path.parent / base_name, _chain=(*_chain, resolved))
    if not isinstance(base, dict):
        raise ConfigError("must be a mapping of sections", source=str(path.parent / base_name))
    return merge(base, data, source=str(path))


def validate_experiment(data: Any, *, source: str | None = None, check_env: bool = True) -> ExperimentConfig:
    """Validate a parsed experiment mapping in full (see the module docstring)."""
    if not isinstance(data, dict):
        raise ConfigError(f"an experiment file is a mapping of sections, got {type(data).__name__}", source=source)
    config = validate_model(ExperimentConfig, data, source=source)
    config._source = source
    agent = dict(config.agent)
    name = agent.pop("algorithm", None)
    if name is None:
        raise ConfigError("is missing; e.g. 'algorithm: icarus'", key="agent.algorithm", source=source)
    if not isinstance(name, str):
        raise ConfigError(f"must be a string, got {short_repr(name)}", key="agent.algorithm", source=source)
    algorithm = get_algorithm(name, source=source)
    config._agent_config = validate_model(algorithm.config_model, agent, source=source, prefix="agent")
    if algorithm.needs_timestep_budget and config.budget.timesteps is None:
        raise ConfigError(
            f"{name} needs budget.timesteps, not budget.laps: its schedules (exploration) are "
            "fractions of the step budget",
            key="budget.laps",
            source=source,
        )
    if check_env:
        env = config.make_env()
        try:
            if algorithm.built_at_load:
                build_agent(config, env)
                config._agent_checked = True
        finally:
            env.close()
    return config


def build_agent(config: ExperimentConfig, env: gym.Env):
    """``algorithm.build`` from the validated agent config (nothing is validated again), with what
    only the agent can check against the env (its discretiser's percepts, its Q-table's size, the
    spaces it can drive) as one ConfigError: ``agent.discretizer`` when the bins are at fault, else
    ``agent``."""
    try:
        return config.algorithm.build(config.agent_config, env, config.seed)
    except ConfigError as error:
        raise (error if error.source is not None else error.within(source=config._source)) from None
    except UserError:
        raise
    except (ValueError, TypeError, OverflowError, KeyError) as error:
        text = str(error) if not isinstance(error, KeyError) else f"unknown name {short_repr(error.args[0])}"
        key = "agent.discretizer" if "discretizer" in text or text.startswith(("a Q-table", "a Box")) else "agent"
        raise ConfigError(text, key=key, source=config._source) from None
    except MemoryError:
        raise ConfigError(
            "the agent does not fit in memory; use fewer discretiser bins", key="agent", source=config._source
        ) from None


def check_agent_builds(config: ExperimentConfig) -> None:
    """Build the agent once on a throw-away env (unless loading did), so that an agent that cannot
    drive the env is a one-line config error before any run folder exists."""
    if config._agent_checked:
        return
    env = config.make_env()
    try:
        build_agent(config, env)
    finally:
        env.close()
    config._agent_checked = True


def load_experiment_config(
    path: str | Path, overrides: Iterable[str] = (), *, check_env: bool = True
) -> ExperimentConfig:
    """Read (with its ``base`` chain), override and validate an experiment file."""
    source = str(path)
    data = load_experiment_data(path)
    if isinstance(data, dict):
        data = apply_overrides(data, overrides, source=source)
    return validate_experiment(data, source=source, check_env=check_env)
