"""Module types a stack's ``layers`` can name in ``type``, and the fields every layer has.

Adding a module type is one :func:`register_module_type` call with a :class:`ModuleType`: its
layer config model (a :class:`LayerConfig` subclass), how to build its learner on a
:class:`~subsumption.percept_view.PerceptView`, and how to save and restore it. Registered here:

* ``icarus``: an :class:`~icarus.agent.Icarus` learner (``learner:`` holds its keywords, as the
  ``agent`` section of an Icarus experiment) with its own ``reward:``
  (:class:`~subsumption.module_rewards.ModuleRewardConfig`);
* ``safety_brake``: a hand-written, non-learning longitudinal layer. It commands
  ``acceleration_ftps2`` (default -20 ft/s^2, the hardest braking in the command set) whenever it
  applies, except at a standstill, where it commands 0 (the filter would drop the braking and
  charge a penalty). Give it an applicability such as ``{percept: gap_ahead, below: 25}`` and
  place it above the acceleration module, which it then suppresses.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator

from envs.commands import ACCELERATIONS_FTPS2
from icarus.agent import Icarus
from icarus.config import IcarusConfig
from subsumption.applicability import ALWAYS, ConditionConfig
from subsumption.module_rewards import ModuleRewardConfig
from subsumption.percept_view import PerceptView, check_percept_name


class LayerConfig(BaseModel):
    """Fields of every layer: which module, on which channel, reading which percepts, when."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: str = Field(..., min_length=1, description="unique within the stack")
    type: str = Field(..., description="a registered module type (subsumption.layers.MODULE_TYPES)")
    channel: Literal["longitudinal", "lateral"] = Field(
        ..., description="longitudinal: the 7 accelerations; lateral: keep/left/right"
    )
    percepts: list[str] = Field(..., min_length=1, description="the env percepts the module reads (a subset)")
    applicability: ConditionConfig = Field(ALWAYS, description="when the module claims its channel")

    @field_validator("percepts")
    @classmethod
    def _known_unique(cls, value: list[str]) -> list[str]:
        for name in value:
            check_percept_name(name)
        if len(set(value)) != len(value):
            raise ValueError(f"a percept is listed twice: {value}")
        return value


class IcarusLayerConfig(LayerConfig):
    """``type: icarus``: a learning module."""

    type: Literal["icarus"] = "icarus"
    learner: IcarusConfig = Field(
        default_factory=IcarusConfig,
        description="Icarus keywords (icarus.config); discretizer defaults to the stack's bins",
    )
    reward: ModuleRewardConfig = Field(
        default_factory=ModuleRewardConfig, description="the module's own reward from info"
    )
    terminal_on_exit: bool = Field(
        False,
        description="true: the module's episode ends when it stops applying (the transition into a situation where "
        "it does not apply is terminal for its learner, so no value of a state it does not drive leaks in; its "
        "subtask ends there, Mahadevan & Connell 1991). false: the env's terminated only (the stack as before)",
    )


class SafetyBrakeLayerConfig(LayerConfig):
    """``type: safety_brake``: the hand-written braking layer (see the module docstring)."""

    type: Literal["safety_brake"] = "safety_brake"
    channel: Literal["longitudinal"] = "longitudinal"
    percepts: list[str] = Field(["speed", "gap_ahead"], min_length=1, description="must include speed")
    acceleration_ftps2: float = Field(
        -20.0, description="the braking command (default: the hardest deceleration, paper section 3)"
    )

    @field_validator("acceleration_ftps2")
    @classmethod
    def _in_command_set(cls, value: float) -> float:
        if value not in ACCELERATIONS_FTPS2:
            raise ValueError(f"must be one of {list(ACCELERATIONS_FTPS2)}, got {value}")
        return value

    @field_validator("percepts")
    @classmethod
    def _reads_speed(cls, value: list[str]) -> list[str]:
        if "speed" not in value:
            raise ValueError("a safety_brake reads 'speed' (it does not brake at a standstill): add it")
        return value


class SafetyBrake:
    """The ``safety_brake`` controller, with the learner surface (``observe`` learns nothing)."""

    def __init__(self, acceleration_ftps2: float, speed_position: int) -> None:
        self.brake = ACCELERATIONS_FTPS2.index(acceleration_ftps2)
        self.zero = ACCELERATIONS_FTPS2.index(0.0)
        self.speed_position = speed_position
        self.num_timesteps = 0

    def predict(self, observation, state=None, episode_start=None, deterministic=False):
        speed = float(np.asarray(observation).reshape(-1)[self.speed_position])
        return np.int64(self.brake if speed > 0.0 else self.zero), None

    def observe(self, obs, action, reward, next_obs, terminated, truncated) -> int:
        return 0


@dataclass(frozen=True)
class ModuleType:
    """How a stack builds, saves and restores one kind of module.

    :param name: the value of ``type`` in a layer
    :param config_model: the layer's config model (a :class:`LayerConfig` subclass)
    :param build: ``(layer_config, view, seed, stack_bins) -> learner``; ``stack_bins`` is the stack's
        ``discretizer`` restricted to the layer's percepts (None when the stack has none)
    :param learns: whether the stack hands the learner its transitions
    :param save: ``learner -> bytes``, or None when the learner is rebuilt from config on load
    :param load: ``(bytes, layer_config, view) -> learner``, the inverse of ``save``
    """

    name: str
    config_model: type[LayerConfig]
    build: Callable[[Any, PerceptView, int | None, dict | None], Any]
    learns: bool
    save: Callable[[Any], bytes] | None = None
    load: Callable[[bytes, Any, PerceptView], Any] | None = None


def _build_icarus(config: IcarusLayerConfig, view: PerceptView, seed: int | None, stack_bins: dict | None) -> Icarus:
    kwargs = config.learner.agent_kwargs()
    if kwargs["discretizer"] is None:
        kwargs["discretizer"] = stack_bins
    return Icarus.from_spaces(
        view.observation_space, view.action_space, percept_names=view.percept_names, seed=seed, **kwargs
    )


def _save_icarus(learner: Icarus) -> bytes:
    with tempfile.TemporaryDirectory(prefix="icarus-module-") as folder:
        path = Path(folder) / "module.npz"
        learner.save(path)
        return path.read_bytes()


def _load_icarus(data: bytes, config: IcarusLayerConfig, view: PerceptView) -> Icarus:
    with tempfile.TemporaryDirectory(prefix="icarus-module-") as folder:
        path = Path(folder) / "module.npz"
        path.write_bytes(data)
        try:
            learner = Icarus.load(path)
            learner.interface.check_env(view)
        except ValueError as error:
            raise ValueError(str(error).replace(os.fspath(path), "its Icarus save")) from None
    return learner


def _build_safety_brake(config: SafetyBrakeLayerConfig, view: PerceptView, seed, stack_bins) -> SafetyBrake:
    return SafetyBrake(config.acceleration_ftps2, list(view.percept_names).index("speed"))


#: type name -> ModuleType
MODULE_TYPES: dict[str, ModuleType] = {}


def register_module_type(module_type: ModuleType) -> None:
    """Make ``module_type.name`` usable as a layer's ``type`` (replaces an earlier registration)."""
    type_field = module_type.config_model.model_fields.get("type")
    if type_field is None or type_field.default != module_type.name:
        raise ValueError(f"{module_type.config_model.__name__}.type must default to {module_type.name!r}")
    MODULE_TYPES[module_type.name] = module_type


register_module_type(
    ModuleType("icarus", IcarusLayerConfig, _build_icarus, learns=True, save=_save_icarus, load=_load_icarus)
)
register_module_type(ModuleType("safety_brake", SafetyBrakeLayerConfig, _build_safety_brake, learns=False))
